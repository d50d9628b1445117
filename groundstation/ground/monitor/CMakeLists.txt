# The ground station's protocol core (RunMonitor): the lockstep barrier, the relayed plans, the
# loss of agents, the end of the run; pure (no DDS, no threads, no clock), built without
# SKEIN_WITH_DDS too, for its unit tests.
find_package(fmt REQUIRED)
add_library(skein_run_monitor STATIC
  run_monitor.cpp
  run_monitor_schedule.cpp
)
add_library(skein::run_monitor ALIAS skein_run_monitor)
target_include_directories(skein_run_monitor PUBLIC ${PROJECT_SOURCE_DIR}/groundstation/include)
target_link_libraries(skein_run_monitor PUBLIC skein::common PRIVATE fmt::fmt)
target_compile_options(skein_run_monitor PRIVATE -Wall -Wextra -Wpedantic)
# A ground station restarted with --resume (RunMonitor::resume).
target_sources(skein_run_monitor PRIVATE run_monitor_resume.cpp)
