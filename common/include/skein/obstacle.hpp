#pragma once
// Static circular obstacles and the activation rule of the obstacle penalty (3.3), (3.4).
#include <limits>
#include <vector>

#include "skein/params.hpp"
#include "skein/types.hpp"

namespace skein {

struct Obstacle {
  double x_m = 0, y_m = 0, radius_m = 0;
  Position centre() const { return {x_m, y_m}; }
};

// l^s: distance from the obstacle's boundary (negative inside).
double obstacleClearance(const Position& p, const Obstacle& o);

// l^sp: perpendicular distance from the obstacle's centre to the heading line through p, minus
// R_o, when the obstacle is ahead; +inf when it is behind (SPEC.md replaces the cot form).
double headingLineClearance(const Position& p, double heading_rad, const Obstacle& o);

// (3.3): active iff l^s(k) < l_D and l^sp(k) < l_M, decided from the state at step k.
bool obstaclePenaltyActive(const Position& p, double heading_rad, const Obstacle& o,
                           const ObstaclePenaltyParams& params);

}  // namespace skein
