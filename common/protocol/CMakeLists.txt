# What both protocol cores (AgentSession, RunMonitor) share: who sent a sample, and the writers
# whose samples were refused.
add_library(skein_protocol INTERFACE)
add_library(skein::protocol ALIAS skein_protocol)
target_include_directories(skein_protocol INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
