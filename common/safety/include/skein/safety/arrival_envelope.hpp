#pragma once
// Safe mode's arrival envelope. A UAV at speed v flying arcs at roll gamma turns on a radius
// r = v^2 / (g tan gamma): 4 km at 150 m/s and 30 deg, 7 km at 200 m/s. Heading for its slot's
// track at an angle delta to it, it needs a cross-track distance of r (1 - cos delta) to turn
// onto the track, and overshoots by what it lacks. The tracking cost of (3.2) over the 2.5 s
// horizon cannot see that coming: at equilibrium it steers about e / 600 m towards the track
// (the heading weight's look-ahead), so UAVs from kilometres away arrive steeply and overshoot
// into their neighbours' slots (docs/safe-mode.md). A UAV closing on the track faster than the envelope allows, delta > acos(1 - |e| / r)
// at a share of the roll bound, flies the envelope instead: its cost tracks a roll-out of the
// course "the track's heading plus the envelope's angle" with the speed that keeps its progress
// along the track, which meets the track tangentially on an arc it can fly. The envelope only
// shapes the cost: the hard rows keep the UAV safe whatever it proposes. Pure: a function of
// the state, the reference window and the slot at step k, with one bit of state (engaged).
#include <vector>

#include "skein/safety/kinematic_point.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/safety/safety_rows.hpp"
#include "skein/controller/params.hpp"
#include "skein/model/reference.hpp"

namespace skein {

struct ArrivalEnvelopeParams {
  double roll_share = 0.6;        // the envelope's arcs at this share of the roll bound (18 deg)
  double engage_min_m = 150;      // engaged only farther than this from the slot ...
  double release_m = 100;         // ... and released this close to it,
  double aligned_cross_m = 30;    // or on the track within this
  double aligned_heading_rad = 0.05;  // and this of its heading,
  double receding_cross_m = 300;  // or turned away from the track this far from it
  // Only an arrival that meets the track (straight on at its heading and speed) within this of
  // the slot along it: the overshoot then carries the UAV into its neighbours' slots. Farther
  // behind, the slot tracking turns it onto the track while it catches up, sooner than the
  // envelope would. The form-up guide's engage_m: "far from the slot".
  double near_slot_m = 600;
  double heading_gain_ps = 0.25;  // roll-out: commanded turn rate per rad of course error
  double speed_gain_ps = 0.1;     // roll-out: speed above the slot's per m the slot is ahead
  double max_offset_rad = 1.2;    // the envelope's angle is capped here (69 deg)
};

// Where a UAV is relative to its slot's track at one step.
struct SlotTrackError {
  double cross_m = 0;   // to the right of the slot's track
  double along_m = 0;   // > 0: the slot is ahead of the UAV
  double heading_rad = 0, speed_mps = 0, roll_rad = 0;  // the slot's motion (slotMotion)
};

class ArrivalEnvelope {
 public:
  explicit ArrivalEnvelope(const ControllerParams& params, ArrivalEnvelopeParams envelope = {});

  // The largest angle to the track from which an arc at roll_share of the roll bound, flown at
  // speed_mps, meets the track tangentially: acos(1 - |cross_track_m| / r).
  double allowedAngle_rad(double cross_track_m, double speed_mps) const;
  // Where along the track, relative to the slot, the UAV meets it flying straight on at its
  // heading and speed (> 0: behind the slot); infinite when it flies parallel to the track
  // (meaningful only for a UAV turned towards the track).
  double alongAtCrossing_m(const SlotTrackError& now, double angle_rad, double speed_mps) const;
  SlotTrackError trackError(const ReferencePoint& ref, const FormationOffset& slot, double x_m,
                            double y_m) const;
  // Decides engagement from the state at k (hysteresis: engage_min_m / release_m; never engaged
  // while aligned on the track; released aligned or receding); when engaged, writes the
  // problem's desired states s = 0..N, desired inputs and the look-ahead's tail from the
  // envelope's roll-out and returns true.
  bool plan(const StateVector& state, const std::vector<ReferencePoint>& window,
            const FormationOffset& slot, NmpcProblem& problem, LookaheadTail& tail);
  bool engaged() const { return engaged_; }
  void reset() { engaged_ = false; }

 private:
  ControllerParams params_;
  ArrivalEnvelopeParams envelope_;
  double tan_roll_ = 0;   // tan(roll_share * roll bound)
  double lag_share_ = 0;  // 1 - exp(-dt / alpha_v): the speed lag over one step
  bool engaged_ = false;
};

}  // namespace skein
