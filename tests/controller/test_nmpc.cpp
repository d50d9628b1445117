// The NMPC: analytic gradients, constraints, the fallback, warm start.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "skein/controller/controller.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/eval/simulation.hpp"
#include "skein/uav/uav.hpp"
#include "support/random_problems.hpp"

using namespace skein;

class NmpcTest : public ::testing::Test {
 protected:
  ControllerParams params;
  testing_support::RandomProblems random{params, 12345};
  double uniform(double lo, double hi) { return random.uniform(lo, hi); }
  NmpcProblem randomProblem(bool with_obstacle, bool with_neighbour) {
    return random.problem(with_obstacle, with_neighbour);
  }
  InputSequence randomInputs() { return random.inputs(); }
};

TEST_F(NmpcTest, AnalyticGradientMatchesCentralDifferences) {
  NmpcSolver solver(params);
  const int n = 2 * params.horizon;
  for (int trial = 0; trial < 40; ++trial) {
    const bool obstacle = trial % 2 == 1, neighbour = (trial / 2) % 2 == 1;
    const NmpcProblem pb = randomProblem(obstacle, neighbour);
    const InputSequence u = randomInputs();
    double grad[2 * kMaxHorizon];
    solver.cost(pb, u, grad);
    for (int i = 0; i < n; ++i) {
      const double h = (i % 2 == 0) ? 1e-3 : 1e-6;  // m/s, rad
      InputSequence up = u, dn = u;
      up[i / 2][i % 2] += h;
      dn[i / 2][i % 2] -= h;
      const double fd = (solver.cost(pb, up, nullptr) - solver.cost(pb, dn, nullptr)) / (2 * h);
      const double rel = std::abs(grad[i] - fd) / std::max({std::abs(fd), std::abs(grad[i]), 1e-3});
      EXPECT_LT(rel, 1e-5) << "trial " << trial << " var " << i << " analytic " << grad[i]
                           << " fd " << fd << " obstacle " << obstacle << " neighbour " << neighbour;
    }
  }
}

TEST_F(NmpcTest, RateConstraintJacobianMatchesCentralDifferences) {
  NmpcSolver solver(params);
  const int n = 2 * params.horizon, m = 2 * n;
  const InputVector last(150, 0.1);
  for (int trial = 0; trial < 5; ++trial) {
    const InputSequence u = randomInputs();
    double z[2 * kMaxHorizon];
    for (int i = 0; i < n; ++i) z[i] = u[i / 2][i % 2] / solver.scale()[i];
    std::vector<double> c(m), jac(m * n), cp(m), cm(m);
    solver.evaluateRateConstraints(last, z, c.data(), jac.data());
    for (int j = 0; j < n; ++j) {
      double zp[2 * kMaxHorizon], zm[2 * kMaxHorizon];
      std::copy(z, z + n, zp);
      std::copy(z, z + n, zm);
      zp[j] += 1e-6;
      zm[j] -= 1e-6;
      solver.evaluateRateConstraints(last, zp, cp.data(), nullptr);
      solver.evaluateRateConstraints(last, zm, cm.data(), nullptr);
      for (int r = 0; r < m; ++r)
        EXPECT_NEAR(jac[r * n + j], (cp[r] - cm[r]) / 2e-6, 1e-6) << "row " << r << " col " << j;
    }
    // c <= 0 exactly when the rates hold.
    bool all_ok = true;
    for (double v : c) all_ok = all_ok && v <= 1e-12;
    EXPECT_EQ(all_ok, solver.feasible(last, u, 1e-9));
  }
}

TEST_F(NmpcTest, PenaltiesChangeTheCostOnlyWhenPresent) {
  NmpcSolver solver(params);
  const NmpcProblem plain = randomProblem(false, false);
  NmpcProblem with = plain;
  with.num_obstacles = 1;
  with.obstacles[0] = {plain.state[kX] + 800, plain.state[kY], 300};
  const InputSequence u = randomInputs();
  EXPECT_NE(solver.cost(plain, u, nullptr), solver.cost(with, u, nullptr));
}

