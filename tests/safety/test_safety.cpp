// Safe mode: slot kinematics, the tangent of the RK4 map, the safety rows and their
// gradients. Hand-computed cases and finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "skein/controller/controller.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/safety/safety_rows.hpp"
#include "skein/model/reference.hpp"
#include "skein/model/vehicle.hpp"
#include "safety/safety_rows_fixture.hpp"

using namespace skein;

namespace {
ReferencePoint refAt(double heading_deg, double speed, double w) {
  ReferencePoint r;
  r.x_m = 1000;
  r.y_m = 2000;
  r.heading_rad = degToRad(heading_deg);
  r.speed_mps = speed;
  r.turn_rate_radps = w;
  return r;
}
}  // namespace

// ---------------------------------------------------------------- slot kinematics
class SlotMotionTest : public ::testing::Test {};

TEST_F(SlotMotionTest, StraightFlightIsTheReferencesMotion) {
  const SlotMotion m = slotMotion(refAt(90, 150, 0), {-500, -288}, 9.81);
  EXPECT_NEAR(m.heading_rad, degToRad(90), 1e-12);
  EXPECT_NEAR(m.speed_mps, 150, 1e-12);
  EXPECT_NEAR(m.roll_rad, 0, 1e-12);
}

TEST_F(SlotMotionTest, HandComputedTurn) {
  // Slot 577 m ahead, w_r = 0.02 rad/s: velocity (150 along, 0.02 * 577 = 11.54 across, right).
  const SlotMotion tip = slotMotion(refAt(90, 150, 0.02), {0, 577}, 9.81);
  EXPECT_NEAR(tip.speed_mps, std::hypot(150.0, 11.54), 1e-9);
  EXPECT_NEAR(tip.heading_rad, degToRad(90) + std::atan(11.54 / 150.0), 1e-12);
  EXPECT_NEAR(tip.roll_rad, std::atan(std::hypot(150.0, 11.54) * 0.02 / 9.81), 1e-12);
  // Slot 500 m to the right, on the inside of a right turn: 150 - 0.02 * 500 = 140 m/s.
  const SlotMotion inner = slotMotion(refAt(90, 150, 0.02), {500, 0}, 9.81);
  EXPECT_NEAR(inner.speed_mps, 140, 1e-9);
  EXPECT_NEAR(inner.heading_rad, degToRad(90), 1e-12);
  // The outside slot of a left turn flies faster.
  EXPECT_NEAR(slotMotion(refAt(0, 150, -0.02), {500, 0}, 9.81).speed_mps, 160, 1e-9);
}

TEST_F(SlotMotionTest, MatchesTheDerivativeOfTheSlotPosition) {
  // (2.4) along the reference's own arc, differentiated numerically.
  ReferenceDefinition def;
  def.x_m = 3000;
  def.y_m = 4000;
  def.heading_rad = degToRad(90);
  def.speed_mps = 150;
  def.turns = {{0, 100, 0.02}};
  const ReferenceTrajectory ref(def);
  const FormationOffset slot{-500, -288};
  const double t = 40, h = 1e-3;
  const Position a = slotPosition(ref.at(t - h), slot), b = slotPosition(ref.at(t + h), slot);
  const Position v = (b - a) / (2 * h);
  ReferencePoint p = ref.at(t);
  p.turn_rate_radps = 0.02;
  const SlotMotion m = slotMotion(p, slot, 9.81);
  EXPECT_NEAR(m.speed_mps, v.norm(), 1e-5);
  EXPECT_NEAR(m.heading_rad, std::atan2(v.x(), v.y()), 1e-7);
}

