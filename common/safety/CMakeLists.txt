# Safe mode beyond the paper: the start-feasibility test.
skein_core_library(skein_safety src/start_feasibility.cpp)
target_link_libraries(skein_safety PUBLIC skein::controller)
