#include "skein/controller/inter_uav_penalty.hpp"

namespace skein {

void addInterUavPenalty(const Position& p, int s, const PositionTrajectory* avoided,
                        int num_avoided, const InterUavPenaltyParams& params, double& J,
                        StateVector& g) {
  const double b = params.weight_per_m;
  const double two_dd = 2.0 * params.protection_radius_m;
  for (int j = 0; j < num_avoided; ++j) {
    const Position rel = p - avoided[j][s];
    const double dist = rel.norm();
    J += -b * (dist - two_dd);
    if (dist > 1e-9) {
      g[kX] += -b * rel.x() / dist;
      g[kY] += -b * rel.y() / dist;
    }
  }
}

}  // namespace skein
