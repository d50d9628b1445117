#pragma once
// Hand-made geometries of the safe mode's form-up tests: the reference point flying east at
// 150 m/s, and a UAV's state from its position, heading and speed.
#include "skein/model/reference.hpp"
#include "skein/model/types.hpp"

namespace skein::test {

inline ReferencePoint eastAt(double x_m, double y_m) {
  ReferencePoint r;
  r.x_m = x_m;
  r.y_m = y_m;
  r.heading_rad = degToRad(90);
  r.speed_mps = 150;
  return r;
}

inline StateVector uavAt(double x_m, double y_m, double heading_deg, double speed_mps) {
  StateVector s;
  s << x_m, y_m, degToRad(heading_deg), speed_mps, 0;
  return s;
}

}  // namespace skein::test
