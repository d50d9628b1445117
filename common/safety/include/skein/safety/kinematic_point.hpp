#pragma once
// The roll-outs' vehicle of safe mode's form-up guide and arrival envelope: (2.1) with the roll
// lag left out. The speed lags its command exactly over h_s (lag_share = 1 - exp(-h_s /
// alpha_v)); the roll is flown as commanded, in a coordinated turn at the mean speed.
#include <cmath>

#include "skein/model/types.hpp"

namespace skein {

struct KinematicPoint {
  double x, y, psi, v;  // m, m, rad (from north, clockwise), m/s
};

inline KinematicPoint advanceKinematic(const KinematicPoint& q, const InputVector& cmd,
                                       double h_s, double lag_share, double gravity_mps2) {
  KinematicPoint n = q;
  n.v = q.v + (cmd[kCmdSpeed] - q.v) * lag_share;
  const double v_mid = 0.5 * (q.v + n.v);
  n.psi = q.psi + gravity_mps2 * std::tan(cmd[kCmdRoll]) / v_mid * h_s;
  const double psi_mid = 0.5 * (q.psi + n.psi);
  n.x = q.x + v_mid * h_s * std::sin(psi_mid);
  n.y = q.y + v_mid * h_s * std::cos(psi_mid);
  return n;
}

}  // namespace skein
