#pragma once
// One UAV's distributed formation controller (section 3): builds the NMPC problem from the
// state, the reference window, the obstacles and the neighbours' aligned plans, applies the
// activation and priority rules, solves, and falls back to a safe plan on failure.
// Pure: no IO, no clock but the solver's own timing, time enters as the step index.
#include <array>
#include <cstdint>
#include <vector>

#include "skein/neighbour.hpp"
#include "skein/nmpc.hpp"
#include "skein/priority.hpp"
#include "skein/reference.hpp"

namespace skein {

constexpr int kMaxNeighbours = 64;

struct NeighbourView {  // one neighbour as this UAV sees it at step k
  int id = 0;
  int age_steps = 0;           // k - k' of the plan used
  PositionTrajectory aligned{};  // p_j(k+s | k'), s = 0..N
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
};

class FormationController {
 public:
  FormationController(int id, FormationOffset slot, const ControllerParams& params);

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
  InputSequence warmStart() const;

  int id_;
  FormationOffset slot_;
  ControllerParams params_;
  NmpcSolver solver_;
  NmpcProblem problem_;
  ControlOutput out_;
  InputVector last_command_ = InputVector::Zero();
  InputSequence previous_plan_{};
  InputSequence last_guess_{};
  bool has_previous_plan_ = false;
  bool inject_failure_ = false;
};

}  // namespace skein
