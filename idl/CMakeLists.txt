# skein_idl: C++ types generated from skein.idl by fastddsgen at build time.
#
# Generated files live in ${CMAKE_CURRENT_BINARY_DIR}/generated and are never
# committed. Consumers include "skein.h" (types, namespace skein::msg) and
# "skeinPubSubTypes.h" (skein::msg::<Type>PubSubType) and link skein_idl.
#
# Works standalone-in-a-parent (add_subdirectory(idl)) and out of source, and
# also when added from an external project with an explicit binary dir:
#   add_subdirectory(/path/to/skein/idl ${CMAKE_BINARY_DIR}/skein_idl)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

find_program(FASTDDSGEN_EXECUTABLE NAMES fastddsgen fastddsgen.sh
  DOC "eProsima Fast DDS IDL code generator")
if(NOT FASTDDSGEN_EXECUTABLE)
  message(FATAL_ERROR "fastddsgen not found (Debian: apt-get install fastddsgen)")
endif()

set(SKEIN_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/skein.idl)  # includes skein_params.idl
set(SKEIN_IDL_INCLUDED ${CMAKE_CURRENT_SOURCE_DIR}/skein_params.idl)
set(SKEIN_IDL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(SKEIN_IDL_GENERATED
  ${SKEIN_IDL_GEN_DIR}/skein.h
  ${SKEIN_IDL_GEN_DIR}/skein.cxx
  ${SKEIN_IDL_GEN_DIR}/skeinPubSubTypes.h
  ${SKEIN_IDL_GEN_DIR}/skeinPubSubTypes.cxx
  ${SKEIN_IDL_GEN_DIR}/skein_params.h
  ${SKEIN_IDL_GEN_DIR}/skein_params.cxx
  ${SKEIN_IDL_GEN_DIR}/skein_paramsPubSubTypes.h
  ${SKEIN_IDL_GEN_DIR}/skein_paramsPubSubTypes.cxx)

# fastddsgen runs the C preprocessor and may write temporaries next to its
# input; -t keeps them in the build tree so the source tree stays untouched.
add_custom_command(
  OUTPUT ${SKEIN_IDL_GENERATED}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SKEIN_IDL_GEN_DIR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_tmp
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace
          -d ${SKEIN_IDL_GEN_DIR}
          -t ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_tmp
          -I ${CMAKE_CURRENT_SOURCE_DIR}
          ${SKEIN_IDL_FILE}
  DEPENDS ${SKEIN_IDL_FILE} ${SKEIN_IDL_INCLUDED}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "fastddsgen: generating C++ types from skein.idl"
  VERBATIM)

add_library(skein_idl STATIC ${SKEIN_IDL_GENERATED})
target_include_directories(skein_idl PUBLIC
  $<BUILD_INTERFACE:${SKEIN_IDL_GEN_DIR}>)
target_link_libraries(skein_idl PUBLIC fastrtps fastcdr)
target_compile_features(skein_idl PUBLIC cxx_std_17)
set_target_properties(skein_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code is not ours to lint.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(skein_idl PRIVATE -w)
endif()
