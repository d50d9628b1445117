#include "skein/controller/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "skein/controller/obstacle_penalty.hpp"

namespace skein {

FormationController::FormationController(int id, FormationOffset slot,
                                         const ControllerParams& params)
    : id_(id), slot_(slot), params_(params), solver_(params), guide_(params, slot),
      arrival_(params) {
  escape_side_.fill(-1);
}

void FormationController::reset(const InputVector& initial_command) {
  last_command_ = initial_command;
  has_previous_plan_ = false;
  guide_.reset();
  arrival_.reset();
  steps_flown_ = 0;
}

double safetyReach_m(const ControllerParams& p, double t_s) {
  return 0.5 * p.vehicle.gravity_mps2 * std::tan(p.bounds.roll_max_rad) * t_s * t_s + 30.0;
}

InputSequence FormationController::committedPlan() const {
  // The previous plan shifted by one period, its last input held: the manoeuvre this UAV
  // published last step, continued (in safe mode its look-ahead is the same trajectory).
  // In safe mode, when obstacle rows bound the last plan, its new last input begins the escape
  // turn those rows kept possible: the committed plan then flies the very trajectory the rows
  // checked, so it stays as clear as it was (recursive feasibility, up to the plant's rounding).
  InputSequence plan{};
  const int N = params_.horizon;
  for (int s = 0; s < N; ++s)
    plan[s] = has_previous_plan_ ? previous_plan_[std::min(s + 1, N - 1)] : last_command_;
  if (params_.safe() && has_previous_plan_ && committed_escape_ >= 0) {
    bool ramping[2];
    plan[N - 1] = solver_.escapeCommand(
        committed_escape_ == 0 ? LookaheadKind::kEscapeLeft : LookaheadKind::kEscapeRight,
        previous_plan_[N - 1], ramping);
  }
  return plan;
}

InputSequence FormationController::escapeNow(LookaheadKind side) const {
  // The escape turn's commands from the command held now: roll to the bound, speed to its
  // minimum, both at the rate limits (admissible by construction).
  InputSequence plan{};
  InputVector cmd = last_command_;
  bool ramping[2];
  for (int s = 0; s < params_.horizon; ++s) plan[s] = cmd = solver_.escapeCommand(side, cmd, ramping);
  return solver_.project(last_command_, plan);
}

InputSequence FormationController::warmStart() const {
  InputSequence guess{};
  const int N = params_.horizon;
  if (params_.safe() && params_.solver.warm_start && has_previous_plan_) return committedPlan();
  if (params_.solver.warm_start && has_previous_plan_) {
    // Shift the previous plan by one period and repeat its last input.
    for (int s = 0; s + 1 < N; ++s) guess[s] = previous_plan_[s + 1];
    guess[N - 1] = previous_plan_[N - 1];
  } else {
    for (int s = 0; s < N; ++s) guess[s] = last_command_;  // cold: hold the current command
  }
  return guess;
}

void FormationController::buildProblem(const StateVector& state,
                                       const std::vector<ReferencePoint>& window,
                                       const std::vector<Obstacle>& obstacles,
                                       const NeighbourView* neighbours, int num_neighbours,
                                       const PriorityKey* out_of_range, int num_out_of_range) {
  const int N = params_.horizon;
  NmpcProblem& pb = problem_;
  pb.state = state;
  pb.last_command = last_command_;
  pb.weigh_last_input = params_.safe();  // safe mode holds u(k+N-1) beyond the horizon
  for (int s = 0; s <= N; ++s) {
    const ReferencePoint& ref = window[s];
    const Position slot = slotPosition(ref, slot_);  // (2.4)
    if (params_.safe()) {
      // Safe mode: the slot's own heading, speed and roll as it moves with the formation.
      const SlotMotion m = slotMotion(ref, slot_, params_.vehicle.gravity_mps2);
      pb.desired[s] = {slot.x(), slot.y(), m.heading_rad, m.speed_mps};
      if (s < N) pb.desired_input[s] << m.speed_mps, m.roll_rad;
      if (s == N) pb.tail = {m.heading_rad, ref.turn_rate_radps, m.roll_rad};
    } else {
      pb.desired[s] = {slot.x(), slot.y(), ref.heading_rad, ref.speed_mps};
      if (s < N) {
        // u^d: the reference point's speed and coordinated-turn roll (SPEC.md).
        pb.desired_input[s] << ref.speed_mps,
            std::atan(ref.speed_mps * ref.turn_rate_radps / params_.vehicle.gravity_mps2);
      }
    }
  }
  const Position p(state[kX], state[kY]);
  out_.desired_position = Position(pb.desired[0].x_m, pb.desired[0].y_m);
  out_.desired_heading_rad = pb.desired[0].heading_rad;
  out_.distance_error_m = (p - out_.desired_position).norm();
  side_goal_ = Position(pb.desired[N].x_m, pb.desired[N].y_m);
  if (params_.safe() && params_.safety.arrival_envelope &&
      arrival_.plan(state, window, slot_, pb)) {
    // Closing on the slot's track too steeply to turn onto it: the envelope's arc instead
    // (arrival_envelope.hpp). The form-up guide below still takes over round obstacles.
    side_goal_ = Position(pb.desired[N].x_m, pb.desired[N].y_m);
  }
  if (params_.safe() && params_.safety.formup_guide) {
    // Far from the slot, the NMPC tracks the form-up guide's manoeuvre instead (formup_guide.hpp).
    const int n = std::min(num_neighbours, kMaxNeighbours);
    for (int j = 0; j < n; ++j) guide_neighbours_[j] = {&neighbours[j].aligned, params_.planSteps()};
    const FormUpPlan& g = guide_.plan(state, window[0], obstacles, guide_neighbours_.data(), n,
                                      static_cast<double>(steps_flown_) * params_.dt_s);
    if (g.active) {
      for (int s = 1; s <= N; ++s) pb.desired[s] = g.desired[s];
      for (int s = 0; s < N; ++s) pb.desired_input[s] = g.desired_input[s];
      side_goal_ = g.aim;
    }
  }

  // (3.3): activation decided once from the state at k, held over the horizon.
  pb.num_obstacles = 0;
  for (const Obstacle& o : obstacles) {
    if (pb.num_obstacles < kMaxActiveObstacles &&
        obstaclePenaltyActive(p, state[kHeading], o, params_.obstacle))
      pb.obstacles[pb.num_obstacles++] = o;
  }
  out_.obstacle_active = pb.num_obstacles > 0;
  // Both modes: the activation is the obstacle mode of the priority rule (3.8); safe mode keeps
  // the penalty too (below, with why) and adds the hard rows.

  // (3.6): only the lower-priority UAV of a pair inside 2 d_D carries the penalty.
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
  if (params_.safe()) {
    // Safe mode keeps the obstacle penalty (3.3): it steers round obstacles from l_D, early,
    // where the escape rows only bind once turning away starts to be hard (without it UAV 4 of
    // paper_arrow met obstacle O3 too fast to pass it on its slot's side). It drops the
    // inter-UAV penalty (3.6): both UAVs of a pair keep their planes instead, and the push of
    // the lower-priority UAV fought the planes (sweeps of 100 seeds: 86 -> 92 runs formed by
    // 150 s, no run less safe). The ids logged as avoided are those this UAV has plane rows
    // with (addSafetyRows).
    pb.num_avoided = 0;
    out_.num_avoiding = 0;
  }
  // Outside interaction range: farther than 2 d_D at s = 0 for certain, so only the rank.
  for (int j = 0; j < num_out_of_range; ++j)
    if (outranks(out_of_range[j], mine)) ++out_.priority_rank;
  pb.num_safety_rows = 0;
}

const ControlOutput& FormationController::update(std::int64_t, const StateVector& state,
                                                 const std::vector<ReferencePoint>& window,
                                                 const std::vector<Obstacle>& obstacles,
                                                 const NeighbourView* neighbours,
                                                 int num_neighbours,
                                                 const PriorityKey* out_of_range,
                                                 int num_out_of_range) {
  buildProblem(state, window, obstacles, neighbours, num_neighbours, out_of_range,
               num_out_of_range);
  const InputSequence guess = warmStart();
  last_guess_ = guess;
  const InputSequence committed = committedPlan();  // before addSafetyRows picks this step's side
  if (params_.safe()) addSafetyRows(obstacles, neighbours, num_neighbours, guess);

  if (inject_failure_) {
    inject_failure_ = false;
    out_.solve = SolveResult{};
    out_.solve.status = SolverStatus::kForcedFallback;
  } else {
    out_.solve = solver_.solve(problem_, guess);
  }

  InputSequence flown;
  out_.fallback_used = isFailure(out_.solve.status);
  out_.safety_fallback = false;
  out_.safety_violation_m = 0;
  bool fly_solver_point = !out_.fallback_used;
  if (params_.safe() && problem_.num_safety_rows > 0) {
    // Of the new plan and the committed one, fly the one that violates the hard rows least. A
    // failed solve (e.g. rows that cannot all hold) still offers its best point when it keeps
    // the bounds and rate limits: with an unavoidable violation, the least one is the escape.
    constexpr double kViolationTol_m = 0.01;
    const bool usable = out_.solve.status != SolverStatus::kForcedFallback &&
                        solver_.feasible(last_command_, out_.solve.inputs, 1e-7);
    const double v_new = usable ? solver_.safetyViolation(problem_, out_.solve.inputs)
                                : std::numeric_limits<double>::infinity();
    InputSequence fallback{};
    if (v_new > kViolationTol_m || out_.fallback_used) {
      // The alternatives: the committed plan, and the escape turns flown from now (the
      // manoeuvre the obstacle rows keep possible from k+N, begun N steps earlier).
      double v_best = std::numeric_limits<double>::infinity();
      const InputSequence candidates[3] = {solver_.project(last_command_, committed),
                                           escapeNow(LookaheadKind::kEscapeLeft),
                                           escapeNow(LookaheadKind::kEscapeRight)};
      for (const InputSequence& c : candidates) {
        const double v = solver_.safetyViolation(problem_, c);
        if (v < v_best) {
          v_best = v;
          fallback = c;
        }
      }
      fly_solver_point = usable && !(v_best < v_new);
      out_.safety_fallback = !out_.fallback_used && !fly_solver_point;
      out_.safety_violation_m = std::max(0.0, fly_solver_point ? v_new : v_best);
    } else {
      out_.safety_violation_m = std::max(0.0, v_new);
    }
    out_.fallback_used = !fly_solver_point;
    if (fly_solver_point) {
      out_.solve.inputs = solver_.project(last_command_, out_.solve.inputs);
    } else {
      out_.solve.inputs = fallback;
      out_.solve.cost = solver_.cost(problem_, fallback, nullptr);
    }
    flown = out_.solve.inputs;
  } else if (out_.fallback_used) {
    // Safe fallback: the shifted previous plan (or the held command) projected onto the bounds
    // and rate limits, so the applied command is always admissible.
    flown = solver_.project(last_command_, committed);
    out_.solve.cost = solver_.cost(problem_, flown, nullptr);
  } else {
    flown = out_.solve.inputs;
  }
  out_.command = flown[0];
  solver_.predict(state, flown, out_.predicted);
  const int plan_steps = params_.planSteps();
  if (params_.safe()) {
    solver_.predictLookahead(state, flown, problem_.tail, plan_steps, lookahead_);
    for (int s = 0; s <= plan_steps; ++s) out_.plan_positions[s] = lookahead_[s].head<2>();
  } else {
    for (int s = 0; s <= plan_steps; ++s) out_.plan_positions[s] = out_.predicted[s].head<2>();
  }
  previous_plan_ = flown;
  has_previous_plan_ = true;
  ++steps_flown_;
  last_command_ = out_.command;
  return out_;
}

}  // namespace skein
