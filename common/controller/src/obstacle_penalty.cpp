#include "skein/controller/obstacle_penalty.hpp"

namespace skein {

bool obstaclePenaltyActive(const Position& p, double heading_rad, const Obstacle& o,
                           const ObstaclePenaltyParams& params) {
  return obstacleClearance(p, o) < params.danger_distance_m &&
         headingLineClearance(p, heading_rad, o) < params.min_clearance_m;
}

void addObstaclePenalty(const Position& p, double t_s, const Obstacle* obstacles,
                        int num_obstacles, const ObstaclePenaltyParams& params, double& J,
                        StateVector& g) {
  const double a = params.weight_per_m, l_m = params.min_clearance_m;
  for (int o = 0; o < num_obstacles; ++o) {
    const Obstacle& ob = obstacles[o];
    // The centre moves with t but not with the inputs: the gradient in x, y is the static one.
    const Position rel = p - (ob.moving() ? ob.centreAt(t_s) : ob.centre());
    const double dist = rel.norm();
    J += -a * (dist - ob.radius_m - l_m);
    if (dist > 1e-9) {
      g[kX] += -a * rel.x() / dist;
      g[kY] += -a * rel.y() / dist;
    }
  }
}

}  // namespace skein
