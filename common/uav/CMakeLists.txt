# One UAV as the simulator and the agent both fly it: vehicle, controller, neighbours' plans,
# the delay model; and the held plan of a lost UAV.
skein_core_library(skein_uav src/uav.cpp src/held_plan.cpp src/disturbed_plant.cpp
                   src/wind_estimate.cpp)
target_link_libraries(skein_uav PUBLIC skein::controller skein::safety)
