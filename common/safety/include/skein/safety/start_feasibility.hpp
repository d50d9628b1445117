#pragma once
// Start feasibility: can a start still be made safe, or is some UAV already in an
// unavoidable conflict with an obstacle or with another UAV? Pure: no IO, no global state.
//
// The test. Every UAV is flown, with the real discrete model (VehicleModel, RK4 with the
// prediction model's sub-steps, commands held over dt_s), through a fixed family of escape
// manoeuvres from its initial state, over a horizon T. (Once a manoeuvre's commands are constant
// for good and the state has settled on them, the rest is the closed-form line or circle: within
// 1.5 cm of the RK4 positions over T, as the plant's 8 sub-steps instead of 2 are within 3 cm.)
// - speed: the speed command ramped at the rate limit to speed_min_mps, held at the initial
//   speed, or ramped to speed_max_mps;
// - roll: level (the roll command ramped at the rate limit to 0), or a hard left or right turn
//   (ramped at the rate limit to the roll bound) held for 2, 4, 8, 16, 32 or 64 s, or for the
//   whole horizon, then ramped back to 0 and held level;
// - the first command is within one rate step of the held command (speed, roll) of t = 0, as the
//   controller's first command is (UavAgentCore holds the initial speed and roll).
// That is 3 x (1 + 2 x 7) = 45 manoeuvres per UAV, "straight and hold" first. T is by default
// the time of a 180 degree turn at speed_max_mps and the roll bound, plus the roll-in (ramp and
// lag): 113 s with Table 1's bounds, so every manoeuvre may reverse the UAV's course.
//
// - Obstacles: UAV i is in unavoidable conflict with the obstacles unless at least one manoeuvre
//   keeps it at least clearance_margin_m outside every obstacle over [0, T].
// - Pairs: UAVs i and j are in unavoidable conflict unless some pair of their manoeuvres keeps
//   them at least 2 d_M + separation_margin_m apart over [0, T]. Only manoeuvres that are clear of
//   the obstacles take part (all of them, for a UAV that has none: its obstacle conflict is
//   reported on its own), so a pair that can part only by flying into an obstacle is in conflict.
//   Pairs whose starts are farther apart than the two UAVs' largest excursions over T plus the
//   separation cannot meet under any manoeuvre of the family and are passed without the pairing.
// Distances are checked continuously: between the samples at dt_s the positions (and the pair's
// relative position) are interpolated linearly, whose error is the chord's sagitta, below 0.3 m
// per UAV at 200 m/s and a 4 km turn radius (the default margins of 1 m cover it).
//
// What "conservative" means here, and which side errs. A conflict the test does NOT report is
// avoidable: it exhibits a witness, a real trajectory of the model within every bound that keeps
// the UAV clear (or the pair apart) over T with the margin. A conflict it DOES report is
// unavoidable within the family: the test errs on the side of reporting a conflict, never of
// hiding one, as far as each UAV alone and each pair alone are concerned. Its limits, stated so
// that a pass is not read as more than it is:
// - a reported conflict could be avoidable by a manoeuvre outside the family (a weave, a speed
//   change in the middle of a turn); the family holds the extreme ones (hardest turn each way at
//   the rate limits, slowest and fastest speed, and when to roll out), which is what decides a
//   conflict seconds ahead, so this matters only at the border;
// - it is pairwise: it does not look for one manoeuvre per UAV that clears every pair and every
//   obstacle at once (three UAVs may each be separable pairwise and not all together);
// - it looks T ahead: a conflict later than T is not one.
// So a start that fails it cannot be flown safely by any controller that keeps the bounds (up to
// the family's border); a start that passes it is one a controller may be asked to fly safely.
// The generators (drawInitialStates, skein-scenario) never draw a start that fails it; the test
// is their only rule about conflicts (the others are as before: 2 d_D apart, clear of the
// obstacles, not in obstacle mode at t = 0), so every start they draw counts. Measured: in
// --random-init 1..1000 on paper_arrow and skein-scenario N = 10..64, both layouts, seeds 1..100,
// no candidate that passed those rules failed the test (it redraws nothing there).
#include <string>
#include <vector>

#include "skein/model/obstacle.hpp"
#include "skein/controller/params.hpp"
#include "skein/model/vehicle.hpp"

