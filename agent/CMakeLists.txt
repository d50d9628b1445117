# The agent.
#   skein_agent_session  the agent's protocol core (AgentSession): what it waits for, when it
#                        steps, when it gives up; pure (no DDS, no threads, no clock), built
#                        without SKEIN_WITH_DDS too, for its unit tests.
#   skein-agent          one UAV: the session and UavAgentCore (common/) behind DDS
#                        (skein_dds, common/dds/).
find_package(fmt REQUIRED)

add_library(skein_agent_session STATIC
  src/session.cpp
  src/session_origin.cpp
  src/session_schedule.cpp
  src/ground_watch.cpp
)
add_library(skein::agent_session ALIAS skein_agent_session)
target_include_directories(skein_agent_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skein_agent_session PUBLIC skein::common PRIVATE fmt::fmt)
target_compile_options(skein_agent_session PRIVATE -Wall -Wextra -Wpedantic)

if(NOT SKEIN_WITH_DDS)
  return()
endif()

find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_executable(skein-agent
  src/agent_main.cpp
  src/agent.cpp
  src/agent_io.cpp
)
target_link_libraries(skein-agent PRIVATE skein_agent_session skein_dds spdlog::spdlog CLI11::CLI11 skein::process)
target_compile_options(skein-agent PRIVATE -Wall -Wextra -Wpedantic)
