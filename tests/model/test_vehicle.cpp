// The vehicle model (2.1) and its RK4 discretisation (2.5) against closed-form solutions.
#include <gtest/gtest.h>

#include <cmath>

#include "skein/model/vehicle.hpp"

using namespace skein;

class VehicleModelTest : public ::testing::Test {
 protected:
  VehicleModel model{VehicleParams{}};
  static constexpr double kTs = 0.5;
  StateVector fly(StateVector s, const InputVector& u, int periods, int substeps = 4) {
    for (int i = 0; i < periods; ++i) s = model.step(s, u, kTs, substeps);
    return s;
  }
};

TEST_F(VehicleModelTest, StraightFlightMatchesClosedForm) {
  const double psi = degToRad(35), v = 150;
  StateVector s;
  s << 100, -200, psi, v, 0;
  const InputVector u(v, 0);
  const StateVector end = fly(s, u, 40);  // 20 s
  EXPECT_NEAR(end[kX], 100 + v * std::sin(psi) * 20, 1e-6);
  EXPECT_NEAR(end[kY], -200 + v * std::cos(psi) * 20, 1e-6);
  EXPECT_NEAR(end[kHeading], psi, 1e-12);
}

TEST_F(VehicleModelTest, SpeedLagMatchesFirstOrderResponse) {
  // Straight north: v(t) = vc + (v0 - vc) e^{-t/a}, y(t) = vc t + (v0 - vc) a (1 - e^{-t/a}).
  const double v0 = 120, vc = 180, a = model.params().speed_lag_s, t = 10;
  StateVector s;
  s << 0, 0, 0, v0, 0;
  const StateVector end = fly(s, InputVector(vc, 0), 20);
  EXPECT_NEAR(end[kSpeed], vc + (v0 - vc) * std::exp(-t / a), 1e-6);
  EXPECT_NEAR(end[kY], vc * t + (v0 - vc) * a * (1 - std::exp(-t / a)), 1e-4);
  EXPECT_NEAR(end[kX], 0, 1e-9);
}

TEST_F(VehicleModelTest, ConstantRollTurnMatchesCircularArc) {
  const double v = 150, gam = degToRad(20), psi0 = degToRad(90);
  const double w = model.params().gravity_mps2 * std::tan(gam) / v;  // psi_dot
  StateVector s;
  s << 0, 0, psi0, v, gam;
  const double t = 30;
  const StateVector end = fly(s, InputVector(v, gam), 60);
  const double r = v / w;
  EXPECT_NEAR(end[kHeading], psi0 + w * t, 1e-9);
  EXPECT_NEAR(end[kX], r * (std::cos(psi0) - std::cos(psi0 + w * t)), 1e-5);
  EXPECT_NEAR(end[kY], r * (std::sin(psi0 + w * t) - std::sin(psi0)), 1e-5);
  EXPECT_GT(w, 0) << "positive roll turns right (clockwise from north)";
}

TEST_F(VehicleModelTest, RollLagMatchesFirstOrderResponse) {
  StateVector s;
  s << 0, 0, 0, 150, 0;
  const double gc = degToRad(25), a = model.params().roll_lag_s;
  const StateVector end = fly(s, InputVector(150, gc), 2, 16);  // 1 s
  EXPECT_NEAR(end[kRoll], gc * (1 - std::exp(-1.0 / a)), 1e-8);
}

TEST_F(VehicleModelTest, AdjointMatchesFiniteDifferences) {
  StateVector s;
  s << 10, 20, 0.7, 140, 0.2;
  const InputVector u(160, -0.3);
  // Row i of d s+/d s and of d s+/d u is the adjoint of the unit vector e_i.
  StateMatrix Sx;
  InputMatrix Su;
  for (int i = 0; i < kStateDim; ++i) {
    StateVector mu_s = StateVector::Zero();
    InputVector mu_u = InputVector::Zero();
    model.stepAdjoint(s, u, kTs, 2, StateVector::Unit(i), mu_s, mu_u);
    Sx.row(i) = mu_s.transpose();
    Su.row(i) = mu_u.transpose();
  }
  for (int j = 0; j < kStateDim; ++j) {
    StateVector sp = s, sm = s;
    const double h = 1e-6 * std::max(1.0, std::abs(s[j]));
    sp[j] += h;
    sm[j] -= h;
    const StateVector fd = (model.step(sp, u, kTs, 2) - model.step(sm, u, kTs, 2)) / (2 * h);
    EXPECT_LT((fd - Sx.col(j)).norm(), 1e-6 * std::max(1.0, fd.norm())) << "state " << j;
  }
  for (int j = 0; j < kInputDim; ++j) {
    InputVector up = u, um = u;
    const double h = 1e-6 * std::max(1.0, std::abs(u[j]));
    up[j] += h;
    um[j] -= h;
    const StateVector fd = (model.step(s, up, kTs, 2) - model.step(s, um, kTs, 2)) / (2 * h);
    EXPECT_LT((fd - Su.col(j)).norm(), 1e-6 * std::max(1.0, fd.norm())) << "input " << j;
  }
}

TEST_F(VehicleModelTest, RecordedStepIsBitwiseTheStep) {
  // The gradient path predicts with stepRecorded(): it must be the same map as step(), so that
  // the prediction with and without gradient (and the plant) agree to the last bit.
  std::array<StageTape, 4 * 8> tape{};
  for (int trial = 0; trial < 50; ++trial) {
    StateVector s;
    s << 37.0 * trial, -11.0 * trial, -3.0 + 0.13 * trial, 100 + 2.0 * trial, -0.5 + 0.02 * trial;
    const InputVector u(120 + 1.5 * trial, 0.4 - 0.017 * trial);
    for (int substeps : {1, 2, 8}) {
      const StateVector a = model.step(s, u, kTs, substeps);
      const StateVector b = model.stepRecorded(s, u, kTs, substeps, tape.data());
      for (int i = 0; i < kStateDim; ++i) EXPECT_EQ(a[i], b[i]) << "trial " << trial << " substeps " << substeps;
      EXPECT_EQ(tape[0].speed_mps, s[kSpeed]);
      EXPECT_EQ(tape[0].tan_roll, std::tan(s[kRoll]));
    }
  }
}
