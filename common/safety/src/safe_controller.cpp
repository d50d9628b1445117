// SafeFormationController's hooks but the hard rows (safe_controller_rows.cpp): the shaping of
// the desired states, the warm start, the choice of the flown plan and the published plan.
#include "skein/safety/safe_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skein {

SafeFormationController::SafeFormationController(int id, FormationOffset slot,
                                                 const ControllerParams& params)
    : FormationController(id, slot, params, kMaxSafetyRows), guide_(params, slot),
      arrival_(params), rows_(solver_) {
  escape_side_.fill(-1);  // no side chosen for any obstacle yet
  rows_.bind(problem_, safety_);  // both members: bound once
}

void SafeFormationController::reset(const InputVector& initial_command) {
  FormationController::reset(initial_command);
  guide_.reset();
  arrival_.reset();
}

double safetyReach_m(const ControllerParams& p, double t_s) {
  return 0.5 * p.vehicle.gravity_mps2 * std::tan(p.bounds.roll_max_rad) * t_s * t_s + 30.0;
}

void SafeFormationController::shapeDesired(const StepInputs& in) {
  // The slot's own heading, speed and roll as it moves with the formation (instead of the
  // reference point's), u(k+N-1) weighed by P too (it is held beyond the horizon), and the
  // look-ahead's tail.
  const int N = params_.horizon;
  NmpcProblem& pb = problem_;
  pb.weigh_last_input = true;
  for (int s = 0; s <= N; ++s) {
    const ReferencePoint& ref = in.window[s];
    const Position slot = slotPosition(ref, slot_);  // (2.4)
    const SlotMotion m = slotMotion(ref, slot_, params_.vehicle.gravity_mps2);
    pb.desired[s] = {slot.x(), slot.y(), m.heading_rad, m.speed_mps};
    if (s < N) pb.desired_input[s] << m.speed_mps, m.roll_rad;
    if (s == N) safety_.tail = {m.heading_rad, ref.turn_rate_radps, m.roll_rad};
  }
  out_.desired_heading_rad = pb.desired[0].heading_rad;
  side_goal_ = Position(pb.desired[N].x_m, pb.desired[N].y_m);
  bool rolled_out = false;  // the envelope or the guide set the desired states
  if (params_.safety.arrival_envelope && arrival_.plan(in.state, in.window, slot_, pb, safety_.tail)) {
    rolled_out = true;
    // Closing on the slot's track too steeply to turn onto it: the envelope's arc instead
    // (arrival_envelope.hpp). The form-up guide below still takes over round obstacles.
    side_goal_ = Position(pb.desired[N].x_m, pb.desired[N].y_m);
  }
  if (params_.safety.formup_guide) {
    // Far from the slot, the NMPC tracks the form-up guide's manoeuvre instead (formup_guide.hpp).
    const int n = std::min(in.num_neighbours, kMaxNeighbours);
    for (int j = 0; j < n; ++j) guide_neighbours_[j] = {&in.neighbours[j].aligned, params_.planLength()};
    const FormUpPlan& g = guide_.plan(in.state, in.window[0], in.obstacles, guide_neighbours_.data(), n,
                                      static_cast<double>(steps_flown_) * params_.dt_s);
    if (g.active) {
      rolled_out = true;
      for (int s = 1; s <= N; ++s) pb.desired[s] = g.desired[s];
      for (int s = 0; s < N; ++s) pb.desired_input[s] = g.desired_input[s];
      side_goal_ = g.aim;
    }
  }
  // The envelope's and the guide's roll-outs are the model's, without wind: far from its slot
  // the UAV follows them as they are, and tracks its slot in the air mass once near it.
  if (!wind_.isZero() && !rolled_out) desiredInAirMass();
}

void SafeFormationController::desiredInAirMass() {
  // A slot at d(k+s) over the ground is, in the air mass moving with the wind, at
  // d(k+s) - wind s dt, and its ground velocity less the wind is the airspeed vector to fly
  // (headings clockwise from north: (sin psi, cos psi)).
  NmpcProblem& pb = problem_;
  const int N = params_.horizon;
  for (int s = 0; s <= N; ++s) {
    DesiredState& d = pb.desired[s];
    d.x_m -= wind_.x() * s * params_.dt_s;
    d.y_m -= wind_.y() * s * params_.dt_s;
    const Position air = d.speed_mps * Position(std::sin(d.heading_rad), std::cos(d.heading_rad)) - wind_;
    d.heading_rad = std::atan2(air.x(), air.y());
    d.speed_mps = air.norm();
    if (s < N) pb.desired_input[s][0] = d.speed_mps;
  }
  safety_.tail.heading_rad = pb.desired[N].heading_rad;
}

void SafeFormationController::shapeAvoidance() {
  // Safe mode keeps the obstacle penalty (3.3): it steers round obstacles from l_D, early,
  // where the escape rows only bind once turning away starts to be hard. It drops the inter-UAV
  // penalty (3.6): both UAVs of a pair keep their planes instead (docs/safe-mode.md). The ids
  // logged as avoided are those this UAV has plane rows with (addPlaneRows).
  problem_.num_avoided = 0;
  out_.num_avoiding = 0;
}

