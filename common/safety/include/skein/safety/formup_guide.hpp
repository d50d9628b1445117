#pragma once
// Safe mode's form-up guide: a path to the slot planned round the obstacles over a minute, far
// beyond the NMPC's 2.5 s horizon. The tracking cost of (3.2) pursues the slot's present position
// over the horizon: a UAV kilometres behind its slot speeds up (which widens its turn: 4 km of
// radius at 150 m/s, 7 km at 200 m/s) and heads for the slot through whatever lies between, and
// meets an obstacle too fast to pass it on the slot's side. The guide rolls out a small library of
// manoeuvres (a roll and a speed held for a while, then pursuit of the slot that passes the
// obstacles, grown by a buffer, on one side) with a kinematic model, and keeps the one that
// reaches the slot first and stays clear; the NMPC then tracks its first N steps instead of the
// slot. The guide only shapes the cost: the hard rows of the safe mode keep the UAV safe whatever
// it proposes. Pure: a function of the state, the reference point and the obstacles at step k.
#include <array>
#include <vector>

#include "skein/safety/kinematic_point.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/controller/params.hpp"
#include "skein/model/reference.hpp"

namespace skein {

struct FormUpGuideParams {
  double engage_m = 600;     // the guide takes over beyond this distance from the slot ...
  double release_m = 350;    // ... and hands back to the slot below this one
  double horizon_s = 60;     // how far each manoeuvre is rolled out
  double arrive_m = 100;     // a manoeuvre has arrived when this close to the slot
  double buffer_m = 200;     // obstacles grown by the safety margin and this for the pursuit
  double keep_out_m = 60;    // beyond the margin: closer than this a manoeuvre does not count
  double heading_gain_ps = 0.25;  // pursuit: commanded turn rate per rad of bearing error
  double speed_gain_ps = 0.1;     // pursuit: commanded speed above the slot's per m behind it
  // Only where an obstacle is in the way: the pursuit that ignores obstacles comes within the
  // buffer of one. Elsewhere the slot is tracked as without the guide (its pursuit crosses a
  // dense formation's lanes more steeply than the slot tracking does). Held this long after.
  double hold_s = 10;
  // Not in a UAV's first seconds: the neighbours' first plans are not in yet, so the guide would
  // steer blind of them, and the separating planes start from those first plans (two guided
  // UAVs' first plans may cross, and then the planes cannot be kept).
  double start_after_s = 2;
  // Neighbours: a manoeuvre that comes within this of a neighbour's published plan (continued
  // at its last velocity) within traffic_s counts traffic_penalty_s more. Without it the
  // tangents round one obstacle funnel the UAVs that take them into one lane. The penalty is
  // about the time a lane change costs, not a ban: a larger one sends UAVs round the far side of
  // an obstacle to avoid a plan that would have turned away.
  double traffic_m = 240;
  double traffic_s = 20;
  double traffic_penalty_s = 60;
};

// A neighbour's published plan as the guide reads it: positions at k + s dt, s = 0..steps.
struct GuideNeighbour {
  const PositionTrajectory* plan = nullptr;
  int steps = 0;
};

// What the guide proposes for one step: the states and commands of the NMPC horizon.
struct FormUpPlan {
  bool active = false;
  int manoeuvre = -1;       // index in the library (tests, logs)
  double arrival_s = 0;     // when the chosen manoeuvre reaches the slot (horizon_s + .. if never)
  double clearance_m = 0;   // its least clearance from an obstacle's edge
  std::array<DesiredState, kMaxHorizon + 1> desired{};
  std::array<InputVector, kMaxHorizon> desired_input{};
  Position aim = Position::Zero();  // where the chosen manoeuvre is 10 s on (escape side's goal)
};

class FormUpGuide {
 public:
  FormUpGuide(const ControllerParams& params, FormationOffset slot, FormUpGuideParams guide = {});

  // Plans from the state at k, the reference point at k (its turn rate held beyond: all a UAV
  // knows of the formation's future) and the obstacles. Engagement has hysteresis (engage_m,
  // release_m), so the guide keeps one bit of state; reset() clears it.
  // `flown_s`: how long this UAV has been flying under this guide (since reset()).
  const FormUpPlan& plan(const StateVector& state, const ReferencePoint& reference,
                         const std::vector<Obstacle>& obstacles,
                         const GuideNeighbour* neighbours = nullptr, int num_neighbours = 0,
                         double flown_s = 1e9);
  void reset() {
    engaged_ = false;
    hold_steps_ = 0;
  }

  static constexpr int kMaxSamples = 121;  // horizon_s / 1 s sample + 1, bounded
  static constexpr int kManoeuvres = 2 * (1 + 2 * 5 * 3);

 private:
  using Kinematic = KinematicPoint;
  struct Manoeuvre {
    double hold_s, roll_rad, speed_mps;
    int side;  // obstacles passed with them on the right (0) or the left (1) of the UAV, or
              // not at all (-1: the pursuit that ignores them)
  };
  Manoeuvre manoeuvre(int index, double slot_speed_mps) const;
  struct SlotSample {
    Position p;
    double heading_rad, speed_mps;
  };
  // The command of manoeuvre m at time t from kinematic state q (pursuit after hold_s) with the
  // slot where it is at t.
  InputVector command(const Manoeuvre& m, double t_s, const Kinematic& q, const SlotSample& slot,
                      const std::vector<Obstacle>& obstacles) const;
  Kinematic advance(const Kinematic& q, const InputVector& cmd, double h_s, double lag_share) const;
  SlotSample slotAt(double t_s) const;
  double rollOut(const Manoeuvre& m, const Kinematic& q0, const std::vector<Obstacle>& obstacles,
                 double& arrival_s, double& clearance_m) const;
  // Neighbours' positions at the roll-outs' samples up to traffic_s (plans continued straight).
  void sampleNeighbours(const GuideNeighbour* neighbours, int num_neighbours);

  static constexpr int kMaxGuideNeighbours = 16;  // the nearest ones at k
  static constexpr int kTrafficSamples = 41;

  ControllerParams params_;
  FormationOffset slot_;
  FormUpGuideParams guide_;
  ReferencePoint reference_;  // of the step being planned
  std::array<SlotSample, kMaxSamples> slot_samples_{};  // the slot at every second of the roll-outs
  int samples_ = 0;
  std::array<std::array<Position, kTrafficSamples>, kMaxGuideNeighbours> traffic_{};
  int num_traffic_ = 0, traffic_samples_ = 0;
  Position own_position_ = Position::Zero();
  double lag_share_sample_ = 0, lag_share_step_ = 0;  // 1 - exp(-h / alpha_v) for 1 s and dt
  bool engaged_ = false;
  int hold_steps_ = 0;  // steps the guide stays on after an obstacle was last in the way
  FormUpPlan plan_;
};

}  // namespace skein
