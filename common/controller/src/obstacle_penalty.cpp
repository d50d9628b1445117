#include "skein/controller/obstacle_penalty.hpp"

namespace skein {

bool obstaclePenaltyActive(const Position& p, double heading_rad, const Obstacle& o,
                           const ObstaclePenaltyParams& params) {
  return obstacleClearance(p, o) < params.danger_distance_m &&
         headingLineClearance(p, heading_rad, o) < params.min_clearance_m;
}

}  // namespace skein
