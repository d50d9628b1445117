# The DDS agent (issue 3).
#   skein_dds    the DDS glue shared by skein-agent and skein-ground: profile loading, the
#                participant, topics and endpoints, conversions between skein::msg and the
#                common types (with validation), the delay model read from the QoS profile.
#   skein-agent  one UAV: UavAgentCore (common/) behind DDS.
find_package(fastrtps REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_library(skein_dds STATIC
  src/convert.cpp
  src/context.cpp
)
add_library(skein::dds ALIAS skein_dds)
target_include_directories(skein_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_dds PUBLIC skein::common skein_idl fastrtps Threads::Threads)
target_compile_options(skein_dds PRIVATE -Wall -Wextra -Wpedantic)

add_executable(skein-agent src/agent_main.cpp)
target_link_libraries(skein-agent PRIVATE skein_dds spdlog::spdlog CLI11::CLI11)
target_compile_options(skein-agent PRIVATE -Wall -Wextra -Wpedantic)