InputSequence SafeFormationController::committedPlan() const {
  // When obstacle rows bound the last plan, its new last input begins the escape turn those
  // rows kept possible: the committed plan then flies the very trajectory the rows checked, so
  // it stays as clear as it was (recursive feasibility, up to the plant's rounding).
  InputSequence plan = FormationController::committedPlan();
  const int N = params_.horizon;
  if (has_previous_plan_ && committed_escape_ >= 0) {
    bool ramping[2];
    plan[N - 1] = rows_.escapeCommand(escapeKind(committed_escape_), previous_plan_[N - 1], ramping);
  }
  return plan;
}

InputSequence SafeFormationController::warmStart() const {
  // The committed plan: its look-ahead is the trajectory the rows were drawn on.
  if (params_.solver.warm_start && has_previous_plan_) return committedPlan();
  return FormationController::warmStart();
}

InputSequence SafeFormationController::escapeNow(LookaheadKind side) const {
  // The escape turn's commands from the command held now: roll to the bound, speed to its
  // minimum, both at the rate limits (admissible by construction).
  InputSequence plan{};
  InputVector cmd = last_command_;
  bool ramping[2];
  for (int s = 0; s < params_.horizon; ++s) plan[s] = cmd = rows_.escapeCommand(side, cmd, ramping);
  return solver_.project(last_command_, plan);
}

InputSequence SafeFormationController::leastViolating(const InputSequence& committed,
                                                      double& violation) {
  // The committed plan, and the escape turns flown from now (the manoeuvre the obstacle rows
  // keep possible from k+N, begun N steps earlier).
  InputSequence best{};
  violation = std::numeric_limits<double>::infinity();
  // With a moving obstacle near, every escape of this step (the fast and level ones too).
  for (int c = -1; c < num_escapes_; ++c) {
    const InputSequence candidate =
        c < 0 ? solver_.project(last_command_, committed) : escapeNow(escapeKind(c));
    const double v = rows_.violation(candidate);
    if (v < violation) {
      violation = v;
      best = candidate;
    }
  }
  return best;
}

void SafeFormationController::setStartManoeuvre(const EscapeManoeuvre& m, double v_target_mps,
                                                std::int64_t handover_step) {
  start_ = m;
  start_v_target_mps_ = v_target_mps;
  start_until_ = handover_step;
}

InputVector SafeFormationController::startCommandAt(int s, const InputVector& previous) const {
  // The start manoeuvre's command for step k+s after `previous`, as the start-feasibility test
  // flies it.
  return escapeManoeuvreCommand(start_, params_, start_v_target_mps_,
                                static_cast<int>(problem_.step) + s, previous);
}

InputSequence SafeFormationController::startCommands(int steps) const {
  InputSequence plan{};
  InputVector cmd = last_command_;
  for (int s = 0; s < steps; ++s) plan[s] = cmd = startCommandAt(s, cmd);
  return plan;
}

bool SafeFormationController::chooseFlown(const InputSequence& committed, InputSequence& flown) {
  if (inStartManoeuvre()) {
    // The start manoeuvre is flown whatever the solver found (counted as a safety fallback).
    flown = out_.solve.inputs = startCommands(params_.horizon);
    out_.solve.cost = solver_.cost(problem_, flown, nullptr);
    out_.fallback_used = out_.safety_fallback = true;
    out_.safety_violation_m = 0;
    return true;
  }
  // Of the new plan and the alternatives, fly the one that violates the hard rows least. A
  // failed solve (e.g. rows that cannot all hold) still offers its best point when it keeps
  // the bounds and rate limits: with an unavoidable violation, the least one is the escape.
  out_.safety_fallback = false;
  out_.safety_violation_m = 0;
  if (safety_.num_rows == 0) return false;
  constexpr double kViolationTol_m = 0.01;
  const bool usable = out_.solve.status != SolverStatus::kForcedFallback &&
                      solver_.feasible(last_command_, out_.solve.inputs, 1e-7);
  const double v_new = usable ? rows_.violation(out_.solve.inputs)
                              : std::numeric_limits<double>::infinity();
  bool fly_solver_point = !out_.fallback_used;
  InputSequence fallback{};
  if (v_new > kViolationTol_m || out_.fallback_used) {
    double v_best = 0;
    fallback = leastViolating(committed, v_best);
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
  return true;
}

void SafeFormationController::planPositions(const StateVector& state, const InputSequence& flown) {
  // The published plan goes on beyond N along the look-ahead (LookaheadTail), s = 0..L.
  const int plan_length = params_.planLength();
  if (inStartManoeuvre()) {
    // The start manoeuvre over the whole look-ahead: what this UAV will fly until it hands over.
    InputVector cmd = last_command_;
    lookahead_[0] = state;
    for (int s = 0; s < plan_length; ++s) {
      cmd = startCommandAt(s, cmd);
      lookahead_[s + 1] = solver_.model().step(lookahead_[s], cmd, params_.dt_s,
                                               params_.solver.model_substeps);
    }
    for (int s = 0; s <= plan_length; ++s) out_.plan_positions[s] = lookahead_[s].head<2>();
    return;
  }
  rows_.predictLookahead(state, flown, safety_.tail, plan_length, lookahead_);
  for (int s = 0; s <= plan_length; ++s) out_.plan_positions[s] = lookahead_[s].head<2>();
}

}  // namespace skein
