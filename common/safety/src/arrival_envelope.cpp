#include "skein/safety/arrival_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skein {

ArrivalEnvelope::ArrivalEnvelope(const ControllerParams& params, ArrivalEnvelopeParams envelope)
    : params_(params), envelope_(envelope) {
  tan_roll_ = std::tan(envelope_.roll_share * params_.bounds.roll_max_rad);
  lag_share_ = 1 - std::exp(-params_.dt_s / params_.vehicle.speed_lag_s);
}

double ArrivalEnvelope::allowedAngle_rad(double cross_track_m, double speed_mps) const {
  const double r = speed_mps * speed_mps / (params_.vehicle.gravity_mps2 * tan_roll_);
  return std::acos(std::max(-1.0, 1.0 - std::abs(cross_track_m) / r));
}

double ArrivalEnvelope::alongAtCrossing_m(const SlotTrackError& now, double angle_rad,
                                          double speed_mps) const {
  const double closing_mps = speed_mps * std::abs(std::sin(angle_rad));
  if (!(closing_mps > 1e-6)) return std::numeric_limits<double>::infinity();
  const double t_s = std::abs(now.cross_m) / closing_mps;
  return now.along_m - (speed_mps * std::cos(angle_rad) - now.speed_mps) * t_s;
}

SlotTrackError ArrivalEnvelope::trackError(const ReferencePoint& ref, const FormationOffset& slot,
                                           double x_m, double y_m) const {
  const Position sp = slotPosition(ref, slot);  // (2.4)
  const SlotMotion m = slotMotion(ref, slot, params_.vehicle.gravity_mps2);
  SlotTrackError t;
  t.heading_rad = m.heading_rad;
  t.speed_mps = m.speed_mps;
  t.roll_rad = m.roll_rad;
  const double dx = x_m - sp.x(), dy = y_m - sp.y();
  t.cross_m = dx * std::cos(t.heading_rad) - dy * std::sin(t.heading_rad);
  t.along_m = -(dx * std::sin(t.heading_rad) + dy * std::cos(t.heading_rad));
  return t;
}

bool ArrivalEnvelope::plan(const StateVector& state, const std::vector<ReferencePoint>& window,
                           const FormationOffset& slot, NmpcProblem& pb,
                           LookaheadTail& tail) {
  const ArrivalEnvelopeParams& ep = envelope_;
  const SlotTrackError now = trackError(window[0], slot, state[kX], state[kY]);
  const double dist = std::hypot(now.cross_m, now.along_m);
  const double angle = wrapAngle(state[kHeading] - now.heading_rad);  // > 0: right of the track
  const bool closing = now.cross_m * angle < 0;  // turned towards the track
  // On the track and aligned: released, and not engaged again (the allowed angle goes to 0 on
  // the track, so without this a UAV catching up along it would switch every step).
  const bool aligned =
      std::abs(now.cross_m) < ep.aligned_cross_m && std::abs(angle) < ep.aligned_heading_rad;
  if (!engaged_) {
    engaged_ = dist > ep.engage_min_m && closing && !aligned &&
               std::abs(angle) > allowedAngle_rad(now.cross_m, state[kSpeed]) &&
               std::abs(alongAtCrossing_m(now, angle, state[kSpeed])) < ep.near_slot_m;
  } else if (dist < ep.release_m || aligned ||
             (!closing && std::abs(now.cross_m) > ep.receding_cross_m)) {
    engaged_ = false;
  }
  if (!engaged_) return false;

  // The roll-out on the NMPC's grid: kinematic_point.hpp's vehicle (as the
  // form-up guide's), steering onto the envelope's course at each step's slot.
  const int N = params_.horizon;
  const double g = params_.vehicle.gravity_mps2, dt = params_.dt_s;
  const InputBounds& b = params_.bounds;
  KinematicPoint q{state[kX], state[kY], state[kHeading], state[kSpeed]};
  for (int s = 0; s <= N; ++s) {
    const SlotTrackError t = s == 0 ? now : trackError(window[s], slot, q.x, q.y);
    const double psi = q.psi, v = q.v;
    pb.desired[s] = {q.x, q.y, psi, v};
    // The envelope's course offset from the track here, towards it.
    const double delta =
        -std::copysign(std::min(allowedAngle_rad(t.cross_m, v), ep.max_offset_rad), t.cross_m);
    if (s == N) {
      // The look-ahead (the published plan, the planes) goes on along the envelope's course
      // at k+N, not the roll-out's last heading, which may still be steeper.
      tail = {t.heading_rad + delta, window[s].turn_rate_radps, t.roll_rad};
      break;
    }
    const double rate =
        ep.heading_gain_ps * wrapAngle(t.heading_rad + delta - psi) + window[s].turn_rate_radps;
    const double roll = std::clamp(std::atan(v * rate / g), -b.roll_max_rad, b.roll_max_rad);
    // Along the track the UAV makes v cos(delta): faster by 1 / cos(delta) to keep up.
    const double speed =
        std::clamp((t.speed_mps + ep.speed_gain_ps * t.along_m) / std::max(std::cos(delta), 0.5),
                   b.speed_min_mps, b.speed_max_mps);
    pb.desired_input[s] << speed, roll;
    q = advanceKinematic(q, pb.desired_input[s], dt, lag_share_, g);
  }
  return true;
}

}  // namespace skein
