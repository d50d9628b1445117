#pragma once
// Static circular obstacles and their clearances l^s, l^sp (3.4).
#include <limits>
#include <vector>

#include "skein/model/types.hpp"

namespace skein {

struct Obstacle {
  double x_m = 0, y_m = 0, radius_m = 0;
  Position centre() const { return {x_m, y_m}; }
};

// l^s: distance from the obstacle's boundary (negative inside).
double obstacleClearance(const Position& p, const Obstacle& o);

// l^sp: perpendicular distance from the obstacle's centre to the heading line through p, minus
// R_o, when the obstacle is ahead; +inf when it is behind (docs/paper.md replaces the cot form).
double headingLineClearance(const Position& p, double heading_rad, const Obstacle& o);

}  // namespace skein