// ---------------------------------------------------------------- tangent of the RK4 map
class VehicleTangentTest : public ::testing::Test {
 protected:
  VehicleTangentTest() {
    s << 100, -50, 1.2, 140, 0.3;
    u << 170, -0.4;
    sens[10 + kHeading] = 1.0;
  }
  const VehicleModel model;
  StateVector s;
  InputVector u;
  // Columns: 0, 1 the step's own speed and roll commands, 2 a roll command that enters through
  // the state only (its sensitivity starts as d s / d z = e_heading, as a tail's does).
  double sens[15] = {0};
  const double du[6] = {1, 0, 0, 1, 0, 0};
};

TEST_F(VehicleTangentTest, MatchesFiniteDifferences) {
  const StateVector x = model.stepTangent(s, u, 0.5, 2, sens, 3, du);
  EXPECT_EQ((x - model.step(s, u, 0.5, 2)).norm(), 0.0) << "same integration as step()";
  const double h = 1e-5;
  for (int c = 0; c < 3; ++c) {
    StateVector sp = s, sm = s;
    InputVector up = u, um = u;
    if (c < 2) {
      up[c] += h;
      um[c] -= h;
    } else {
      sp[kHeading] += h;
      sm[kHeading] -= h;
    }
    const StateVector fd = (model.step(sp, up, 0.5, 2) - model.step(sm, um, 0.5, 2)) / (2 * h);
    for (int q = 0; q < 5; ++q) EXPECT_NEAR(sens[5 * c + q], fd[q], 1e-5 * (1 + std::abs(fd[q]))) << c << "," << q;
  }
}

TEST_F(VehicleTangentTest, RecordedStagesGiveTheSameBits) {
  // The safety rows take the horizon's tangent from the objective's recorded stages.
  double sens_recorded[15];
  std::memcpy(sens_recorded, sens, sizeof(sens));
  const StateVector x = model.stepTangent(s, u, 0.5, 3, sens, 3, du);
  StageTape tape[12];
  const StateVector xr = model.stepRecorded(s, u, 0.5, 3, tape);
  model.tangentRecorded(tape, 0.5, 3, sens_recorded, 3, du);
  EXPECT_EQ(std::memcmp(x.data(), xr.data(), sizeof(StateVector)), 0);
  EXPECT_EQ(std::memcmp(sens, sens_recorded, sizeof(sens)), 0);
}

TEST_F(VehicleTangentTest, PairedColumnsAreTheBitsOfOneColumnAtATime) {
  // tangentOfSubstep runs two columns per SSE2 pass (an odd last one alone): every column must
  // be the bits of the scalar forward mode, written here as the sub-step's formula per column.
  const VehicleParams& p = model.params();
  const double h = 0.5 / 3;
  StageTape tape[12];
  model.stepRecorded(s, u, 0.5, 3, tape);
  for (const int columns : {1, 2, 3, 4, 5}) {
    double d[25], ref[25];
    double dus[10];
    for (int i = 0; i < 5 * columns; ++i) d[i] = ref[i] = 0.01 * (i + 1) * (i % 3 == 0 ? -1 : 1);
    for (int i = 0; i < 2 * columns; ++i) dus[i] = 0.3 * i - 0.7;
    model.tangentRecorded(tape, 0.5, 3, d, columns, dus);
    for (int sub = 0; sub < 3; ++sub) {
      const StageTape* st = tape + 4 * sub;
      for (int c = 0; c < columns; ++c) {
        double* col = ref + 5 * c;
        const double du_v = dus[2 * c] / p.speed_lag_s, du_r = dus[2 * c + 1] / p.roll_lag_s;
        double acc[5] = {0, 0, 0, 0, 0}, cur[5];
        std::copy(col, col + 5, cur);
        const double w[4] = {1, 2, 2, 1}, next[4] = {0.5 * h, 0.5 * h, h, 0};
        for (int j = 0; j < 4; ++j) {
          const StageTape& t = st[j];
          double r[5];
          r[kX] = (t.speed_mps * t.cos_heading) * cur[kHeading] + t.sin_heading * cur[kSpeed];
          r[kY] = (-t.speed_mps * t.sin_heading) * cur[kHeading] + t.cos_heading * cur[kSpeed];
          r[kHeading] = (-p.gravity_mps2 * t.tan_roll / (t.speed_mps * t.speed_mps)) * cur[kSpeed] +
                        (p.gravity_mps2 * (1.0 + t.tan_roll * t.tan_roll) / t.speed_mps) * cur[kRoll];
          r[kSpeed] = -cur[kSpeed] / p.speed_lag_s + du_v;
          r[kRoll] = -cur[kRoll] / p.roll_lag_s + du_r;
          for (int q = 0; q < 5; ++q) {
            acc[q] += w[j] * r[q];
            cur[q] = col[q] + next[j] * r[q];
          }
        }
        for (int q = 0; q < 5; ++q) col[q] += (h / 6.0) * acc[q];
      }
    }
    EXPECT_EQ(std::memcmp(d, ref, sizeof(double) * 5 * columns), 0) << columns << " columns";
  }
}

