#pragma once
// A level UAV's state for tests: position, heading (degrees from north, clockwise) and speed.
#include "skein/model/vehicle.hpp"

namespace skein::test {

inline VehicleState levelUav(double x_m, double y_m, double heading_deg, double speed_mps) {
  VehicleState s;
  s.x_m = x_m;
  s.y_m = y_m;
  s.heading_rad = degToRad(heading_deg);
  s.speed_mps = speed_mps;
  return s;
}

}  // namespace skein::test
