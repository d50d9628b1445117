#pragma once
// One UAV's distributed formation controller (section 3): builds the NMPC problem from the
// state, the reference window, the obstacles and the neighbours' aligned plans, applies the
// activation and priority rules, solves, and falls back to a safe plan on failure.
// Pure: no IO, no clock but the solver's own timing, time enters as the step index.
// update() is a fixed sequence of steps; the protected hooks between them are where safe mode
// (common/safety, SafeFormationController) adds its shaping and hard constraints. This class
// is the paper's controller: each hook leaves the paper's problem as it is.
#include <array>
#include <cstdint>
#include <vector>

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
  PositionTrajectory plan_positions{};  // p(k+s), s = 0..planLength(): what this UAV publishes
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

class FormationController {
 public:
  // max_extra_rows: the most hard rows a subclass adds to one problem (addConstraints).
  FormationController(int id, FormationOffset slot, const ControllerParams& params,
                      int max_extra_rows = 0);
  virtual ~FormationController() = default;
  FormationController(const FormationController&) = delete;
  FormationController& operator=(const FormationController&) = delete;

  // Sets the command the autopilot holds before the first step (rate limits start from it).
  virtual void reset(const InputVector& initial_command);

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

  // The wind the UAV estimates from its own track (WindEstimate), for the next update: the
  // paper's controller ignores it (its model has none); safe mode tracks in the air mass.
  virtual void setWindEstimate(const Position& /*wind_mps*/) {}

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

 protected:
  // What update() was given at step k, for the hooks.
  struct StepInputs {
    const StateVector& state;
    const std::vector<ReferencePoint>& window;
    const std::vector<Obstacle>& obstacles;
    const NeighbourView* neighbours;
    int num_neighbours;
  };
  // The hooks, in update()'s order. The paper's controller leaves each as it is.
  // After the paper's x^d, u^d (2.4) and the distance error: reshape the desired states.
  virtual void shapeDesired(const StepInputs&) {}
  // After the priority rule (3.6): reshape the inter-UAV penalty's neighbours.
  virtual void shapeAvoidance() {}
  // The solver's initial guess and the plan flown when the solve fails (the previous plan
  // shifted by one period, or the held command).
  virtual InputSequence warmStart() const;
  virtual InputSequence committedPlan() const;
  // Before the solve: hard constraints added to the problem, and the solver's view of them.
  virtual void addConstraints(const StepInputs&, const InputSequence& /*guess*/) {}
  virtual NmpcConstraints* constraints() { return nullptr; }
  // After the solve: choose the flown plan among the candidates (false: the paper's choice,
  // the solver's point or, on failure, the committed plan).
  virtual bool chooseFlown(const InputSequence& /*committed*/, InputSequence& /*flown*/) {
    return false;
  }
  // The positions this UAV publishes, p(k+s): the paper's, s = 0..N of the prediction.
  virtual void planPositions(const StateVector& state, const InputSequence& flown);

  int id_;
  FormationOffset slot_;
  ControllerParams params_;
  NmpcSolver solver_;
  std::int64_t steps_flown_ = 0;  // updates since reset()
  NmpcProblem problem_;
  ControlOutput out_;
  InputVector last_command_ = InputVector::Zero();
  InputSequence previous_plan_{};
  bool has_previous_plan_ = false;

 private:
  void buildProblem(const StepInputs& in, const PriorityKey* out_of_range, int num_out_of_range);
  void applyPriority(const Position& p, const NeighbourView* neighbours, int num_neighbours,
                     const PriorityKey* out_of_range, int num_out_of_range);
  InputSequence solveOrFallBack(const InputSequence& guess, const InputSequence& committed);

  InputSequence last_guess_{};
  bool inject_failure_ = false;
};

}  // namespace skein