// ---------------------------------------------------------------- safety rows
TEST_F(SafetyRowsTest, DefaultsAreSafeMode) {
  EXPECT_TRUE(params.safe());
  EXPECT_EQ(params.planLength(), params.safety.lookahead_steps);
  EXPECT_EQ(validate(params), "");
}

TEST_F(SafetyRowsTest, ValuesAreTheGeometryOfThePredictedPositions) {
  add({SafetyRow::kPlane, 3, LookaheadKind::kNominal, 0.6, 0.8, 50.0, 2});
  add({SafetyRow::kCircle, 12, LookaheadKind::kNominal, 2000, 300, 400, 0});
  add({SafetyRow::kCircle, 20, LookaheadKind::kEscapeRight, 2500, -200, 300, 1});
  double c[3];
  rows.evaluate(z, c, nullptr);
  LookaheadStates nominal, escape;
  rows.predictLookahead(pb.state, u, sp.tail, 20, nominal);
  rows.predictEscape(pb.state, u, LookaheadKind::kEscapeRight, 20, escape);
  EXPECT_NEAR(c[0] * 100, 50.0 - (0.6 * nominal[3][kX] + 0.8 * nominal[3][kY]), 1e-9);
  EXPECT_NEAR(c[1] * 100, 400 - std::hypot(nominal[12][kX] - 2000, nominal[12][kY] - 300), 1e-9);
  EXPECT_NEAR(c[2] * 100, 300 - std::hypot(escape[20][kX] - 2500, escape[20][kY] + 200), 1e-9);
  // The escape turn goes right (heading grows) at the roll bound, slowing towards speed_min.
  EXPECT_GT(escape[20][kHeading], nominal[20][kHeading] + 0.2);
  EXPECT_LT(escape[20][kSpeed], nominal[20][kSpeed] - 10);
  EXPECT_NEAR(escape[20][kRoll], params.bounds.roll_max_rad, 0.01);
}

TEST_F(SafetyRowsTest, TheEscapeDiscHoldsTheRestOfTheTurn) {
  // The osculating disc at s: every later point of the escape turn (roll at its bound, speed
  // falling) lies inside it, so its clearance from an obstacle bounds theirs (Tait-Kneser).
  LookaheadStates escape;
  rows.predictEscape(pb.state, u, LookaheadKind::kEscapeRight, kMaxObstacleLookahead, escape);
  const int s0 = 30;
  const EscapeDisc disc = escapeDisc(escape[s0], LookaheadKind::kEscapeRight, 9.81);
  EXPECT_GT(disc.radius_m, 1000.0);
  for (int s = s0 + 1; s <= kMaxObstacleLookahead; ++s)
    EXPECT_LE((escape[s].head<2>() - disc.centre).norm(), disc.radius_m + 0.5) << "step " << s;
  // Its value: the centre's distance from the obstacle less the radius, on the turn's side.
  const Position far_left(escape[s0][kX] - 9000, escape[s0][kY]);
  const double v = escapeDiscClearance(escape[s0], LookaheadKind::kEscapeRight, 9.81, far_left);
  EXPECT_NEAR(v, (disc.centre - far_left).norm() - disc.radius_m, 1e-9);
  const EscapeDisc left = escapeDisc(escape[s0], LookaheadKind::kEscapeLeft, 9.81);
  EXPECT_GT(left.radius_m, 10 * disc.radius_m);  // rolled right: a left loiter is far off
}

