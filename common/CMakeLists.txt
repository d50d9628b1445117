# The pure core: no DDS, no threads, no global state.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(skein_common STATIC
  src/types.cpp
  src/vehicle.cpp
  src/reference.cpp
  src/range.cpp
  src/scenario_ranges.cpp
  src/params.cpp
  src/params_table.cpp
  src/obstacle.cpp
  src/obstacle_schedule.cpp
  src/priority.cpp
  src/neighbour.cpp
  src/nmpc.cpp
  src/nmpc_safety.cpp
  src/slsqp.cpp
  src/slsqp_lsq.cpp
  src/formup_guide.cpp
  src/arrival_envelope.cpp
  src/controller.cpp
  src/controller_safety.cpp
  src/escape_side.cpp
  src/uav.cpp
  src/held_plan.cpp
  src/scenario.cpp
  src/scenario_uavs.cpp
  src/yaml_fields.cpp
  src/random_init.cpp
  src/scenario_generator.cpp
  src/scenario_document.cpp
  src/start_feasibility.cpp
  src/metrics.cpp
  src/metrics_clearance.cpp
  src/simulation.cpp
)
add_library(skein::common ALIAS skein_common)
target_include_directories(skein_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_common
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp  # yaml-cpp: skein/yaml_fields.hpp
  PRIVATE NLopt::nlopt)
target_compile_options(skein_common PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>)

# Kraft's SLSQP in NLopt 2.7.1's C translation (BSD, see third_party/nlopt_slsqp/README.md):
# vendored so that its work arrays are sized once instead of malloc'd in every solve.
add_library(skein_slsqp_core STATIC third_party/nlopt_slsqp/slsqp.c)
target_include_directories(skein_slsqp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/third_party/nlopt_slsqp)
set_target_properties(skein_slsqp_core PROPERTIES C_STANDARD 99 POSITION_INDEPENDENT_CODE ON)
target_link_libraries(skein_common PRIVATE skein_slsqp_core)

# Optional IPOPT backend (Debian coinor-libipopt-dev), for solver comparisons.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
if(IPOPT_FOUND)
  target_sources(skein_common PRIVATE src/nmpc_ipopt.cpp)
  target_compile_definitions(skein_common PRIVATE SKEIN_WITH_IPOPT)
  target_link_libraries(skein_common PRIVATE PkgConfig::IPOPT)
  message(STATUS "skein: IPOPT backend enabled (${IPOPT_VERSION})")
else()
  message(STATUS "skein: IPOPT not found, the ipopt backend is disabled")
endif()
set_target_properties(skein_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
