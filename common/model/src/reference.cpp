#include "skein/model/reference.hpp"

#include <algorithm>
#include <cmath>

namespace skein {

ReferenceTrajectory::ReferenceTrajectory(ReferenceDefinition def) : def_(std::move(def)) {
  std::sort(def_.turns.begin(), def_.turns.end(),
            [](const TurnSegment& a, const TurnSegment& b) { return a.from_s < b.from_s; });
}

double ReferenceTrajectory::turnRateAt(double t_s) const {
  for (const auto& seg : def_.turns) {
    const bool inside = (t_s > seg.from_s || (seg.from_s <= 0 && t_s >= seg.from_s)) &&
                        t_s <= seg.to_s;
    if (inside) return seg.rate_radps;
  }
  return 0.0;
}

void advanceReference(ReferencePoint& p, double w, double tau) {
  if (tau <= 0) return;
  const double psi0 = p.heading_rad;
  if (std::abs(w) < 1e-12) {
    p.x_m += p.speed_mps * std::sin(psi0) * tau;
    p.y_m += p.speed_mps * std::cos(psi0) * tau;
  } else {
    const double psi1 = psi0 + w * tau;
    const double r = p.speed_mps / w;
    p.x_m += r * (std::cos(psi0) - std::cos(psi1));  // integral of v sin(psi)
    p.y_m += r * (std::sin(psi1) - std::sin(psi0));  // integral of v cos(psi)
    p.heading_rad = psi1;
  }
}

ReferencePoint ReferenceTrajectory::at(double t_s) const {
  ReferencePoint p{def_.x_m, def_.y_m, def_.heading_rad, def_.speed_mps, 0.0};
  double t = 0;
  for (const auto& seg : def_.turns) {
    if (seg.from_s >= t_s) break;
    const double from = std::max(seg.from_s, t);
    advanceReference(p, 0.0, from - t);  // straight gap before the segment
    const double to = std::min(seg.to_s, t_s);
    advanceReference(p, seg.rate_radps, to - from);
    t = to;
  }
  advanceReference(p, 0.0, t_s - t);
  p.heading_rad = wrapAngle(p.heading_rad);
  return p;
}

void ReferenceTrajectory::window(std::int64_t k, int horizon, double dt_s,
                                 std::vector<ReferencePoint>& out) const {
  out.resize(horizon + 1);
  for (int s = 0; s <= horizon; ++s) {
    const double t = static_cast<double>(k + s) * dt_s;
    out[s] = at(t);
    out[s].turn_rate_radps = turnRateAt(t + 0.5 * dt_s);  // the period [t, t + Ts)
  }
}

std::vector<ReferencePoint> ReferenceTrajectory::window(std::int64_t k, int horizon,
                                                        double dt_s) const {
  std::vector<ReferencePoint> out;
  window(k, horizon, dt_s, out);
  return out;
}

Position slotPosition(const ReferencePoint& ref, const FormationOffset& o) {
  const double c = std::cos(ref.heading_rad), s = std::sin(ref.heading_rad);
  return {ref.x_m + c * o.right_m + s * o.forward_m,  // (2.4)
          ref.y_m - s * o.right_m + c * o.forward_m};
}

SlotMotion slotMotion(const ReferencePoint& ref, const FormationOffset& o, double gravity_mps2) {
  const double w = ref.turn_rate_radps;
  const double along = ref.speed_mps - w * o.right_m;  // along f
  const double across = w * o.forward_m;               // along r
  const double sp = std::sin(ref.heading_rad), cp = std::cos(ref.heading_rad);
  const double ve = along * sp + across * cp, vn = along * cp - across * sp;  // east, north
  SlotMotion m;
  m.speed_mps = std::hypot(ve, vn);
  m.heading_rad = std::atan2(ve, vn);  // from north, clockwise (2.1)
  m.roll_rad = std::atan(m.speed_mps * w / gravity_mps2);
  return m;
}

}  // namespace skein
