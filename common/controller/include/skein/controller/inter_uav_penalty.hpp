#pragma once
// The inter-UAV penalty L_p of (3.6), carried by the lower-priority UAV of a pair (priority.hpp).
#include "skein/controller/params.hpp"
#include "skein/model/types.hpp"

namespace skein {

// L_p of (3.6) at p(k+s) against each avoided neighbour's p_j(k+s): adds -b (d_ij - 2 d_D) to J
// and its derivative in x, y to g, neighbour by neighbour.
void addInterUavPenalty(const Position& p, int s, const PositionTrajectory* avoided,
                        int num_avoided, const InterUavPenaltyParams& params, double& J,
                        StateVector& g);

}  // namespace skein
