#pragma once
// Start feasibility (docs/safe-mode.md#start-feasibility): can a start still be made safe, or
// is some UAV already in an unavoidable conflict with an obstacle or with another UAV? Every UAV
// flies, with the real discrete model and every bound and rate limit, a fixed family of 45
// escape manoeuvres (escapeFamily) over a horizon T (defaultEscapeHorizon: a half turn at the
// fastest speed). A UAV is in conflict with the obstacles when every manoeuvre comes within
// clearance_margin_m of one; a pair, when every combination of their obstacle-clear manoeuvres
// comes within 2 d_M + separation_margin_m. Distances are checked continuously along the chords
// between samples. It errs towards reporting a conflict: a pass exhibits an escape, a failure
// means none of the family escapes; it is pairwise and looks T ahead.
// Pure: no IO, no global state.
#include <cmath>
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
  int turn = 0;       // -1 left, 0 level, +1 right (positive roll turns right, docs/paper.md)
  double turn_s = 0;  // the turn's roll command is aimed at for commands issued before turn_s
  // "hard right turn for 8 s, then level, at max speed", "level at the held speed", ...
  std::string describe() const;
};

// The family described above, "level at the held speed" first.
const std::vector<EscapeManoeuvre>& escapeFamily();

// Manoeuvre m's command for period k (k = 0 at its start) after `previous`: speed towards
// v_target_mps and roll towards the turn's bound (level from turn_s on), at the rate limits.
// v_target_mps: escapeSpeedTarget of the start's speed.
InputVector escapeManoeuvreCommand(const EscapeManoeuvre& m, const ControllerParams& p,
                                   double v_target_mps, int k, const InputVector& previous);
double escapeSpeedTarget(const EscapeManoeuvre& m, const InputBounds& b, double start_speed_mps);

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
  // True when manoeuvres i of a and j of b stay the separation apart over T.
  bool pairsApart(const EscapeSet& a, int i, const EscapeSet& b, int j) const {
    return !std::isfinite(firstConflict(a, i, b, j));
  }

 private:
  // escapes()' second half: reach_m, entry_s and entry_obstacle from the flown positions.
  void measureEscapes(const Position& p0, EscapeSet& e) const;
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
