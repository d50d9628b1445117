# Scenarios of N UAVs from a base scenario, for runs at scale.
add_executable(skein-scenario scenario_main.cpp)
target_link_libraries(skein-scenario PRIVATE skein_results)
target_compile_options(skein-scenario PRIVATE -Wall -Wextra -Wpedantic)
