#include "skein/vehicle.hpp"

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
  const double v = s[kSpeed];
  StateVector d;
  d[kX] = v * std::sin(s[kHeading]);  // (2.1): psi from north, clockwise
  d[kY] = v * std::cos(s[kHeading]);
  d[kHeading] = params_.gravity_mps2 * std::tan(s[kRoll]) / v;
  d[kSpeed] = (u[kCmdSpeed] - v) / params_.speed_lag_s;
  d[kRoll] = (u[kCmdRoll] - s[kRoll]) / params_.roll_lag_s;
  return d;
}

StateVector VehicleModel::step(const StateVector& s, const InputVector& u, double dt_s,
                               int substeps) const {
  const double h = dt_s / substeps;
  StateVector x = s;
  for (int i = 0; i < substeps; ++i) {
    const StateVector k1 = derivative(x, u);
    const StateVector k2 = derivative(x + 0.5 * h * k1, u);
    const StateVector k3 = derivative(x + 0.5 * h * k2, u);
    const StateVector k4 = derivative(x + h * k3, u);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

void VehicleModel::vectorJacobian(const StateVector& s, const StateVector& w, StateVector& wA,
                                  InputVector& wB) const {
  const double psi = s[kHeading], v = s[kSpeed], gam = s[kRoll];
  const double sp = std::sin(psi), cp = std::cos(psi);
  const double tg = std::tan(gam), g = params_.gravity_mps2;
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
  constexpr int kMaxSubsteps = 64;
  const double h = dt_s / substeps;
  std::array<StateVector, kMaxSubsteps + 1> xs;  // sub-step start states
  xs[0] = s;
  for (int i = 0; i < substeps; ++i) xs[i + 1] = step(xs[i], u, h, 1);
  StateVector mu = mu_next;
  StateVector a;
  InputVector b;
  for (int i = substeps - 1; i >= 0; --i) {
    const StateVector& x = xs[i];
    const StateVector k1 = derivative(x, u);
    const StateVector x2 = x + 0.5 * h * k1;
    const StateVector k2 = derivative(x2, u);
    const StateVector x3 = x + 0.5 * h * k2;
    const StateVector k3 = derivative(x3, u);
    const StateVector x4 = x + h * k3;
    // x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4), k_j = f(x_j): back-propagate stage by stage.
    StateVector mu_x = mu;
    StateVector mu_k4 = (h / 6.0) * mu;
    StateVector mu_k3 = (h / 3.0) * mu;
    StateVector mu_k2 = (h / 3.0) * mu;
    StateVector mu_k1 = (h / 6.0) * mu;
    vectorJacobian(x4, mu_k4, a, b);  // mu through k4 = f(x4), x4 = x + h k3
    mu_u += b;
    mu_x += a;
    mu_k3 += h * a;
    vectorJacobian(x3, mu_k3, a, b);  // x3 = x + h/2 k2
    mu_u += b;
    mu_x += a;
    mu_k2 += 0.5 * h * a;
    vectorJacobian(x2, mu_k2, a, b);  // x2 = x + h/2 k1
    mu_u += b;
    mu_x += a;
    mu_k1 += 0.5 * h * a;
    vectorJacobian(x, mu_k1, a, b);
    mu_u += b;
    mu_x += a;
    mu = mu_x;
  }
  mu_s += mu;
}

}  // namespace skein
