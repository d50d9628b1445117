#pragma once
// One UAV's distributed formation controller (section 3): builds the NMPC problem from the
// state, the reference window, the obstacles and the neighbours' aligned plans, applies the
// activation and priority rules, solves, and falls back to a safe plan on failure.
// Pure: no IO, no clock but the solver's own timing, time enters as the step index.
#include <array>
#include <cstdint>
#include <vector>

#include "skein/controller/arrival_envelope.hpp"
#include "skein/controller/formup_guide.hpp"
#include "skein/controller/neighbour.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/controller/priority.hpp"
#include "skein/model/reference.hpp"

namespace skein {

constexpr int kMaxNeighbours = 128;

struct NeighbourView {  // one neighbour as this UAV sees it at step k
  int id = 0;
  int age_steps = 0;           // k - k' of the plan used
  PositionTrajectory aligned{};  // p_j(k+s | k'), s = 0..N (paper mode) or 0..L (safe mode)
  // Safe mode: this UAV's own plan of the same stamp k', aligned the same way. The pair's
  // separating planes are drawn between the two plans of one stamp, so that both UAVs of the
  // pair draw the same plane when they hold each other's plans of the same age.
  PositionTrajectory own_aligned{};
  bool has_own = false;
  bool own_obstacle_active = false;  // this UAV's obstacle mode in its own plan of that stamp
  PriorityKey priority;
};

struct ControlOutput {
  InputVector command = InputVector::Zero();
  SolveResult solve;
  bool fallback_used = false;
  Position desired_position = Position::Zero();
  double desired_heading_rad = 0;
  double distance_error_m = 0;
  bool obstacle_active = false;
  int priority_rank = 1;  // 1 = highest among the UAVs this one knows of
  int num_avoiding = 0;
  std::array<int, kMaxAvoidedNeighbours> avoiding_ids{};
  StateSequence predicted{};  // s(k..k+N) under the flown plan
  PositionTrajectory plan_positions{};  // p(k+s), s = 0..planSteps(): what this UAV publishes
  // Safe mode (zero in paper mode).
  int safety_rows = 0;              // hard separation / clearance rows in the problem
  bool safety_rows_truncated = false;  // more rows than kMaxSafetyRows were asked for
  double safety_violation_m = 0;    // largest violation of a row by the flown plan (<= 0: none)
  bool safety_fallback = false;     // the committed plan was flown: the new one violated more
  // Safe mode: some near obstacle leaves this UAV a single side to turn away to. Its plan says
  // so (in obstacle mode, NeighbourPlan::obstacle_active), so that neighbours take the larger
  // share of their planes with it.
  bool hemmed = false;
};

// Safe mode: how far a new plan may put p(k+s) from a plan made `t_s` seconds earlier, used to
// leave out rows that cannot bind: half the lateral acceleration of the roll bound times t^2,
// plus 30 m for the speed command. A row it leaves out by error is seen, and kept, one step
// later (the warm start then comes near it).
double safetyReach_m(const ControllerParams& params, double t_s);

class FormationController {
 public:
  FormationController(int id, FormationOffset slot, const ControllerParams& params);
  // (escape_side_ starts at -1: no side chosen for any obstacle yet)

  // Sets the command the autopilot holds before the first step (rate limits start from it).
  void reset(const InputVector& initial_command);

  // One control period at step k. `window` holds the reference at k..k+N. `neighbours` are the
  // neighbours in interaction range (their aligned plans); `out_of_range` the priorities of
  // those the interaction-range filter left out (mayInteract): they cannot enter the
  // problem, but they still count in priority_rank, which ranks among all UAVs known.
  const ControlOutput& update(std::int64_t k, const StateVector& state,
                              const std::vector<ReferencePoint>& window,
                              const std::vector<Obstacle>& obstacles,
                              const NeighbourView* neighbours, int num_neighbours,
                              const PriorityKey* out_of_range = nullptr,
                              int num_out_of_range = 0);

  // Tests: make the next update fly the fallback as if the solver had failed.
  void injectSolverFailure() { inject_failure_ = true; }

  int id() const { return id_; }
  const FormationOffset& slot() const { return slot_; }
  const ControllerParams& params() const { return params_; }
  const InputVector& lastCommand() const { return last_command_; }
  NmpcSolver& solver() { return solver_; }
  // The problem and initial guess of the last update (benchmarks record them).
  const NmpcProblem& lastProblem() const { return problem_; }
  const InputSequence& lastGuess() const { return last_guess_; }

 private:
  void buildProblem(const StateVector& state, const std::vector<ReferencePoint>& window,
                    const std::vector<Obstacle>& obstacles, const NeighbourView* neighbours,
                    int num_neighbours, const PriorityKey* out_of_range, int num_out_of_range);
  // Safe mode: the separation and clearance rows, on demand, from the warm start's look-ahead.
  void addSafetyRows(const std::vector<Obstacle>& obstacles, const NeighbourView* neighbours,
                     int num_neighbours, const InputSequence& guess);
  // addSafetyRows' state within one step: the warm start projected onto the bounds, the escape
  // turns predicted so far, and how far each violates the neighbours' planes (m).
  struct EscapeTurns {
    InputSequence start{};
    int num_planes = 0;  // the plane rows come first
    bool predicted[2] = {false, false};
    double plane_violation[2] = {0, 0};
  };
  void addSafetyRow(const SafetyRow& row);  // counted as truncated when the rows are full
  void addPlaneRows(const NeighbourView* neighbours, int num_neighbours,
                    const InputSequence& start);
  const LookaheadStates& escapeTurn(int side, EscapeTurns& turns);  // 0 left, 1 right
  // The escape side for obstacle o from each side's least clearance and plane violation.
  void addObstacleRows(const std::vector<Obstacle>& obstacles, EscapeTurns& turns);
  void sortSafetyRows();  // as evaluateSafetyRows walks them
  InputSequence committedPlan() const;  // the shifted previous plan (or the held command)
  InputSequence escapeNow(LookaheadKind side) const;  // safe mode: an escape turn from now
  InputSequence warmStart() const;

  int id_;
  FormationOffset slot_;
  ControllerParams params_;
  NmpcSolver solver_;
  FormUpGuide guide_;
  ArrivalEnvelope arrival_;
  std::array<GuideNeighbour, kMaxNeighbours> guide_neighbours_{};
  std::int64_t steps_flown_ = 0;  // updates since reset()
  Position side_goal_ = Position::Zero();  // safe mode: where the escape side choice aims
  NmpcProblem problem_;
  ControlOutput out_;
  InputVector last_command_ = InputVector::Zero();
  InputSequence previous_plan_{};
  InputSequence last_guess_{};
  LookaheadStates lookahead_{};  // workspace of the warm start's and the flown plan's look-ahead
  LookaheadStates escape_left_{}, escape_right_{};  // the warm start's escape turns
  std::array<int, kMaxActiveObstacles> escape_side_{};  // per obstacle: 0 left, 1 right, -1 none
  int committed_escape_ = -1;  // the escape side of the tightest obstacle rows (-1: none)
  bool has_previous_plan_ = false;
  bool inject_failure_ = false;
};

}  // namespace skein
