# The in-process simulator (no DDS): the reference every distributed run is compared with.
add_executable(skein-sim sim_main.cpp)
target_link_libraries(skein-sim PRIVATE skein_results skein::process)
target_compile_options(skein-sim PRIVATE -Wall -Wextra -Wpedantic)

if(SKEIN_WITH_DDS)
  # skein-sim --qos FILE reads the delay model from a QoS profile with the same code as the agent.
  target_link_libraries(skein-sim PRIVATE skein_dds)
  target_compile_definitions(skein-sim PRIVATE SKEIN_HAVE_DDS=1)
endif()
