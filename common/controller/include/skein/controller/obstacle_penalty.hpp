#pragma once
// The obstacle penalty's activation rule (3.3).
#include "skein/controller/params.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/model/types.hpp"

namespace skein {

// (3.3): active iff l^s(k) < l_D and l^sp(k) < l_M, decided from the state at step k.
bool obstaclePenaltyActive(const Position& p, double heading_rad, const Obstacle& o,
                           const ObstaclePenaltyParams& params);

}  // namespace skein
