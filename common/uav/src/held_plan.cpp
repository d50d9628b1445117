#include "skein/uav/held_plan.hpp"

#include <algorithm>
#include <cmath>

namespace skein {

namespace {

// The plan's last point and its last segment, turned by the last segments' angle each step.
struct Continuation {
  Position end = Position::Zero();
  double step_m = 0;
  double angle_rad = 0;  // of the last segment, counter-clockwise from +x
  double turn_rad = 0;   // per step, counter-clockwise
};

Continuation continuation(const NeighbourPlan& p) {
  Continuation c;
  const int L = p.plan_length;
  c.end = p.positions[static_cast<std::size_t>(L)];
  if (L < 1) return c;
  const Position last = c.end - p.positions[static_cast<std::size_t>(L - 1)];
  c.step_m = last.norm();
  c.angle_rad = std::atan2(last.y(), last.x());
  if (L >= 2) {
    const Position before = p.positions[static_cast<std::size_t>(L - 1)] - p.positions[static_cast<std::size_t>(L - 2)];
    const double cross = before.x() * last.y() - before.y() * last.x();
    c.turn_rad = std::atan2(cross, before.dot(last));
  }
  return c;
}

}  // namespace

Position heldPosition(const NeighbourPlan& last, std::int64_t k) {
  const std::int64_t s = std::max<std::int64_t>(0, k - last.step);
  if (s <= last.plan_length) return last.positions[static_cast<std::size_t>(s)];
  Continuation c = continuation(last);
  Position p = c.end;
  for (std::int64_t i = last.plan_length; i < s; ++i) {
    c.angle_rad += c.turn_rad;
    p += c.step_m * Position(std::cos(c.angle_rad), std::sin(c.angle_rad));
  }
  return p;
}

NeighbourPlan heldPlan(const NeighbourPlan& last, std::int64_t k) {
  NeighbourPlan out = last;
  out.step = k;
  for (int s = 0; s <= last.plan_length; ++s) out.positions[static_cast<std::size_t>(s)] = heldPosition(last, k + s);
  return out;
}

VehicleState heldState(const NeighbourPlan& last, std::int64_t k, double dt_s, double gravity_mps2) {
  const Position p = heldPosition(last, k);
  const Position next = heldPosition(last, k + 1);
  const Position after = heldPosition(last, k + 2);
  const Position d1 = next - p, d2 = after - next;
  VehicleState s;
  s.x_m = p.x();
  s.y_m = p.y();
  s.heading_rad = std::atan2(d1.x(), d1.y());  // from north, clockwise
  s.speed_mps = d1.norm() / dt_s;
  // Clockwise turn per step (heading rate), from the two segments.
  const double turn = -std::atan2(d1.x() * d2.y() - d1.y() * d2.x(), d1.dot(d2));
  s.roll_rad = s.speed_mps > 0 ? std::atan(s.speed_mps * (turn / dt_s) / gravity_mps2) : 0;
  return s;
}

NeighbourPlan planFromState(int id, std::int64_t step, const VehicleState& state, const InputVector& command,
                            const VehicleModel& model, double dt_s, int substeps, int plan_length) {
  NeighbourPlan out;
  out.id = id;
  out.step = step;
  out.plan_length = plan_length;
  StateVector s = state.vector();
  for (int i = 0; i <= plan_length; ++i) {
    const VehicleState v = VehicleState::fromVector(s);
    out.positions[static_cast<std::size_t>(i)] = Position(v.x_m, v.y_m);
    s = model.step(s, command, dt_s, substeps);
  }
  return out;
}

}  // namespace skein
