#include "skein/vehicle.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace skein {

StateVector VehicleState::vector() const {
  StateVector s;
  s << x_m, y_m, heading_rad, speed_mps, roll_rad;
  return s;
}

VehicleState VehicleState::fromVector(const StateVector& s) {
  return {s[kX], s[kY], s[kHeading], s[kSpeed], s[kRoll]};
}

StateVector VehicleModel::derivative(const StateVector& s, const InputVector& u) const {
  StageTape stage;
  return derivative(s, u, stage);
}

StateVector VehicleModel::derivative(const StateVector& s, const InputVector& u,
                                     StageTape& stage) const {
  const double v = s[kSpeed];
  stage.speed_mps = v;
  stage.sin_heading = std::sin(s[kHeading]);
  stage.cos_heading = std::cos(s[kHeading]);
  stage.tan_roll = std::tan(s[kRoll]);
  StateVector d;
  d[kX] = v * stage.sin_heading;  // (2.1): psi from north, clockwise
  d[kY] = v * stage.cos_heading;
  d[kHeading] = params_.gravity_mps2 * stage.tan_roll / v;
  d[kSpeed] = (u[kCmdSpeed] - v) / params_.speed_lag_s;
  d[kRoll] = (u[kCmdRoll] - s[kRoll]) / params_.roll_lag_s;
  return d;
}

StateVector VehicleModel::step(const StateVector& s, const InputVector& u, double dt_s,
                               int substeps) const {
  const double h = dt_s / substeps;
  StateVector x = s;
  StageTape unused;
  for (int i = 0; i < substeps; ++i) {
    const StateVector k1 = derivative(x, u, unused);
    const StateVector k2 = derivative(x + 0.5 * h * k1, u, unused);
    const StateVector k3 = derivative(x + 0.5 * h * k2, u, unused);
    const StateVector k4 = derivative(x + h * k3, u, unused);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

StateVector VehicleModel::stepRecorded(const StateVector& s, const InputVector& u, double dt_s,
                                       int substeps, StageTape* tape) const {
  // The same operations as step(), in the same order.
  const double h = dt_s / substeps;
  StateVector x = s;
  for (int i = 0; i < substeps; ++i, tape += 4) {
    const StateVector k1 = derivative(x, u, tape[0]);
    const StateVector k2 = derivative(x + 0.5 * h * k1, u, tape[1]);
    const StateVector k3 = derivative(x + 0.5 * h * k2, u, tape[2]);
    const StateVector k4 = derivative(x + h * k3, u, tape[3]);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

void VehicleModel::vectorJacobian(const StageTape& st, const StateVector& w, StateVector& wA,
                                  InputVector& wB) const {
  const double v = st.speed_mps, sp = st.sin_heading, cp = st.cos_heading, tg = st.tan_roll;
  const double g = params_.gravity_mps2;
  wA[kX] = 0;
  wA[kY] = 0;
  wA[kHeading] = v * cp * w[kX] - v * sp * w[kY];
  wA[kSpeed] = sp * w[kX] + cp * w[kY] - g * tg / (v * v) * w[kHeading] - w[kSpeed] / params_.speed_lag_s;
  wA[kRoll] = g * (1.0 + tg * tg) / v * w[kHeading] - w[kRoll] / params_.roll_lag_s;
  wB[kCmdSpeed] = w[kSpeed] / params_.speed_lag_s;
  wB[kCmdRoll] = w[kRoll] / params_.roll_lag_s;
}

void VehicleModel::stepAdjoint(const StateVector& s, const InputVector& u, double dt_s,
                               int substeps, const StateVector& mu_next, StateVector& mu_s,
                               InputVector& mu_u) const {
  std::array<StageTape, 4 * kMaxModelSubsteps> tape;
  const int n = std::min(substeps, kMaxModelSubsteps);
  stepRecorded(s, u, dt_s, n, tape.data());
  stepAdjointRecorded(tape.data(), dt_s, n, mu_next, mu_s, mu_u);
}

void VehicleModel::stepAdjointRecorded(const StageTape* tape, double dt_s, int substeps,
                                       const StateVector& mu_next, StateVector& mu_s,
                                       InputVector& mu_u) const {
  const double h = dt_s / substeps;
  StateVector mu = mu_next;
  StateVector a;
  InputVector b;
  for (int i = substeps - 1; i >= 0; --i) {
    const StageTape* st = tape + 4 * i;  // stages x1 = x, x2 = x + h/2 k1, x3 = x + h/2 k2, x4 = x + h k3
    // x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4), k_j = f(x_j): back-propagate stage by stage.
    StateVector mu_x = mu;
    StateVector mu_k4 = (h / 6.0) * mu;
    StateVector mu_k3 = (h / 3.0) * mu;
    StateVector mu_k2 = (h / 3.0) * mu;
    StateVector mu_k1 = (h / 6.0) * mu;
    vectorJacobian(st[3], mu_k4, a, b);  // mu through k4 = f(x4), x4 = x + h k3
    mu_u += b;
    mu_x += a;
    mu_k3 += h * a;
    vectorJacobian(st[2], mu_k3, a, b);  // x3 = x + h/2 k2
    mu_u += b;
    mu_x += a;
    mu_k2 += 0.5 * h * a;
    vectorJacobian(st[1], mu_k2, a, b);  // x2 = x + h/2 k1
    mu_u += b;
    mu_x += a;
    mu_k1 += 0.5 * h * a;
    vectorJacobian(st[0], mu_k1, a, b);
    mu_u += b;
    mu_x += a;
    mu = mu_x;
  }
  mu_s += mu;
}

}  // namespace skein
