// No heap allocation while solving (acados-style workspaces) nor per control step: counted with
// the interposed allocator of skein_allocation_counter, across 1000 steady-state solves and
// across steady-state steps of whole formations.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "skein/allocation_counter.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/model/reference.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_families.hpp"
#include "skein/scenario/scenario_generator.hpp"
#include "skein/eval/simulation.hpp"
#include "skein/safety/safe_controller.hpp"
#include "skein/uav/uav.hpp"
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

// No heap allocation per control step either: UavAgentCore::step (neighbour plans picked by the
// delay model, the interaction filter, the problem with its safety rows, the solve, the safe
// fallback's checks, the published plan, the plant) across many steady-state steps of whole
// formations, the neighbours' plans received between steps as InProcessSimulation delivers
// them (receivePlan is not part of the step; its allocations are counted apart).
namespace {

// The repository: SKEIN_SOURCE_DIR (__FILE__ is relative when a compiler cache rewrites the
// paths under its base folder), else from this file's path.
std::string scenarioPath(const std::string& name) {
#ifdef SKEIN_SOURCE_DIR
  const std::filesystem::path root = SKEIN_SOURCE_DIR;
#else
  const std::filesystem::path root = std::filesystem::path(__FILE__).parent_path().parent_path();
#endif
  return (root / "deploy" / "scenarios" / (name + ".yaml")).string();
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct StepAllocations {
  long steps = 0, step_allocations = 0;  // counted control steps and their allocations
  long plans = 0, plan_allocations = 0;  // receivePlan calls in the counted steps and theirs
  long warmup_allocations = 0;          // steps and receivePlan before `warmup` (rings filling)
  long steps_with_plane_rows = 0, steps_with_circle_rows = 0;
  long steps_with_moving_escape_rows = 0;  // rows on a fast or level escape (moving obstacles)
  long start_manoeuvre_uavs = 0;
  std::vector<std::string> first_allocating;  // "step k, UAV i: n" of the first few
};

// Flies `steps` steps of the scenario in `mode`; counts from step `warmup` on.
StepAllocations flyCounting(Scenario sc, AvoidanceMode mode, int steps, int warmup) {
  sc.controller.avoidance = mode;
  EXPECT_EQ(validate(sc.controller), "");
  std::vector<std::unique_ptr<UavAgentCore>> uavs = makeUavs(sc, sc.delay);
  const ReferenceTrajectory reference(sc.reference);
  std::vector<ReferencePoint> window;
  StepAllocations a;
  for (int k = 0; k < std::min(steps, sc.steps()); ++k) {
    reference.window(k, sc.controller.horizon, sc.dt_s, window);
    const bool counted = k >= warmup;
    for (auto& uav : uavs) {
      long n = 0;
      {
        const AllocationCount count;
        uav->step(k, window, sc.obstacles);
        n = count.count();
      }
      if (!counted) {
        a.warmup_allocations += n;
        continue;
      }
      ++a.steps;
      a.step_allocations += n;
      if (n > 0 && a.first_allocating.size() < 5)
        a.first_allocating.push_back("step " + std::to_string(k) + ", UAV " +
                                     std::to_string(uav->id()) + ": " + std::to_string(n));
      bool plane = false, circle = false;
      if (const auto* safe = dynamic_cast<const SafeFormationController*>(&uav->controller())) {
        const SafetyProblem& sp = safe->lastSafetyProblem();
        bool moving_escape = false;
        for (int r = 0; r < sp.num_rows; ++r) {
          (sp.rows[r].kind == SafetyRow::kPlane ? plane : circle) = true;
          moving_escape = moving_escape || static_cast<int>(sp.rows[r].tail) >= 3;
        }
        a.steps_with_moving_escape_rows += moving_escape;
      }
      if (k == warmup) a.start_manoeuvre_uavs += uav->startManoeuvre();
      a.steps_with_plane_rows += plane;
      a.steps_with_circle_rows += circle;
    }
    exchangePlansCounting(uavs, [&](long n) {
      if (counted) {
        ++a.plans;
        a.plan_allocations += n;
      } else {
        a.warmup_allocations += n;
      }
    });
  }
  return a;
}

void expectNoAllocationPerStep(const StepAllocations& a) {
  // The plan stores fill during the warm-up (a ring per sender): the counter sees that.
  EXPECT_GT(a.warmup_allocations, 0);
  EXPECT_EQ(a.step_allocations, 0) << "over " << a.steps << " control steps; first: "
                                   << (a.first_allocating.empty() ? "" : a.first_allocating[0]);
  for (const std::string& s : a.first_allocating) ADD_FAILURE() << "allocated at " << s;
  EXPECT_EQ(a.plan_allocations, 0) << "over " << a.plans << " receivePlan calls";
}

}  // namespace

TEST(StepAllocationTest, SafeModeStepDoesNotAllocate) {
  // paper_arrow in safe mode (separating planes with every neighbour in reach, clearance rows
  // while passing O1..O3): steps 20..240 of every UAV.
  const StepAllocations a = flyCounting(loadScenario(scenarioPath("paper_arrow")), AvoidanceMode::kSafe, 240, 20);
  EXPECT_EQ(a.steps, 5 * 220);
  EXPECT_GT(a.steps_with_plane_rows, 100) << "the run must exercise separation rows";
  EXPECT_GT(a.steps_with_circle_rows, 10) << "the run must exercise clearance rows";
  expectNoAllocationPerStep(a);
}

TEST(StepAllocationTest, SafeModeStepDoesNotAllocateWith20Uavs) {
  // A generated V of 20 UAVs (more neighbours in range, more rows): steps 20..80.
  GeneratorOptions opt;
  opt.uavs = 20;
  opt.seed = 1;
  const std::string base = scenarioPath("paper_arrow");
  const Scenario sc = generateScenario(readText(base), base, opt).scenario;
  const StepAllocations a = flyCounting(sc, AvoidanceMode::kSafe, 80, 20);
  EXPECT_EQ(a.steps, 20 * 60);
  EXPECT_GT(a.steps_with_plane_rows, 100);
  expectNoAllocationPerStep(a);
}

TEST(StepAllocationTest, PaperModeStepDoesNotAllocate) {
  const StepAllocations a = flyCounting(loadScenario(scenarioPath("paper_arrow")), AvoidanceMode::kPaper, 240, 20);
  EXPECT_EQ(a.steps, 5 * 220);
  EXPECT_EQ(a.steps_with_plane_rows + a.steps_with_circle_rows, 0);
  expectNoAllocationPerStep(a);
}

TEST(StepAllocationTest, SafeModeStepDoesNotAllocateAgainstMovingObstaclesOrInAStartManoeuvre) {
  // The moving family (seed 9: three obstacles crossing at once; the fast and level escapes)
  // from step 20, and a tight start (seed 48: a start manoeuvre flown) from step 1: the
  // manoeuvres are planned at step 0, the warm-up.
  const Scenario base = loadScenario(scenarioPath("paper_arrow"));
  const StepAllocations moving =
      flyCounting(drawFamily(base, Family::kMoving, 9).scenario, AvoidanceMode::kSafe, 200, 20);
  EXPECT_GT(moving.steps_with_moving_escape_rows, 10);
  expectNoAllocationPerStep(moving);
  const StepAllocations tight =
      flyCounting(drawFamily(base, Family::kTightStart, 48).scenario, AvoidanceMode::kSafe, 60, 1);
  EXPECT_EQ(tight.start_manoeuvre_uavs, 5);
  expectNoAllocationPerStep(tight);
}


TEST(StepAllocationTest, SafeModeStepDoesNotAllocateInWindGustsAndNoise) {
  // Issue 28: the disturbed plant, the wind estimate and the obstacles in the air mass (every
  // static obstacle then moves against the wind: the moving escapes) cost no allocation.
  Scenario sc = loadScenario(scenarioPath("paper_arrow"));
  sc.disturbance = parseDisturbanceSection(
      "{wind_mps: 15, wind_from_deg: 0, turbulence: moderate, position_noise_m: 2, "
      "heading_noise_deg: 0.5, speed_noise_mps: 0.5, tau_v_s: 4}",
      sc.seed, "test");
  const StepAllocations a = flyCounting(sc, AvoidanceMode::kSafe, 240, 20);
  EXPECT_GT(a.steps_with_moving_escape_rows, 10) << "the obstacles must move in the air mass";
  expectNoAllocationPerStep(a);
  // And over a degraded link: the latency's plan choice and the wind's drift on neighbour plans.
  sc.delay.latency_ms = 1000;
  sc.delay.jitter_ms = 300;
  sc.delay.burst_loss = 0.2;
  sc.delay.burst_s = 2;
  expectNoAllocationPerStep(flyCounting(sc, AvoidanceMode::kSafe, 240, 20));
}
