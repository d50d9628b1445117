# What a run measured (metrics, log columns) and the in-process simulator.
find_package(nlohmann_json 3 REQUIRED)
skein_core_library(skein_eval src/metrics.cpp src/metrics_clearance.cpp src/metrics_continuous.cpp src/metrics_world.cpp src/feasibility_verdict.cpp src/simulation.cpp)
target_link_libraries(skein_eval PUBLIC skein::scenario skein::uav nlohmann_json::nlohmann_json)
