# The ground station's protocol core (RunMonitor): the lockstep barrier, the relayed plans, the
# loss of agents, the end of the run; pure (no DDS, no threads, no clock), built without
# SKEIN_WITH_DDS too, for its unit tests.
find_package(fmt REQUIRED)
add_library(skein_monitor STATIC
  src/run_monitor.cpp
  src/run_monitor_schedule.cpp
)
add_library(skein::monitor ALIAS skein_monitor)
target_include_directories(skein_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_monitor PUBLIC skein::eval skein::protocol PRIVATE fmt::fmt)
target_compile_options(skein_monitor PRIVATE -Wall -Wextra -Wpedantic)
# A ground station restarted with --resume (RunMonitor::resume).
target_sources(skein_monitor PRIVATE src/run_monitor_resume.cpp)
