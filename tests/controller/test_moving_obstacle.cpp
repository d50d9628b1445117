// A moving obstacle in the paper's penalty (3.3)/(3.4): the activation at step k sees it where it
// is at k dt, and the clearance at prediction step k+s where it is at (k+s) dt; a static one is
// bit for bit what it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "skein/controller/controller.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/controller/obstacle_penalty.hpp"
#include "support/random_problems.hpp"

using namespace skein;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// R 500 m moving east at 100 m/s; at t = 0 its centre is at (-10000, 1500).
const Obstacle kMoving{-10000, 1500, 500, 100, 0};

}  // namespace

// At t = 100 s the centre is at (0, 1500): p = (0, 700) is 300 m from the boundary.
TEST(MovingObstaclePenalty, ClearanceTakesTheCentreAtTheStepsTime) {
  const ObstaclePenaltyParams params;  // a = 30 per m, l_M = 100 m
  double J = 0;
  StateVector g = StateVector::Zero();
  addObstaclePenalty(Position(0, 700), 100.0, &kMoving, 1, params, J, g);
  EXPECT_NEAR(J, -params.weight_per_m * (800 - 500 - 100), 1e-9);
  EXPECT_NEAR(g[kX], 0, 1e-12);
  EXPECT_NEAR(g[kY], params.weight_per_m, 1e-12);  // -a (y - y_c) / dist: away from the centre
  // 10 s later the centre is 1 km east: the same point is farther.
  double J2 = 0;
  addObstaclePenalty(Position(0, 700), 110.0, &kMoving, 1, params, J2, g);
  EXPECT_NEAR(J2, -params.weight_per_m * (std::hypot(1000.0, 800.0) - 500 - 100), 1e-9);
}

TEST(MovingObstaclePenalty, StaticObstacleIgnoresTheTime) {
  const ObstaclePenaltyParams params;
  const Obstacle still{-0.0, 1500, 500};
  double J0 = 0, J1 = 0;
  StateVector g0 = StateVector::Zero(), g1 = StateVector::Zero();
  addObstaclePenalty(Position(-0.0, 700), 0.0, &still, 1, params, J0, g0);
  addObstaclePenalty(Position(-0.0, 700), 1e9, &still, 1, params, J1, g1);
  EXPECT_TRUE(sameBits(J0, J1) && sameBits(g0[kX], g1[kX]) && sameBits(g0[kY], g1[kY]));
  const Obstacle at = obstacleAt(still, 123.0);
  EXPECT_TRUE(sameBits(at.x_m, still.x_m) && sameBits(at.y_m, still.y_m));
}

// The solver's cost charges step s of a problem at step k with the centre at (k+s) dt: the cost
// with the obstacle minus the cost without it is the hand sum over the predicted positions.
TEST(MovingObstaclePenalty, CostChargesStepKPlusSAtItsTime) {
  ControllerParams params;
  params.avoidance = AvoidanceMode::kPaper;
  testing_support::RandomProblems random(params, 99);
  NmpcSolver solver(params);
  NmpcProblem plain = random.problem(false, false);
  plain.step = 200;  // t = 100 s at dt 0.5 s
  const Obstacle o{plain.state[kX] - 10000 + 1200, plain.state[kY] + 100, 400, 100, 0};
  NmpcProblem with = plain;
  with.num_obstacles = 1;
  with.obstacles[0] = o;
  const InputSequence u = random.inputs();
  StateSequence x;
  solver.predict(plain.state, u, x);
  double expected = 0;
  for (int s = 1; s <= params.horizon; ++s) {
    const Position c = o.centreAt((200 + s) * params.dt_s);
    const double clearance = (Position(x[s][kX], x[s][kY]) - c).norm() - o.radius_m;
    expected += -params.obstacle.weight_per_m * (clearance - params.obstacle.min_clearance_m);
  }
  EXPECT_NEAR(solver.cost(with, u, nullptr) - solver.cost(plain, u, nullptr), expected, 1e-6);
  // The gradient stays exact: the centre moves with time, not with the inputs.
  double grad[2 * kMaxHorizon];
  solver.cost(with, u, grad);
  for (int i = 0; i < 2 * params.horizon; ++i) {
    const double h = (i % 2 == 0) ? 1e-3 : 1e-6;
    InputSequence up = u, dn = u;
    up[i / 2][i % 2] += h;
    dn[i / 2][i % 2] -= h;
    const double fd = (solver.cost(with, up, nullptr) - solver.cost(with, dn, nullptr)) / (2 * h);
    EXPECT_LT(std::abs(grad[i] - fd) / std::max({std::abs(fd), std::abs(grad[i]), 1e-3}), 1e-5) << i;
  }
}

// A UAV at the origin heading north at 150 m/s: at step 200 (t = 100 s) the obstacle is 1 km
// ahead on its heading line (active); at step 0 it is 10 km to the west (inactive).
TEST(MovingObstaclePenalty, ActivationAtStepKSeesTheCentreAtKDt) {
  ControllerParams params;
  params.avoidance = AvoidanceMode::kPaper;
  FormationController c(1, FormationOffset{}, params);
  StateVector x;
  x << 0, 0, 0, 150, 0;
  std::vector<ReferencePoint> window(params.horizon + 1);
  for (int s = 0; s <= params.horizon; ++s) window[s] = {0, 150.0 * params.dt_s * s, 0, 150, 0};
  const std::vector<Obstacle> obstacles = {kMoving};
  InputVector hold;
  hold << 150, 0;
  c.reset(hold);
  EXPECT_FALSE(c.update(0, x, window, obstacles, nullptr, 0).obstacle_active);
  c.reset(hold);
  EXPECT_TRUE(c.update(200, x, window, obstacles, nullptr, 0).obstacle_active);
  EXPECT_EQ(c.lastProblem().step, 200);
  ASSERT_EQ(c.lastProblem().num_obstacles, 1);
  EXPECT_EQ(c.lastProblem().obstacles[0].vx_mps, 100);  // moved on over k+s by the cost
}
