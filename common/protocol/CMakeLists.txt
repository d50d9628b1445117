# What both protocol cores (AgentSession, RunMonitor) share: who sent a sample, the states and
# notices, the exit codes, and the identity rules (who flies which UAV id, which participant a
# sample must come from, the writers refused). Pure: no DDS, no threads, no clock.
find_package(fmt REQUIRED)
add_library(skein_protocol STATIC
  src/rejected_writers.cpp
  src/agent_identity.cpp
  src/ground_identity.cpp
  src/invalid_samples.cpp
)
add_library(skein::protocol ALIAS skein_protocol)
target_include_directories(skein_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# fmt is public: the plan rules are a template (agent_identity.hpp) over the agent's plan type.
target_link_libraries(skein_protocol PUBLIC fmt::fmt)
target_compile_options(skein_protocol PRIVATE -Wall -Wextra -Wpedantic)
