// Safe mode's controller against the paper's: the seam between them (the hooks of
// FormationController::update), the separating planes of a pair, and the choice between a new
// plan and the committed one.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "skein/controller/controller.hpp"
#include "skein/eval/simulation.hpp"
#include "skein/model/reference.hpp"
#include "skein/safety/safe_controller.hpp"
#include "skein/safety/safety_rows.hpp"
#include "skein/scenario/scenario.hpp"

using namespace skein;

// ---------------------------------------------------------------- the seam
namespace {
// One UAV in a turning formation (its slot off the reference) with an obstacle ahead.
struct SeamCase {
  ControllerParams params;  // safe mode's parameters by default
  ReferenceTrajectory ref{ReferenceDefinition{0, 0, degToRad(90), 150, {{0, 1e9, 0.02}}}};
  FormationOffset slot{-300, 200};
  std::vector<Obstacle> obstacles{{2500, 300, 500}};
  StateVector state() const {
    StateVector s;
    s << -200, 300, degToRad(90), 150, 0;
    return s;
  }
  const ControlOutput& fly(FormationController& c) const {
    c.reset(InputVector(150, 0));
    return c.update(0, state(), ref.window(0, params.horizon, params.dt_s), obstacles, nullptr, 0);
  }
};
}  // namespace

TEST(ControllerSeamTest, PaperControllerFliesThePapersProblem) {
  // Even given safe mode's parameters, the paper's controller adds no hard rows and no shaping:
  // x^d is the slot at the reference's heading and speed (2.4), u(k+N-1) is weighed through
  // x(k+N) alone, the plan flown is the solver's for that problem alone, and the published plan
  // is the prediction over N.
  const SeamCase sc;
  FormationController c(1, sc.slot, sc.params);
  const ControlOutput& out = sc.fly(c);
  const NmpcProblem& pb = c.lastProblem();
  const auto window = sc.ref.window(0, sc.params.horizon, sc.params.dt_s);
  EXPECT_EQ(out.safety_rows, 0);
  EXPECT_FALSE(pb.weigh_last_input);
  for (int s = 0; s <= sc.params.horizon; ++s) {
    EXPECT_EQ(pb.desired[s].heading_rad, window[s].heading_rad);
    EXPECT_EQ(pb.desired[s].speed_mps, window[s].speed_mps);
  }
  NmpcSolver alone(sc.params);
  const SolveResult r = alone.solve(pb, c.lastGuess());
  ASSERT_FALSE(out.fallback_used);
  for (int s = 0; s < sc.params.horizon; ++s) EXPECT_EQ(out.solve.inputs[s], r.inputs[s]) << s;
  EXPECT_EQ(out.plan_positions[sc.params.horizon], out.predicted[sc.params.horizon].head<2>());
}

TEST(ControllerSeamTest, SafeControllersRowsReachTheSolver) {
  // The same step in safe mode: the slot's own motion is tracked, and the clearance rows the
  // safety layer adds are in the problem the solver solved: the paper's plan for the same step
  // violates them more than the plan flown.
  const SeamCase sc;
  SafeFormationController safe(1, sc.slot, sc.params);
  FormationController paper(1, sc.slot, sc.params);
  const ControlOutput& out = sc.fly(safe);
  EXPECT_GT(out.safety_rows, 0);
  EXPECT_EQ(safe.lastSafetyProblem().num_rows, out.safety_rows);
  EXPECT_TRUE(safe.lastProblem().weigh_last_input);
  EXPECT_NE(safe.lastProblem().desired[0].heading_rad,
            sc.ref.window(0, 1, sc.params.dt_s)[0].heading_rad);
  const InputSequence flown_paper = sc.fly(paper).solve.inputs;
  EXPECT_LT(safe.safetyRows().violation(out.solve.inputs),
            safe.safetyRows().violation(flown_paper));
}

// ---------------------------------------------------------------- a pair and the planes
namespace {
// Two UAVs 3 km apart, head-on at 150 m/s, each with its slot behind the other: the paper's
// penalty lets only the lower-priority one avoid; safe mode keeps both apart.
Scenario headOn(AvoidanceMode mode, double lateral_m) {
  Scenario sc = parseScenario(
      "name: head_on\nduration_s: 40\ndt_s: 0.5\nhorizon: 5\nreference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
      "uavs:\n"
      "  - {id: 1, offset_m: [0, 3000], initial: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
      "  - {id: 2, offset_m: [0, -3000], initial: {x_m: 3000, y_m: 0, heading_deg: 270, speed_mps: 150, roll_deg: 0}}\n",
      "head_on.yaml");
  sc.uavs[1].initial.y_m = lateral_m;
  sc.controller.avoidance = mode;
  return sc;
}
double minSeparation(const Scenario& sc, double* at_t = nullptr) {
  InProcessSimulation sim(sc, sc.delay);
  double best = std::numeric_limits<double>::infinity();
  while (!sim.done()) {
    sim.step();
    const auto& a = sim.uavs()[0]->state();
    const auto& b = sim.uavs()[1]->state();
    const double d = std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
    if (d < best) {
      best = d;
      if (at_t) *at_t = sim.currentStep() * sc.dt_s;
    }
  }
  return best;
}
}  // namespace

