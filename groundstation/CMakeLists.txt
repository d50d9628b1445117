# Mission-side programs: the in-process simulator (no DDS) and, with SKEIN_WITH_DDS, the ground
# station. The library holds what both share: the run's output files and the CLI helpers.
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_library(skein_groundstation STATIC
  src/run_output.cpp
)
target_include_directories(skein_groundstation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_groundstation PUBLIC skein::common spdlog::spdlog CLI11::CLI11)
target_compile_options(skein_groundstation PRIVATE -Wall -Wextra -Wpedantic)

# The ground station's protocol core (RunMonitor): the lockstep barrier, the relayed plans, the
# loss of agents, the end of the run; pure (no DDS, no threads, no clock), built without
# SKEIN_WITH_DDS too, for its unit tests.
find_package(fmt REQUIRED)
add_library(skein_run_monitor STATIC
  src/run_monitor.cpp
  src/run_monitor_schedule.cpp
)
add_library(skein::run_monitor ALIAS skein_run_monitor)
target_include_directories(skein_run_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_run_monitor PUBLIC skein::common PRIVATE fmt::fmt)
target_compile_options(skein_run_monitor PRIVATE -Wall -Wextra -Wpedantic)

add_executable(skein-sim src/sim_main.cpp)
target_link_libraries(skein-sim PRIVATE skein_groundstation)
target_compile_options(skein-sim PRIVATE -Wall -Wextra -Wpedantic)

# Scenarios of N UAVs from a base scenario (issue 5, scale runs).
add_executable(skein-scenario src/scenario_main.cpp)
target_link_libraries(skein-scenario PRIVATE skein_groundstation)
target_compile_options(skein-scenario PRIVATE -Wall -Wextra -Wpedantic)

# Monte-Carlo campaigns: skein-sim once per seed, the runs' totals, report and figures. Runs the
# skein-sim found next to it.
add_executable(skein-sweep
  src/sweep_main.cpp
  src/sweep_results.cpp
  src/sweep_figures.cpp
)
target_link_libraries(skein-sweep PRIVATE skein_groundstation)
target_compile_options(skein-sweep PRIVATE -Wall -Wextra -Wpedantic)
add_dependencies(skein-sweep skein-sim)

# Figures and the run report (issue 4).
include(${CMAKE_CURRENT_SOURCE_DIR}/plots.cmake OPTIONAL)

if(SKEIN_WITH_DDS)
  # skein-sim --qos FILE reads the delay model from a QoS profile with the same code as the agent.
  target_link_libraries(skein-sim PRIVATE skein_dds)
  target_compile_definitions(skein-sim PRIVATE SKEIN_HAVE_DDS=1)

  # The ground station (and, with --spawn, the local harness) of a distributed run.
  find_package(yaml-cpp REQUIRED)
  add_executable(skein-ground
    src/ground_main.cpp
    src/ground_station.cpp
    src/ground_station_io.cpp
    src/ground_spawn.cpp
  )
  target_link_libraries(skein-ground PRIVATE skein_run_monitor skein_dds skein_groundstation yaml-cpp)
  target_compile_options(skein-ground PRIVATE -Wall -Wextra -Wpedantic)
  # skein-ground --spawn starts the agents found next to it.
  add_dependencies(skein-ground skein-agent)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/bench.cmake)
