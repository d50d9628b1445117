#pragma once
// Seeded random NMPC problems shared by the solver tests: a UAV flying roughly east, its desired
// slot a few hundred metres off, optionally with obstacles ahead and a neighbour to avoid.
#include <random>

#include "skein/controller/nmpc.hpp"

namespace skein::testing_support {

class RandomProblems {
 public:
  RandomProblems(const ControllerParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  }

  NmpcProblem problem(bool with_obstacle, bool with_neighbour) {
    NmpcProblem pb;
    pb.state << uniform(-500, 500), uniform(-500, 500), uniform(1.0, 2.1), uniform(110, 190),
        uniform(-0.4, 0.4);
    pb.last_command << uniform(110, 190), uniform(-0.4, 0.4);
    for (int s = 0; s <= params_.horizon; ++s) {
      pb.desired[s] = {uniform(-800, 800), uniform(-800, 800), uniform(1.2, 1.9), 150};
      if (s < params_.horizon) pb.desired_input[s] << 150, uniform(-0.2, 0.2);
    }
    if (with_obstacle) {
      pb.num_obstacles = 2;
      pb.obstacles[0] = {pb.state[kX] + 900, pb.state[kY] + 50, 400};
      pb.obstacles[1] = {pb.state[kX] + 1500, pb.state[kY] - 300, 1000};
    }
    if (with_neighbour) {
      pb.num_avoided = 1;
      for (int s = 0; s <= params_.horizon; ++s)
        pb.avoided[0][s] = Position(pb.state[kX] + 60 + 140 * s, pb.state[kY] + 30);
    }
    return pb;
  }

  InputSequence inputs() {
    InputSequence u{};
    for (int s = 0; s < params_.horizon; ++s) u[s] << uniform(105, 195), uniform(-0.5, 0.5);
    return u;
  }

 private:
  ControllerParams params_;
  std::mt19937_64 rng_;
};

}  // namespace skein::testing_support