TEST_F(SafetyRowsTest, JacobianMatchesFiniteDifferences) {
  // Rows in the order SafeFormationController sorts them: s <= N, then each continuation by step.
  add({SafetyRow::kPlane, 2, LookaheadKind::kNominal, -0.6, 0.8, 10.0, 2});
  add({SafetyRow::kCircle, 5, LookaheadKind::kEscapeLeft, 900, 400, 200, 0});
  add({SafetyRow::kPlane, 9, LookaheadKind::kNominal, 0.6, 0.8, 50.0, 2});
  add({SafetyRow::kPlane, 20, LookaheadKind::kNominal, 0.0, -1.0, -30.0, 3});
  add({SafetyRow::kCircle, 14, LookaheadKind::kEscapeLeft, 2000, 900, 400, 0});
  add({SafetyRow::kCircle, 40, LookaheadKind::kEscapeLeft, 4000, 1500, 400, 0});
  add({SafetyRow::kDisc, 40, LookaheadKind::kEscapeLeft, 4000, 1500, 400, 0});
  add({SafetyRow::kCircle, 30, LookaheadKind::kEscapeRight, 3000, -1500, 400, 1});
  add({SafetyRow::kDisc, 30, LookaheadKind::kEscapeRight, 3000, -1500, 400, 1});
  const int m = sp.num_rows;
  const std::vector<double> c = expectJacobianMatchesFiniteDifferences();
  // Values with and without the Jacobian are the same.
  std::vector<double> c2(m);
  rows.evaluate(z, c2.data(), nullptr);
  for (int r = 0; r < m; ++r) EXPECT_EQ(c[r], c2[r]);
}

TEST_F(SafetyRowsTest, RowsAfterTheObjectiveAreTheSameBits) {
  // SLSQP evaluates the rows where it has just evaluated the objective: the horizon is taken
  // from that prediction (with and without its recorded stages), the same bits as integrated.
  addRowsOfEveryPass();
  const auto [m, n, c, jac] = freshRowsAndJacobian();
  for (const bool with_gradient : {true, false}) {
    NmpcSolver reused(params, kMaxSafetyRows);
    SafetyRows reused_rows(reused);
    reused_rows.bind(pb, sp);
    double grad[2 * kMaxHorizon];
    InputSequence from_z{};  // the inputs as the solver forms them from z
    for (int s = 0; s < params.horizon; ++s)
      from_z[s] << z[2 * s] * reused.scale()[2 * s], z[2 * s + 1] * reused.scale()[2 * s + 1];
    reused.cost(pb, from_z, with_gradient ? grad : nullptr);
    std::vector<double> c2(m), jac2(static_cast<std::size_t>(m * n));
    reused_rows.evaluate(z, c2.data(), jac2.data());
    EXPECT_EQ(std::memcmp(c.data(), c2.data(), sizeof(double) * m), 0) << with_gradient;
    EXPECT_EQ(std::memcmp(jac.data(), jac2.data(), sizeof(double) * m * n), 0) << with_gradient;
  }
}

