// No heap allocation while solving (acados-style workspaces): counted with the interposed
// allocator of skein_allocation_counter, across 1000 steady-state solves.
#include <gtest/gtest.h>

#include <vector>

#include "skein/allocation_counter.hpp"
#include "skein/nmpc.hpp"
#include "support/random_problems.hpp"

using namespace skein;

class SolverAllocationTest : public ::testing::Test {
 protected:
  ControllerParams params;
  std::vector<NmpcProblem> problems;
  std::vector<InputSequence> guesses;

  void SetUp() override {
    testing_support::RandomProblems random(params, 7);
    for (int i = 0; i < 20; ++i) {  // straight, obstacle, neighbour and both
      problems.push_back(random.problem(i % 2 == 1, i % 4 >= 2));
      guesses.push_back(random.inputs());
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