TEST_F(NmpcTest, SolutionRespectsBoundsAndRateLimits) {
  NmpcSolver solver(params);
  for (int trial = 0; trial < 30; ++trial) {
    const NmpcProblem pb = randomProblem(trial % 3 == 0, trial % 4 == 0);
    const SolveResult r = solver.solve(pb, randomInputs());
    ASSERT_FALSE(isFailure(r.status)) << toString(r.status) << " code " << r.nlopt_result;
    EXPECT_TRUE(solver.feasible(pb.last_command, r.inputs, 1e-12));
    // The optimum is no worse than simply holding the last command.
    InputSequence hold{};
    for (int s = 0; s < params.horizon; ++s) hold[s] = pb.last_command;
    EXPECT_LE(r.cost, solver.cost(pb, solver.project(pb.last_command, hold), nullptr) + 1e-9);
  }
}

TEST_F(NmpcTest, ReachesTheSameOptimumFromEveryStart) {
  // A UAV at 183 m/s rolling right towards a 1 km obstacle 2 km ahead (obstacle mode active):
  // the penalty's gradient is ~100x the tracking one. Without objective scaling SLSQP stopped
  // where it started (a vertex of the box); every start must reach the same optimum.
  NmpcSolver solver(params);
  NmpcProblem pb;
  pb.state << 2020, 6229, degToRad(77), 183, degToRad(30);
  pb.last_command << 200, degToRad(30);
  for (int s = 0; s <= params.horizon; ++s) {
    pb.desired[s] = {3612 + 75.0 * s, 4500, degToRad(90), 150};
    if (s < params.horizon) pb.desired_input[s] << 150, 0;
  }
  pb.num_obstacles = 1;
  pb.obstacles[0] = {5000, 6000, 1000};
  double best = 0;
  bool first = true;
  for (double v0 : {200.0, 170.0, 120.0})
    for (double g0 : {30.0, 0.0, -20.0}) {
      InputSequence guess{};
      for (int s = 0; s < params.horizon; ++s) guess[s] << v0, degToRad(g0);
      const SolveResult r = solver.solve(pb, guess);
      ASSERT_FALSE(isFailure(r.status)) << toString(r.status);
      if (first) best = r.cost;
      first = false;
      // Tolerance of the solver (ftol 1e-7 on a cost that carries a large constant); without
      // objective scaling the spread was ~1000, i.e. 4e-3 relative.
      EXPECT_NEAR(r.cost, best, 1e-5 * std::abs(best)) << "start " << v0 << " " << g0;
      EXPECT_LT(r.inputs[0][0], 200.0) << "slows down in obstacle mode";
    }
}

TEST_F(NmpcTest, DefaultSlsqpReachesDebiansLibnloptSlsqpResult) {
  // The default backend is NLopt's SLSQP on arrays sized once, with a faster LSQ subproblem
  // (same mathematics, different round-off); through libnlopt the same algorithm must reach the
  // same point and status.
  ControllerParams lib = params;
  lib.solver.backend = SolverBackend::kNlopt;
  NmpcSolver fast(params), nlopt(lib);
  int same_evaluations = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const NmpcProblem pb = randomProblem(trial % 2 == 0, trial % 4 >= 2);
    const InputSequence guess = randomInputs();
    const SolveResult a = fast.solve(pb, guess), b = nlopt.solve(pb, guess);
    ASSERT_FALSE(isFailure(a.status)) << "trial " << trial << ": " << toString(a.status);
    ASSERT_FALSE(isFailure(b.status)) << "trial " << trial << ": " << toString(b.status);
    EXPECT_NEAR(a.cost, b.cost, 1e-7 * std::max(1.0, std::abs(b.cost))) << "trial " << trial;
    // The command that is flown; later ones can differ more where the cost is flat (both stop
    // at ftol 1e-7).
    EXPECT_NEAR(a.inputs[0][0], b.inputs[0][0], 1e-2) << "trial " << trial;
    EXPECT_NEAR(a.inputs[0][1], b.inputs[0][1], 1e-4) << "trial " << trial;
    same_evaluations += a.evaluations == b.evaluations;
  }
  EXPECT_GE(same_evaluations, 20) << "round-off only: most solves take the same iterations";
}