namespace skein {

// One manoeuvre of the escape family.
struct EscapeManoeuvre {
  enum class Speed { kMin, kHold, kMax };
  Speed speed = Speed::kHold;
  int turn = 0;       // -1 left, 0 level, +1 right (positive roll turns right, SPEC.md)
  double turn_s = 0;  // the turn's roll command is aimed at for commands issued before turn_s
  // "hard right turn for 8 s, then level, at max speed", "level at the held speed", ...
  std::string describe() const;
};

// The family described above, "level at the held speed" first.
const std::vector<EscapeManoeuvre>& escapeFamily();

struct FeasibilityOptions {
  double horizon_s = 0;             // T; 0: defaultEscapeHorizon(params)
  double separation_margin_m = 1;   // pairs must stay at least 2 d_M + this apart
  double clearance_margin_m = 1;    // UAVs must stay at least this far outside every obstacle
  int substeps = 0;                 // RK4 sub-steps per dt_s; 0: params.solver.model_substeps
};

// The time of a 180 degree turn at speed_max_mps with the roll at its bound, plus the roll-in
// (roll_max / roll rate limit + the roll lag): pi v_max / (g tan roll_max) + roll_max /
// roll_rate_max + alpha_gamma.
double defaultEscapeHorizon(const ControllerParams& params);

// The family flown by one UAV.
struct EscapeSet {
  int steps = 0;                      // samples s = 0..steps at dt_s
  std::vector<Position> positions;    // manoeuvre m, sample s: positions[m * (steps + 1) + s]
  std::vector<double> entry_s;        // per manoeuvre: first time within the clearance margin of
                                      // an obstacle, +inf if never within T
  std::vector<int> entry_obstacle;    // per manoeuvre: that obstacle's index, -1 if none
  double reach_m = 0;                 // largest distance from the start over the family
  const Position& at(int manoeuvre, int sample) const {
    return positions[static_cast<std::size_t>(manoeuvre * (steps + 1) + sample)];
  }
  bool clearOfObstacles(int manoeuvre) const;
};

struct ObstacleConflict {
  int uav = 0;                  // index into the states
  std::vector<int> obstacles;   // the obstacles the manoeuvres run into (indices, ascending)
  double within_s = 0;          // every manoeuvre is inside one by then (the best one's entry)
  int best_manoeuvre = 0;       // the manoeuvre that stays out longest (index in escapeFamily())
  int best_obstacle = 0;        // the obstacle it enters
};

struct PairConflict {
  int a = 0, b = 0;             // indices into the states, a < b
  double within_s = 0;          // every combination is closer than the separation by then
  int best_a = 0, best_b = 0;   // the combination that stays apart longest
  bool apart_only_through_obstacles = false;  // some combination keeps them apart, but only with
                                              // a manoeuvre that enters an obstacle
};

// The test, one UAV and one pair at a time (what drawInitialStates uses as it places UAVs).
class StartFeasibility {
 public:
  StartFeasibility(std::vector<Obstacle> obstacles, const ControllerParams& params,
                   const FeasibilityOptions& options = {});

  double horizonS() const { return steps_ * params_.dt_s; }
  int steps() const { return steps_; }
  double separationM() const { return separation_m_; }  // 2 d_M + separation_margin_m
  const FeasibilityOptions& options() const { return options_; }

  // Flies the family from `start`.
  EscapeSet escapes(const VehicleState& start) const;
  // True (and *out filled, uav = 0) when every manoeuvre enters an obstacle within T.
  bool obstacleConflict(const EscapeSet& e, ObstacleConflict* out = nullptr) const;
  // True (and *out filled, a = 0, b = 1) when no combination keeps the two apart over T.
  bool pairConflict(const EscapeSet& a, const EscapeSet& b, PairConflict* out = nullptr) const;

 private:
  // First time (s) at which combination (i, j) is closer than the separation, +inf if never
  // within T.
  double firstConflict(const EscapeSet& a, int i, const EscapeSet& b, int j) const;

  std::vector<Obstacle> obstacles_;
  ControllerParams params_;
  FeasibilityOptions options_;
  VehicleModel model_;
  int steps_ = 0;
  int substeps_ = 1;
  double separation_m_ = 0;
};

struct StartFeasibilityReport {
  double horizon_s = 0;
  double separation_m = 0;  // 2 d_M + separation_margin_m
  double clearance_margin_m = 0;
  std::vector<ObstacleConflict> obstacle_conflicts;  // by UAV index
  std::vector<PairConflict> pair_conflicts;          // by (a, b)
  bool feasible() const { return obstacle_conflicts.empty() && pair_conflicts.empty(); }
};

StartFeasibilityReport checkStartFeasibility(const std::vector<VehicleState>& starts,
                                             const std::vector<Obstacle>& obstacles,
                                             const ControllerParams& params,
                                             const FeasibilityOptions& options = {});

// One sentence per conflict, UAVs named by ids[index] (by index + 1 when ids is empty) and
// obstacles as obstacles[j] (the scenario file's list), e.g. "UAV 3 and obstacles[1] (centre
// (5000.0, 6000.0), radius 1000.0 m): every escape manoeuvre over 113.5 s enters it (or comes
// within 1.0 m of its edge) within 1.8 s (the one that stays out longest: hard left turn for
// 2 s, then level, at min speed)".
std::vector<std::string> describeConflicts(const StartFeasibilityReport& report,
                                           const std::vector<int>& ids,
                                           const std::vector<Obstacle>& obstacles);

}  // namespace skein
