# The paper's distributed NMPC (section 3): parameters, cost and penalties, priority, neighbour
# plans, the SLSQP solver, the formation controller.
find_package(NLopt REQUIRED)
skein_core_library(skein_controller
  src/params_validate.cpp src/params_table.cpp src/cost.cpp src/obstacle_penalty.cpp
  src/inter_uav_penalty.cpp src/priority.cpp src/neighbour.cpp src/delay_model.cpp src/nmpc.cpp
  src/slsqp.cpp src/slsqp_lsq.cpp
  src/controller.cpp)
target_link_libraries(skein_controller PUBLIC skein::model PRIVATE NLopt::nlopt skein_slsqp_core)

# Optional IPOPT backend (Debian coinor-libipopt-dev), for solver comparisons.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
if(IPOPT_FOUND)
  target_sources(skein_controller PRIVATE src/nmpc_ipopt.cpp)
  target_compile_definitions(skein_controller PRIVATE SKEIN_WITH_IPOPT)
  target_link_libraries(skein_controller PRIVATE PkgConfig::IPOPT)
  message(STATUS "skein: IPOPT backend enabled (${IPOPT_VERSION})")
else()
  message(STATUS "skein: IPOPT not found, the ipopt backend is disabled")
endif()
