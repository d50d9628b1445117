cmake_minimum_required(VERSION 3.22)
project(skein VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SKEIN_WITH_DDS "Build the distributed system (Fast DDS agent and ground station)" ON)

include(CTest)

# libFuzzer targets (tests/fuzz): a clang build is a fuzzing build, its every library instrumented
# for coverage and built with ASan and UBSan (any report aborts, so libFuzzer keeps the input).
# The main build is gcc's; deploy/setup.sh builds the fuzzers in a second, clang build dir.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(skein_fuzz_default ON)
else()
  set(skein_fuzz_default OFF)
endif()
option(SKEIN_FUZZ "Build the libFuzzer targets, instrumenting the whole build (clang only)" ${skein_fuzz_default})
if(SKEIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SKEIN_FUZZ needs clang's libFuzzer (configure with CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(common)
if(SKEIN_WITH_DDS)
  add_subdirectory(idl)
  add_subdirectory(common/dds)  # skein_dds: the DDS glue above the pure core
endif()
add_subdirectory(agent)  # its protocol core is pure: built (and unit-tested) without DDS too
add_subdirectory(groundstation)
add_subdirectory(tools)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
