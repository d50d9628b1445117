#pragma once
// The virtual reference point (2.2, in the heading convention of (2.1)) with a piecewise-constant
// turn-rate schedule, and the formation geometry (2.4).
#include <vector>

#include "skein/model/types.hpp"

namespace skein {

struct TurnSegment {
  double from_s = 0;
  double to_s = 0;
  double rate_radps = 0;  // > 0 turns right (clockwise)
};

struct ReferencePoint {
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0;
  double turn_rate_radps = 0;  // rate held over the control period that starts here
};

// The point flown on at its speed and a constant turn rate w for tau seconds, in closed form
// ((2.2) integrated exactly): what the reference does within a turn segment, and how a UAV
// extrapolates the formation beyond what it knows (the rate held).
void advanceReference(ReferencePoint& p, double w_radps, double tau_s);

struct ReferenceDefinition {
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 150;
  std::vector<TurnSegment> turns;  // non-overlapping; w_r = 0 outside them
};

class ReferenceTrajectory {
 public:
  explicit ReferenceTrajectory(ReferenceDefinition def);
  // Turn rate scheduled at time t (segments are (from, to]; the first one may start at 0).
  double turnRateAt(double t_s) const;
  // Exact state at time t: straight lines and circular arcs integrated in closed form.
  ReferencePoint at(double t_s) const;
  // Points at steps k..k+N, each with the rate held over the period that starts there.
  std::vector<ReferencePoint> window(std::int64_t k, int horizon, double dt_s) const;
  void window(std::int64_t k, int horizon, double dt_s, std::vector<ReferencePoint>& out) const;
  const ReferenceDefinition& definition() const { return def_; }

 private:
  ReferenceDefinition def_;
};

struct FormationOffset {
  double right_m = 0;    // x^dr: to the right of the reference heading
  double forward_m = 0;  // y^dr: along the reference heading
};

// (2.4): the slot's inertial position for a reference point.
Position slotPosition(const ReferencePoint& ref, const FormationOffset& offset);

// How a slot of a rigid formation moves (safe mode): the derivative of (2.4) with the
// reference turning at w_r. With f = (sin psi_r, cos psi_r) and r = (cos psi_r, -sin psi_r),
// d/dt (p_r + x^dr r + y^dr f) = (v_r - w_r x^dr) f + w_r y^dr r: a slot on the inside of a turn
// flies slower, one ahead of the reference point flies off psi_r towards the turn. It turns at
// w_r, so its coordinated-turn roll is atan(v w_r / g).
struct SlotMotion {
  double heading_rad = 0, speed_mps = 0, roll_rad = 0;
};
SlotMotion slotMotion(const ReferencePoint& ref, const FormationOffset& offset, double gravity_mps2);

}  // namespace skein
