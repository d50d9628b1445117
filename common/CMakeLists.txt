# The pure core, one library per concern, each layer above the ones it links (checked in CI by
# tools/check_layers.py): model < controller < safety < uav < scenario < eval; protocol apart.
# No DDS, no threads, no global state; time and data come in as arguments.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Warnings of every core library.
function(skein_core_library name)
  add_library(${name} STATIC ${ARGN})
  string(REPLACE "skein_" "" short ${name})
  add_library(skein::${short} ALIAS ${name})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_options(${name} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# Kraft's SLSQP in NLopt 2.7.1's C translation (BSD, see third_party/nlopt_slsqp/README.md):
# vendored so that its work arrays are sized once instead of malloc'd in every solve.
add_library(skein_slsqp_core STATIC third_party/nlopt_slsqp/slsqp.c)
target_include_directories(skein_slsqp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/third_party/nlopt_slsqp)
set_target_properties(skein_slsqp_core PROPERTIES C_STANDARD 99 POSITION_INDEPENDENT_CODE ON)

add_subdirectory(model)
add_subdirectory(controller)
add_subdirectory(safety)
add_subdirectory(uav)
add_subdirectory(scenario)
add_subdirectory(eval)
add_subdirectory(protocol)

# Everything of the core, for the programs that use all of it (simulator, tools).
add_library(skein_common INTERFACE)
add_library(skein::common ALIAS skein_common)
target_link_libraries(skein_common INTERFACE skein::model skein::controller skein::safety
                      skein::uav skein::scenario skein::eval skein::protocol)
