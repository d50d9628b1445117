// No heap allocation while solving (acados-style workspaces): counted with the interposed
// allocator of skein_allocation_counter, across 1000 steady-state solves.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "skein/allocation_counter.hpp"
#include "skein/nmpc.hpp"

using namespace skein;

class SolverAllocationTest : public ::testing::Test {
 protected:
  ControllerParams params;
  std::vector<NmpcProblem> problems;
  std::vector<InputSequence> guesses;

  void SetUp() override {
    std::mt19937_64 rng(7);
    auto uniform = [&](double lo, double hi) {
      return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
    };
    for (int i = 0; i < 20; ++i) {  // straight, obstacle, neighbour and both
      NmpcProblem pb;
      pb.state << uniform(-500, 500), uniform(-500, 500), uniform(1.0, 2.1), uniform(110, 190),
          uniform(-0.4, 0.4);
      pb.last_command << uniform(110, 190), uniform(-0.4, 0.4);
      for (int s = 0; s <= params.horizon; ++s) {
        pb.desired[s] = {uniform(-800, 800), uniform(-800, 800), uniform(1.2, 1.9), 150};
        if (s < params.horizon) pb.desired_input[s] << 150, uniform(-0.2, 0.2);
      }
      if (i % 2) {
        pb.num_obstacles = 1;
        pb.obstacles[0] = {pb.state[kX] + 900, pb.state[kY] + 50, 400};
      }
      if (i % 4 >= 2) {
        pb.num_avoided = 1;
        for (int s = 0; s <= params.horizon; ++s)
          pb.avoided[0][s] = Position(pb.state[kX] + 60 + 140 * s, pb.state[kY] + 30);
      }
      InputSequence u{};
      for (int s = 0; s < params.horizon; ++s) u[s] << uniform(105, 195), uniform(-0.5, 0.5);
      problems.push_back(pb);
      guesses.push_back(u);
    }
  }

  long allocationsOver(NmpcSolver& solver, int solves) {
    for (size_t i = 0; i < problems.size(); ++i) solver.solve(problems[i], guesses[i]);  // warm-up
    const AllocationCount count;
    for (int i = 0; i < solves; ++i) {
      const size_t k = static_cast<size_t>(i) % problems.size();
      const SolveResult r = solver.solve(problems[k], guesses[k]);
      if (isFailure(r.status)) ADD_FAILURE() << "solve " << i << ": " << toString(r.status);
    }
    return count.count();
  }
};

TEST_F(SolverAllocationTest, DefaultSolverDoesNotAllocateIn1000Solves) {
  NmpcSolver solver(params);
  EXPECT_EQ(allocationsOver(solver, 1000), 0);
}

TEST_F(SolverAllocationTest, CounterSeesTheLibraryBackendsMallocPerSolve) {
  // The same algorithm through Debian's libnlopt mallocs its work arrays in every solve: this
  // is what the vendored driver removes, and it shows that the counter counts.
  ControllerParams p = params;
  p.solver.backend = SolverBackend::kNlopt;
  NmpcSolver solver(p);
  EXPECT_GE(allocationsOver(solver, 100), 100);
}