TEST_F(NmpcTest, IpoptBackendReachesTheSlsqpOptimum) {
  if (!ipoptAvailable()) GTEST_SKIP() << "built without IPOPT";
  NmpcSolver slsqp(params);
  ControllerParams ip = params;
  ip.solver.backend = SolverBackend::kIpopt;
  NmpcSolver ipopt(ip);
  for (int trial = 0; trial < 4; ++trial) {
    const NmpcProblem pb = randomProblem(trial % 2 == 0, trial / 2 == 0);
    const InputSequence guess = randomInputs();
    const SolveResult a = slsqp.solve(pb, guess), b = ipopt.solve(pb, guess);
    ASSERT_FALSE(isFailure(a.status));
    ASSERT_FALSE(isFailure(b.status)) << "ipopt status " << b.nlopt_result;
    EXPECT_TRUE(ipopt.feasible(pb.last_command, b.inputs, 1e-12));
    EXPECT_NEAR(a.cost, b.cost, 1e-4 * std::max(1.0, std::abs(a.cost))) << "trial " << trial;
  }
}

TEST_F(NmpcTest, TimeBoundStopsTheSolveAndIsReported) {
  ControllerParams p = params;
  p.solver.max_time_s = 1e-9;  // already over at the first evaluation
  NmpcSolver solver(p);
  const NmpcProblem pb = randomProblem(true, false);
  const SolveResult r = solver.solve(pb, randomInputs());
  EXPECT_TRUE(r.status == SolverStatus::kMaxTime || isFailure(r.status)) << toString(r.status);
  EXPECT_LE(r.evaluations, 3);
  if (!isFailure(r.status)) EXPECT_TRUE(solver.feasible(pb.last_command, r.inputs, 1e-12));
}