TEST_F(SafetyRowsTest, ContinuationsFlownAgainAreTheSameBits) {
  // A line-search point is evaluated without the Jacobian, then with it (and violation()
  // re-evaluates the solution): the continuations are replayed from their recorded flight. The
  // replay must give the bits of a fresh solver, and a flight from another point must not be
  // replayed.
  addRowsOfEveryPass();
  const auto [m, n, c, jac] = freshRowsAndJacobian();
  double other[2 * kMaxHorizon];
  std::copy(z, z + n, other);
  other[n - 1] *= 0.5;  // another roll command u(k+N-1): another continuation
  std::vector<double> c2(m), jac2(static_cast<std::size_t>(m * n)), c_other(m);
  NmpcSolver reused(params, kMaxSafetyRows);
  SafetyRows reused_rows(reused);
  reused_rows.bind(pb, sp);
  reused_rows.evaluate(z, c2.data(), nullptr);  // recorded without the Jacobian
  reused_rows.evaluate(z, c2.data(), jac2.data());  // replayed with it
  EXPECT_EQ(std::memcmp(c.data(), c2.data(), sizeof(double) * m), 0);
  EXPECT_EQ(std::memcmp(jac.data(), jac2.data(), sizeof(double) * m * n), 0);
  reused_rows.evaluate(other, c_other.data(), nullptr);
  EXPECT_NE(c_other[m - 1], c[m - 1]) << "the other point's continuation is flown, not replayed";
  reused_rows.evaluate(z, c2.data(), jac2.data());
  EXPECT_EQ(std::memcmp(c.data(), c2.data(), sizeof(double) * m), 0);
  EXPECT_EQ(std::memcmp(jac.data(), jac2.data(), sizeof(double) * m * n), 0);
  // Another tail (the problem of the next step) is not replayed either.
  sp.tail.heading_rad += 0.2;
  const Evaluated next = freshRowsAndJacobian();
  reused_rows.evaluate(z, c2.data(), nullptr);
  EXPECT_EQ(std::memcmp(next.c.data(), c2.data(), sizeof(double) * m), 0);
  EXPECT_NE(next.c[2], c[2]) << "the new tail changes the nominal continuation's row";
}

TEST_F(SafetyRowsTest, ViolationIsTheWorstRowInMetres) {
  EXPECT_EQ(rows.violation(u), -std::numeric_limits<double>::infinity());
  LookaheadStates nominal;
  rows.predictLookahead(pb.state, u, sp.tail, 10, nominal);
  // A plane 30 m beyond the predicted point at s = 10.
  add({SafetyRow::kPlane, 10, LookaheadKind::kNominal, 1.0, 0.0, nominal[10][kX] + 30.0, 2});
  EXPECT_NEAR(rows.violation(u), 30.0, 1e-6);
}

TEST_F(SafetyRowsTest, SolverKeepsARowTheUnconstrainedOptimumViolates) {
  // Straight east at the slot's speed is optimal; a plane 10 m north of the straight path at
  // s = 8 forces the plan north.
  for (int s = 0; s <= params.horizon; ++s) {
    pb.desired[s] = {150.0 * 0.5 * s, 0.0, degToRad(90), 150};
    if (s < params.horizon) pb.desired_input[s] << 150, 0;
  }
  sp.tail = {degToRad(90), 0, 0};
  InputSequence guess{};
  for (int s = 0; s < params.horizon; ++s) guess[s] << 150, 0;
  const SolveResult free = solver.solve(pb, guess, &rows);
  ASSERT_FALSE(isFailure(free.status));
  LookaheadStates x;
  rows.predictLookahead(pb.state, free.inputs, sp.tail, 8, x);
  EXPECT_NEAR(x[8][kY], 0.0, 1.0);
  add({SafetyRow::kPlane, 8, LookaheadKind::kNominal, 0.0, 1.0, 10.0, 2});  // y(k+8) >= 10
  const SolveResult held = solver.solve(pb, guess, &rows);
  ASSERT_FALSE(isFailure(held.status)) << toString(held.status);
  EXPECT_LE(rows.violation(held.inputs), 1e-3);
  EXPECT_TRUE(solver.feasible(pb.last_command, held.inputs, 1e-9));
}