TEST(SeparatingPlanesTest, HeadOnPairKeepsTheSeparation) {
  for (double lateral : {0.0, 15.0, -60.0}) {
    const Scenario sc = headOn(AvoidanceMode::kSafe, lateral);
    double t = 0;
    const double d = minSeparation(sc, &t);
    // The planes hold at the steps of the plan; between two steps the pair may close a little.
    EXPECT_GE(d, 0.9 * sc.controller.safety.separation_m) << "lateral " << lateral << " at t " << t;
  }
}

TEST(SeparatingPlanesTest, BothUavsOfAPairTakeThePlanes) {
  // At step k both UAVs hold the other's plan of k - 1 (no delay): their planes are the same
  // plane with opposite normals.
  const Scenario sc = headOn(AvoidanceMode::kSafe, 0.0);
  InProcessSimulation sim(sc, sc.delay);
  for (int k = 0; k < 12; ++k) sim.step();
  const SafetyProblem& a =
      dynamic_cast<SafeFormationController&>(sim.uavs()[0]->controller()).lastSafetyProblem();
  const SafetyProblem& b =
      dynamic_cast<SafeFormationController&>(sim.uavs()[1]->controller()).lastSafetyProblem();
  int matched = 0;
  for (int i = 0; i < a.num_rows; ++i) {
    const SafetyRow& ra = a.rows[i];
    if (ra.kind != SafetyRow::kPlane) continue;
    for (int j = 0; j < b.num_rows; ++j) {
      const SafetyRow& rb = b.rows[j];
      if (rb.kind != SafetyRow::kPlane || rb.s != ra.s) continue;
      EXPECT_NEAR(ra.ax, -rb.ax, 1e-9);
      EXPECT_NEAR(ra.ay, -rb.ay, 1e-9);
      // n.p >= n.m + r/2 and -n.p >= -n.m + r/2: the offsets sum to the separation.
      EXPECT_NEAR(ra.bound_m + rb.bound_m, sc.controller.safety.separation_m, 1e-6);
      ++matched;
    }
  }
  EXPECT_GT(matched, 0);
}

// ---------------------------------------------------------------- the flown plan
TEST(SafeFallbackTest, CommittedPlanFlownWhenTheNewOneViolatesMore) {
  ControllerParams params;
  SafeFormationController c(1, {0, 0}, params);
  InputVector held;
  held << 150, 0;
  c.reset(held);
  ReferenceTrajectory ref(ReferenceDefinition{0, 0, degToRad(90), 150, {}});
  StateVector s;
  s << 0, 0, degToRad(90), 150, 0;
  const auto window = ref.window(0, params.horizon, params.dt_s);
  const ControlOutput& first = c.update(0, s, window, {}, nullptr, 0);
  EXPECT_FALSE(first.fallback_used);
  EXPECT_EQ(first.safety_rows, 0);
  // An obstacle straight ahead that no plan can clear within the horizon: the solver's best
  // point and the committed plan both violate; whichever violates least is flown, and the
  // applied command keeps every bound.
  const std::vector<Obstacle> wall = {{1200, 0, 1000}};
  const ControlOutput& out = c.update(1, s, window, wall, nullptr, 0);
  EXPECT_GT(out.safety_rows, 0);
  EXPECT_GT(out.safety_violation_m, 0.0);
  EXPECT_LE(std::abs(out.command[kCmdRoll]), params.bounds.roll_max_rad + 1e-12);
  EXPECT_LE(std::abs(out.command[kCmdRoll] - first.command[kCmdRoll]), params.rollStepMax() + 1e-12);
}

TEST(SafeFallbackTest, ForcedFailureFliesAnAdmissibleCommand) {
  // A failed solve with hard rows in the problem: the least violating candidate is flown, and
  // its first command keeps the bounds and rate limits.
  const SeamCase sc;
  SafeFormationController c(1, sc.slot, sc.params);
  const ControlOutput& first = sc.fly(c);
  const InputVector before = first.command;
  c.injectSolverFailure();
  const ControlOutput& out = c.update(1, sc.state(), sc.ref.window(1, sc.params.horizon, sc.params.dt_s),
                                      sc.obstacles, nullptr, 0);
  EXPECT_EQ(out.solve.status, SolverStatus::kForcedFallback);
  EXPECT_TRUE(out.fallback_used);
  EXPECT_GT(out.safety_rows, 0);
  EXPECT_LE(std::abs(out.command[kCmdRoll]), sc.params.bounds.roll_max_rad + 1e-12);
  EXPECT_LE(std::abs(out.command[kCmdRoll] - before[kCmdRoll]), sc.params.rollStepMax() + 1e-12);
  EXPECT_LE(std::abs(out.command[kCmdSpeed] - before[kCmdSpeed]), sc.params.speedStepMax() + 1e-12);
}
