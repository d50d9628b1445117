#include "skein/model/vehicle.hpp"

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
  // glibc's sincos is bit for bit its sin and cos (checked on 5e7 arguments), at about half the cost.
  ::sincos(s[kHeading], &stage.sin_heading, &stage.cos_heading);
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

StateVector VehicleModel::stepTangent(const StateVector& s, const InputVector& u, double dt_s,
                                      int substeps, double* sens, int columns,
                                      const double* du) const {
  // The same operations as step(), in the same order, with the tangent of each sub-step.
  const double h = dt_s / substeps;
  StateVector x = s;
  for (int i = 0; i < substeps; ++i) {
    std::array<StageTape, 4> st;
    const StateVector k1 = derivative(x, u, st[0]);
    const StateVector k2 = derivative(x + 0.5 * h * k1, u, st[1]);
    const StateVector k3 = derivative(x + 0.5 * h * k2, u, st[2]);
    const StateVector k4 = derivative(x + h * k3, u, st[3]);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    tangentOfSubstep(st.data(), h, sens, columns, du);
  }
  return x;
}

void VehicleModel::tangentRecorded(const StageTape* tape, double dt_s, int substeps, double* sens,
                                   int columns, const double* du) const {
  const double h = dt_s / substeps;
  for (int i = 0; i < substeps; ++i) tangentOfSubstep(tape + 4 * i, h, sens, columns, du);
}

void VehicleModel::tangentOfSubstep(const StageTape* st, double h, double* sens, int columns,
                                    const double* du) const {
  // Forward mode of one RK4 sub-step: for each column, delta+ = delta + h/6 (d1 + 2 d2 + 2 d3 +
  // d4) with d_j = A(x_j) delta_j + B delta_u (the sparse Jacobians of (2.1)). x and y never
  // feed back, so each column needs only its heading, speed and roll components through the
  // stages. The stages' Jacobian entries are computed once for every column; each product is
  // grouped as in (v cos psi) dpsi, (-g tan gamma / v^2) dv, ..., the same bit for bit.
  const double g = params_.gravity_mps2, av = params_.speed_lag_s, ar = params_.roll_lag_s;
  struct StageJacobian {
    double x_psi, x_v, y_psi, y_v, psi_v, psi_gamma;
  } a[4];
  for (int j = 0; j < 4; ++j) {
    const StageTape& t = st[j];
    a[j] = {t.speed_mps * t.cos_heading,
            t.sin_heading,
            -t.speed_mps * t.sin_heading,
            t.cos_heading,
            -g * t.tan_roll / (t.speed_mps * t.speed_mps),
            g * (1.0 + t.tan_roll * t.tan_roll) / t.speed_mps};
  }
  const double next_step[4] = {0.5 * h, 0.5 * h, h, 0};
  // Two columns per pass in SSE2 lanes: each lane does the scalar operations in the scalar order
  // (no fused multiply-add on this target), so the bits are those of one column at a time.
  using Pair = double __attribute__((vector_size(16)));
  const double hs = h / 6.0;
  for (int c = 0; c < columns; c += 2) {
    const bool both = c + 1 < columns;
    double* d0 = sens + 5 * c;
    double* d1 = both ? d0 + 5 : d0;  // an odd last column: the second lane repeats the first
    const Pair du_v = {du[2 * c] / av, du[2 * (c + (both ? 1 : 0))] / av};
    const Pair du_r = {du[2 * c + 1] / ar, du[2 * (c + (both ? 1 : 0)) + 1] / ar};
    Pair d[5], acc[5], cur[5];
    for (int q = 0; q < 5; ++q) {
      d[q] = Pair{d0[q], d1[q]};
      acc[q] = Pair{0, 0};
      cur[q] = d[q];
    }
    for (int j = 0; j < 4; ++j) {
      const StageJacobian& J = a[j];
      const Pair dpsi = cur[kHeading], dv = cur[kSpeed], dg = cur[kRoll];
      Pair r[5];
      r[kX] = J.x_psi * dpsi + J.x_v * dv;
      r[kY] = J.y_psi * dpsi + J.y_v * dv;
      r[kHeading] = J.psi_v * dv + J.psi_gamma * dg;
      r[kSpeed] = -dv / av + du_v;
      r[kRoll] = -dg / ar + du_r;
      // acc += w r with w = 1, 2, 2, 1 (times 1 and 2 are exact: the bits of acc += w * r).
      for (int q = 0; q < 5; ++q) {
        acc[q] += (j == 1 || j == 2) ? 2.0 * r[q] : r[q];
        cur[q] = d[q] + next_step[j] * r[q];
      }
    }
    for (int q = 0; q < 5; ++q) {
      const Pair out = d[q] + hs * acc[q];
      d0[q] = out[0];
      if (both) d1[q] = out[1];
    }
  }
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
