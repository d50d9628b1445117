# The vehicle (2.1), the virtual reference and the formation's geometry (2.4), obstacles as
# circles, value ranges: what the controller, safe mode and the scenarios all stand on.
skein_core_library(skein_model src/types.cpp src/vehicle.cpp src/reference.cpp src/obstacle.cpp
                   src/range.cpp src/disturbance.cpp)
target_link_libraries(skein_model PUBLIC Eigen3::Eigen)
