#include "skein/controller/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "skein/controller/obstacle_penalty.hpp"

namespace skein {

FormationController::FormationController(int id, FormationOffset slot,
                                         const ControllerParams& params, int max_extra_rows)
    : id_(id), slot_(slot), params_(params), solver_(params, max_extra_rows) {}

void FormationController::reset(const InputVector& initial_command) {
  last_command_ = initial_command;
  has_previous_plan_ = false;
  steps_flown_ = 0;
}

InputSequence FormationController::committedPlan() const {
  // The previous plan shifted by one period, its last input held: the manoeuvre this UAV
  // published last step, continued.
  InputSequence plan{};
  const int N = params_.horizon;
  for (int s = 0; s < N; ++s)
    plan[s] = has_previous_plan_ ? previous_plan_[std::min(s + 1, N - 1)] : last_command_;
  return plan;
}

InputSequence FormationController::warmStart() const {
  InputSequence guess{};
  const int N = params_.horizon;
  if (params_.solver.warm_start && has_previous_plan_) {
    // Shift the previous plan by one period and repeat its last input.
    for (int s = 0; s + 1 < N; ++s) guess[s] = previous_plan_[s + 1];
    guess[N - 1] = previous_plan_[N - 1];
  } else {
    for (int s = 0; s < N; ++s) guess[s] = last_command_;  // cold: hold the current command
  }
  return guess;
}

void FormationController::buildProblem(const StepInputs& in, const PriorityKey* out_of_range,
                                       int num_out_of_range) {
  const int N = params_.horizon;
  const StateVector& state = in.state;
  NmpcProblem& pb = problem_;
  pb.state = state;
  pb.last_command = last_command_;
  for (int s = 0; s <= N; ++s) {
    const ReferencePoint& ref = in.window[s];
    const Position slot = slotPosition(ref, slot_);  // (2.4)
    pb.desired[s] = {slot.x(), slot.y(), ref.heading_rad, ref.speed_mps};
    if (s < N) {
      // u^d: the reference point's speed and coordinated-turn roll (docs/paper.md).
      pb.desired_input[s] << ref.speed_mps,
          std::atan(ref.speed_mps * ref.turn_rate_radps / params_.vehicle.gravity_mps2);
    }
  }
  const Position p(state[kX], state[kY]);
  out_.desired_position = Position(pb.desired[0].x_m, pb.desired[0].y_m);
  out_.desired_heading_rad = pb.desired[0].heading_rad;
  out_.distance_error_m = (p - out_.desired_position).norm();
  shapeDesired(in);

  // (3.3): activation decided once from the state at k and each obstacle where it stands at k,
  // held over the horizon. It is also the obstacle mode of the priority rule (3.8).
  const double t_k = static_cast<double>(pb.step) * params_.dt_s;
  pb.num_obstacles = 0;
  for (const Obstacle& o : in.obstacles) {
    if (pb.num_obstacles < kMaxActiveObstacles &&
        obstaclePenaltyActive(p, state[kHeading], obstacleAt(o, t_k), params_.obstacle))
      pb.obstacles[pb.num_obstacles++] = o;  // with its velocity: cost.cpp moves it over k+s
  }
  out_.obstacle_active = pb.num_obstacles > 0;
  applyPriority(p, in.neighbours, in.num_neighbours, out_of_range, num_out_of_range);
}

void FormationController::applyPriority(const Position& p, const NeighbourView* neighbours,
                                        int num_neighbours, const PriorityKey* out_of_range,
                                        int num_out_of_range) {
  // (3.6): only the lower-priority UAV of a pair inside 2 d_D carries the penalty.
  NmpcProblem& pb = problem_;
  const PriorityKey mine{out_.obstacle_active, out_.distance_error_m, id_};
  const double two_dd = 2.0 * params_.inter_uav.protection_radius_m;
  out_.priority_rank = 1;
  pb.num_avoided = 0;
  out_.num_avoiding = 0;
  for (int j = 0; j < num_neighbours; ++j) {
    const NeighbourView& nb = neighbours[j];
    if (!outranks(nb.priority, mine)) continue;
    ++out_.priority_rank;
    const double d_ij = (p - nb.aligned[0]).norm();  // (3.7) at s = 0
    if (d_ij < two_dd && pb.num_avoided < kMaxAvoidedNeighbours) {
      pb.avoided[pb.num_avoided++] = nb.aligned;
      out_.avoiding_ids[out_.num_avoiding++] = nb.id;
    }
  }
  shapeAvoidance();
  // Outside interaction range: farther than 2 d_D at s = 0 for certain, so only the rank.
  for (int j = 0; j < num_out_of_range; ++j)
    if (outranks(out_of_range[j], mine)) ++out_.priority_rank;
}

const ControlOutput& FormationController::update(std::int64_t k, const StateVector& state,
                                                 const std::vector<ReferencePoint>& window,
                                                 const std::vector<Obstacle>& obstacles,
                                                 const NeighbourView* neighbours,
                                                 int num_neighbours,
                                                 const PriorityKey* out_of_range,
                                                 int num_out_of_range) {
  const StepInputs in{state, window, obstacles, neighbours, num_neighbours};
  problem_.step = k;  // mission step: where moving obstacles stand (3.3)
  buildProblem(in, out_of_range, num_out_of_range);
  const InputSequence guess = warmStart();
  last_guess_ = guess;
  const InputSequence committed = committedPlan();  // before addConstraints picks this step's side
  addConstraints(in, guess);

  const InputSequence flown = solveOrFallBack(guess, committed);
  out_.command = flown[0];
  solver_.predict(state, flown, out_.predicted);
  planPositions(state, flown);
  previous_plan_ = flown;
  has_previous_plan_ = true;
  ++steps_flown_;
  last_command_ = out_.command;
  return out_;
}

InputSequence FormationController::solveOrFallBack(const InputSequence& guess,
                                                   const InputSequence& committed) {
  if (inject_failure_) {
    inject_failure_ = false;
    out_.solve = SolveResult{};
    out_.solve.status = SolverStatus::kForcedFallback;
  } else {
    out_.solve = solver_.solve(problem_, guess, constraints());
  }
  out_.fallback_used = isFailure(out_.solve.status);
  InputSequence flown;
  if (chooseFlown(committed, flown)) return flown;
  if (out_.fallback_used) {
    // Safe fallback: the shifted previous plan (or the held command) projected onto the bounds
    // and rate limits, so the applied command is always admissible.
    flown = solver_.project(last_command_, committed);
    out_.solve.cost = solver_.cost(problem_, flown, nullptr);
  } else {
    flown = out_.solve.inputs;
  }
  return flown;
}

void FormationController::planPositions(const StateVector&, const InputSequence&) {
  for (int s = 0; s <= params_.horizon; ++s) out_.plan_positions[s] = out_.predicted[s].head<2>();
}

}  // namespace skein