TEST_F(NmpcTest, ProjectionIsFeasibleFromAnyInput) {
  NmpcSolver solver(params);
  InputVector last(100, params.bounds.roll_max_rad);
  InputSequence wild{};
  for (int s = 0; s < params.horizon; ++s) wild[s] << (s % 2 ? 1e6 : -1e6), (s % 2 ? -5.0 : 5.0);
  wild[2][0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(solver.feasible(last, solver.project(last, wild), 1e-12));
}

class FormationControllerTest : public ::testing::Test {
 protected:
  ControllerParams params;
  std::vector<Obstacle> obstacles{{5000, 6000, 1000}};
  ReferenceTrajectory reference{ReferenceDefinition{3000, 4000, degToRad(90), 150, {}}};
  StateVector initial() const {
    StateVector s;
    s << 1500, 3000, degToRad(60), 150, 0;
    return s;
  }
  // Flies a single UAV for `steps` periods and returns the total objective evaluations.
  int fly(FormationController& c, int steps, bool inject_at_10 = false) {
    VehicleModel plant(params.vehicle);
    StateVector s = initial();
    InputVector prev(s[kSpeed], s[kRoll]);
    c.reset(prev);
    int evaluations = 0;
    for (int k = 0; k < steps; ++k) {
      if (inject_at_10 && k == 10) c.injectSolverFailure();
      const auto window = reference.window(k, params.horizon, params.dt_s);
      const ControlOutput& out = c.update(k, s, window, obstacles, nullptr, 0);
      EXPECT_GE(out.command[0], params.bounds.speed_min_mps);
      EXPECT_LE(out.command[0], params.bounds.speed_max_mps);
      EXPECT_LE(std::abs(out.command[1]), params.bounds.roll_max_rad);
      EXPECT_LE(std::abs(out.command[0] - prev[0]), params.speedStepMax() + 1e-12);
      EXPECT_LE(std::abs(out.command[1] - prev[1]), params.rollStepMax() + 1e-12);
      if (inject_at_10 && k == 10) {
        EXPECT_TRUE(out.fallback_used);
        EXPECT_EQ(out.solve.status, SolverStatus::kForcedFallback);
      }
      prev = out.command;
      evaluations += out.solve.evaluations;
      s = plant.step(s, out.command, params.dt_s, params.solver.plant_substeps);
    }
    return evaluations;
  }
};

TEST_F(FormationControllerTest, EveryCommandInsideBoundsAlsoAfterForcedFailure) {
  FormationController c(4, {-500, -288}, params);
  fly(c, 60, /*inject_at_10=*/true);
}

TEST(WarmStartTest, ReducesEvaluationsOverThePaperMission) {
  // Over the whole paper_arrow mission (5 UAVs, 400 steps): starting from the shifted previous
  // plan needs fewer objective evaluations than starting from holding the last command. (Single
  // saturated steps are chaotic either way: SLSQP at a vertex of the box may take 1 or 25.)
  const Scenario warm = loadScenario(std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml");
  Scenario cold = warm;
  cold.controller.solver.warm_start = false;
  auto evaluations = [](const Scenario& sc) {
    InProcessSimulation sim(sc, sc.delay);
    while (!sim.done()) sim.step();
    long total = 0;
    for (const StepRecord& r : sim.records()) total += r.iterations;
    return total;
  };
  const long w = evaluations(warm), c = evaluations(cold);
  EXPECT_LT(w, c) << "warm " << w << " cold " << c;
}

TEST_F(FormationControllerTest, LowerPriorityUavAvoidsAndHigherIgnores) {
  // The paper's priority rule (3.6): paper mode (safe mode replaces the penalty by planes).
  params.avoidance = AvoidanceMode::kPaper;
  FormationController c(3, {250, 144}, params);
  c.reset(InputVector(150, 0));
  const StateVector s = initial();
  const auto window = reference.window(0, params.horizon, params.dt_s);
  NeighbourView nb;
  nb.id = 7;
  nb.age_steps = 1;
  for (int i = 0; i <= params.horizon; ++i) nb.aligned[i] = Position(s[kX] + 150 + 130 * i, s[kY]);
  nb.priority = {false, 0.0, 7};  // in its slot: outranks us
  const ControlOutput& low = c.update(0, s, window, {}, &nb, 1);
  EXPECT_EQ(low.num_avoiding, 1);
  EXPECT_EQ(low.avoiding_ids[0], 7);
  EXPECT_EQ(low.priority_rank, 2);
  nb.priority = {false, 1e6, 7};  // far worse off than us: we ignore it
  const ControlOutput& high = c.update(1, s, window, {}, &nb, 1);
  EXPECT_EQ(high.num_avoiding, 0);
  EXPECT_EQ(high.priority_rank, 1);
  nb.aligned[0] = Position(s[kX] + 1000, s[kY]);  // outside 2 d_D: no penalty either way
  nb.priority = {true, 0.0, 7};
  const ControlOutput& far = c.update(2, s, window, {}, &nb, 1);
  EXPECT_EQ(far.num_avoiding, 0);
  EXPECT_EQ(far.priority_rank, 2);
}

TEST(UavAgentCoreTest, InvalidPlansAreDroppedAndCounted) {
  ControllerParams params;
  UavAgentCore uav(1, {0, 0}, {0, 0, 0, 150, 0}, params, DelayModel({0, 0, 0, 1}, params.dt_s));
  NeighbourPlan p;
  p.id = 2;
  p.step = 0;
  p.plan_length = params.planLength();
  for (int s = 0; s <= params.planLength(); ++s) p.positions[s] = Position(100.0 * s, 500);
  EXPECT_EQ(uav.receivePlan(p), PlanReceipt::kAccepted);
  p.step = 1;
  p.positions[3].x() = std::numeric_limits<double>::infinity();
  std::string why;
  EXPECT_EQ(uav.receivePlan(p, &why), PlanReceipt::kInvalid);
  EXPECT_NE(why.find("positions[3]"), std::string::npos);
  EXPECT_EQ(uav.counters().invalid_plans, 1);
  p.id = 1;
  EXPECT_EQ(uav.receivePlan(p), PlanReceipt::kOwn);
  // At step 1 the valid plan stamped 0 is used with age 1.
  ReferenceTrajectory ref(ReferenceDefinition{0, 0, 0, 150, {}});
  const auto& rec = uav.step(1, ref.window(1, params.horizon, params.dt_s), {});
  ASSERT_EQ(rec.plan_ages_steps.size(), 1u);
  EXPECT_EQ(rec.plan_ages_steps[0], 1);
}
