#pragma once
// Circular obstacles, static or moving at a constant velocity, and their clearances l^s, l^sp
// (3.4).
#include <limits>
#include <vector>

#include "skein/model/types.hpp"

namespace skein {

// (x_m, y_m) is the centre at mission time t = 0; a moving obstacle (other traffic, a weather
// cell) goes on at (vx_mps, vy_mps), so its centre at time t is centreAt(t). A static one has
// zero velocity and centreAt(t) == centre() bit for bit.
struct Obstacle {
  double x_m = 0, y_m = 0, radius_m = 0;
  double vx_mps = 0, vy_mps = 0;
  Position centre() const { return {x_m, y_m}; }
  Position centreAt(double t_s) const { return {x_m + vx_mps * t_s, y_m + vy_mps * t_s}; }
  bool moving() const { return vx_mps != 0 || vy_mps != 0; }
};

// The obstacle frozen where it stands at mission time t_s (zero velocity, centred at
// centreAt(t_s)); a static obstacle comes back as it is, bit for bit, whatever t_s.
inline Obstacle obstacleAt(const Obstacle& o, double t_s) {
  if (!o.moving()) return o;
  const Position c = o.centreAt(t_s);
  return {c.x(), c.y(), o.radius_m, 0, 0};
}

// l^s: distance from the obstacle's boundary (negative inside).
double obstacleClearance(const Position& p, const Obstacle& o);

// l^sp: perpendicular distance from the obstacle's centre to the heading line through p, minus
// R_o, when the obstacle is ahead; +inf when it is behind (docs/paper.md replaces the cot form).
double headingLineClearance(const Position& p, double heading_rad, const Obstacle& o);

}  // namespace skein
