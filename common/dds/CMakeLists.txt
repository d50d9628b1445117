# skein_dds: the DDS glue shared by skein-agent, skein-ground and skein-sim, above the pure core
# (skein_common never links it). Built only with SKEIN_WITH_DDS.
#   error        DdsError, the one exception type of the glue
#   profiles     the XML profile files, their checks, the delay model read from the --qos file
#   security     DDS Security properties of a --security directory; the per-UAV partitions
#   participant  the participant, topics and endpoints from the QoS profiles; transport_check
#                whether its profile can find peers at all
#   wakeup       what the main thread sleeps on; inbox: reader/writer listeners that wake it
#   signals      SIGINT/SIGTERM/SIGCHLD on a thread of their own
#   paths        deploy/ files, the host name
#   convert      skein::msg <-> common types, with validation of everything received
#   text         utf8Prefix: what fits in a bounded string field
#   topics, latency  topic and profile names; the plan-latency histogram of AgentStatus
find_package(fastrtps REQUIRED)
find_package(Threads REQUIRED)

add_library(skein_dds STATIC
  src/allocator.cpp
  src/convert.cpp
  src/convert_mission.cpp
  src/convert_disturbance.cpp
  src/participant.cpp
  src/paths.cpp
  src/profiles.cpp
  src/security.cpp
  src/signals.cpp
  src/text.cpp
  src/transport_check.cpp
  src/wakeup.cpp
)
add_library(skein::dds ALIAS skein_dds)
target_include_directories(skein_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_dds PUBLIC skein::common skein_idl fastrtps Threads::Threads)
target_compile_options(skein_dds PRIVATE -Wall -Wextra -Wpedantic)
