#pragma once
// Safe mode's formation controller (docs/safe-mode.md): the paper's FormationController with
// its hooks filled in. It shapes the desired states (the slot's own motion, the arrival
// envelope, the form-up guide), drops the inter-UAV penalty for separating planes, warm-starts
// from the committed plan, adds the hard separation and clearance rows (safe_controller_rows.cpp),
// flies the candidate that violates them least and publishes the look-ahead beyond N.
#include <array>

#include "skein/controller/controller.hpp"
#include "skein/safety/arrival_envelope.hpp"
#include "skein/safety/formup_guide.hpp"
#include "skein/safety/safety_rows.hpp"
#include "skein/safety/start_feasibility.hpp"

namespace skein {

// How far a new plan may put p(k+s) from a plan made `t_s` seconds earlier, used to leave out
// rows that cannot bind: half the lateral acceleration of the roll bound times t^2, plus 30 m
// for the speed command. A row it leaves out by error is seen, and kept, one step later (the
// warm start then comes near it).
double safetyReach_m(const ControllerParams& params, double t_s);

class SafeFormationController : public FormationController {
 public:
  SafeFormationController(int id, FormationOffset slot, const ControllerParams& params);
  void reset(const InputVector& initial_command) override;
  // Safe mode's part of the last update's problem (benchmarks and tests read it), and the
  // rows as the solver sees them (the look-ahead too).
  const SafetyProblem& lastSafetyProblem() const { return safety_; }
  SafetyRows& safetyRows() { return rows_; }
  // Fly manoeuvre m of the escape family (start_manoeuvre.hpp) from step 0 up to step
  // `handover_step`, publishing it as the plan; v_target_mps: escapeSpeedTarget at the start.
  void setStartManoeuvre(const EscapeManoeuvre& m, double v_target_mps, std::int64_t handover_step);
  void setWindEstimate(const Position& wind_mps) override { wind_ = wind_mps; }

 protected:
  void shapeDesired(const StepInputs& in) override;
  void shapeAvoidance() override;
  InputSequence warmStart() const override;
  InputSequence committedPlan() const override;
  void addConstraints(const StepInputs& in, const InputSequence& guess) override;
  NmpcConstraints* constraints() override { return &rows_; }
  bool chooseFlown(const InputSequence& committed, InputSequence& flown) override;
  void planPositions(const StateVector& state, const InputSequence& flown) override;

 private:
  // addConstraints' state within one step: the warm start projected onto the bounds, the
  // escape turns predicted so far, and how far each violates the neighbours' planes (m).
  // An obstacle the look-ahead could reach, and how each escape e (LookaheadKind 1 + e: 0 left,
  // 1 right at the slowest speed; with a moving obstacle near, the fast turns and level flight
  // too) passes it: least clearance from its margin over the look-ahead, that less the reach of
  // a new plan (< 0: its rows could bind), and of the loiter disc at its end (kDisc, the slow
  // turns by a static obstacle).
  struct NearObstacle {
    int index = 0;
    bool moving = false;
    double bound_m = 0;  // radius + margin
    double path_m[kNumEscapes] = {};
    double slack_m[kNumEscapes] = {};
    double end_m[2] = {0, 0};
    int group = 0;  // the first near obstacle of its group (groupNearObstacles)
  };
  struct EscapeTurns {
    InputSequence start{};
    int num_planes = 0;  // the plane rows come first
    int num_escapes = 2;  // the escapes measured: all kNumEscapes with a moving obstacle near
    int steps = 0;        // steps they are predicted over
    bool predicted[kNumEscapes] = {};
    double plane_violation[kNumEscapes] = {};
    int num_near = 0;
    std::array<NearObstacle, kMaxActiveObstacles> near{};
  };
  void addSafetyRow(const SafetyRow& row);  // counted as truncated when the rows are full
  void addPlaneRows(const NeighbourView* neighbours, int num_neighbours,
                    const InputSequence& start);
  const LookaheadStates& escapeTurn(int e, EscapeTurns& turns);  // escape LookaheadKind(1 + e)
  Position centreAtStep(const Obstacle& ob, int s) const;  // the centre at k+s
  int escapeLookahead(const Obstacle& ob, int e) const;    // steps escape e is checked on
  void measureEscapes(const std::vector<Obstacle>& obstacles, EscapeTurns& turns);
  void groupNearObstacles(const std::vector<Obstacle>& obstacles, EscapeTurns& turns) const;
  void addEscapeRows(const std::vector<Obstacle>& obstacles, const NearObstacle& near, int e,
                     double end_reach, const EscapeTurns& turns);
  // The escape side for each near obstacle or group, from each side's least clearance and
  // plane violation, and its rows.
  void addObstacleRows(const std::vector<Obstacle>& obstacles, EscapeTurns& turns);
  int chooseGroupEscape(const std::vector<Obstacle>& obstacles, const EscapeTurns& turns, int q,
                        double& side_clear);
  void sortSafetyRows();  // as SafetyRows::evaluate walks them
  InputSequence escapeNow(LookaheadKind side) const;  // an escape turn from now
  // chooseFlown's alternatives when the new plan violates the rows: the least violating.
  InputSequence leastViolating(const InputSequence& committed, double& violation);

  // The desired states in the air mass (wind_ != 0): the model (2.1) predicts the UAV's motion
  // through the air, which the wind carries on by wind * t over the ground.
  void desiredInAirMass();
  Position wind_ = Position::Zero();
  FormUpGuide guide_;
  ArrivalEnvelope arrival_;
  SafetyProblem safety_;
  SafetyRows rows_;  // safety_ on problem_, for solver_
  std::array<GuideNeighbour, kMaxNeighbours> guide_neighbours_{};
  Position side_goal_ = Position::Zero();  // where the escape side choice aims
  LookaheadStates lookahead_{};  // workspace of the warm start's and the flown plan's look-ahead
  std::array<LookaheadStates, kNumEscapes> escapes_{};  // the warm start's escapes
  std::array<int, kMaxActiveObstacles> escape_side_{};  // per obstacle: its escape e, -1 none
  int committed_escape_ = -1;  // the escape of the tightest obstacle rows (-1: none)
  int num_escapes_ = 2;        // the escapes of this step (EscapeTurns::num_escapes)
  // The start manoeuvre (setStartManoeuvre) and its commands for the horizon of this step.
  EscapeManoeuvre start_{};
  double start_v_target_mps_ = 0;
  std::int64_t start_until_ = 0;
  bool inStartManoeuvre() const { return problem_.step < start_until_; }
  InputVector startCommandAt(int s, const InputVector& previous) const;
  InputSequence startCommands(int steps) const;
};

}  // namespace skein
