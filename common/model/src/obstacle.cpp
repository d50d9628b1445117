#include "skein/model/obstacle.hpp"

#include <cmath>
#include <limits>

namespace skein {

double obstacleClearance(const Position& p, const Obstacle& o) {
  return (p - o.centre()).norm() - o.radius_m;  // l^s, (3.4)
}

double headingLineClearance(const Position& p, double heading_rad, const Obstacle& o) {
  const Position h(std::sin(heading_rad), std::cos(heading_rad));
  const Position rel = o.centre() - p;
  if (h.dot(rel) <= 0) return std::numeric_limits<double>::infinity();  // behind: never hit
  const double cross = h.x() * rel.y() - h.y() * rel.x();  // |h x (p_o - p)|
  return std::abs(cross) - o.radius_m;
}

}  // namespace skein
