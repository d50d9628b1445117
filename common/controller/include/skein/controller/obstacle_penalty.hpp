#pragma once
// The obstacle penalty L_o of (3.3): its activation rule and its value.
#include "skein/controller/params.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/model/types.hpp"

namespace skein {

// (3.3): active iff l^s(k) < l_D and l^sp(k) < l_M, decided from the state at step k and the
// obstacle where it stands then (the caller freezes a moving one: obstacleAt(o, k dt)).
bool obstaclePenaltyActive(const Position& p, double heading_rad, const Obstacle& o,
                           const ObstaclePenaltyParams& params);

// L_o of (3.3) at p(k+s) over the obstacles active at k: adds -a (l^s - l_M) to J and its
// derivative in x, y to g, obstacle by obstacle. t_s = (k+s) dt: a moving obstacle's l^s is
// taken from its centre at that time, as it will be when the UAV gets there.
void addObstaclePenalty(const Position& p, double t_s, const Obstacle* obstacles,
                        int num_obstacles, const ObstaclePenaltyParams& params, double& J,
                        StateVector& g);

}  // namespace skein
