#include "skein/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skein {

FormationController::FormationController(int id, FormationOffset slot,
                                         const ControllerParams& params)
    : id_(id), slot_(slot), params_(params), solver_(params) {
  escape_side_.fill(-1);
}

void FormationController::reset(const InputVector& initial_command) {
  last_command_ = initial_command;
  has_previous_plan_ = false;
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

  // (3.3): activation decided once from the state at k, held over the horizon.
  pb.num_obstacles = 0;
  for (const Obstacle& o : obstacles) {
    if (pb.num_obstacles < kMaxActiveObstacles &&
        obstaclePenaltyActive(p, state[kHeading], o, params_.obstacle))
      pb.obstacles[pb.num_obstacles++] = o;
  }
  out_.obstacle_active = pb.num_obstacles > 0;
  // Safe mode keeps the activation (it is the obstacle mode of the priority rule and of the
  // planes' shares) but not the penalty: the hard rows keep the UAV clear, and the paper's
  // push away from the obstacle's centre, blind to the slot and to the neighbours, fought them
  // (in sweeps it turned pairs heading for one obstacle into each other).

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

namespace {
// Obstacle rows are sampled: every step of the horizon, every second beyond (and the last);
// 1 s of flight is at most 200 m, whose chord cuts into a circle of radius R by 200^2 / 8R
// (12 m at R = 400 m), inside the margin.
bool sampledStep(int s, int N, int L_esc) { return s <= N || s % 2 == 0 || s == L_esc; }
}  // namespace

void FormationController::addSafetyRows(const std::vector<Obstacle>& obstacles,
                                        const NeighbourView* neighbours, int num_neighbours,
                                        const InputSequence& guess) {
  // Only rows that could bind are added (safetyReach_m, from the warm start), then sorted as
  // evaluateSafetyRows walks them: rows at s <= N, then each continuation beyond N, by step.
  NmpcProblem& pb = problem_;
  EscapeTurns turns;
  turns.start = solver_.project(last_command_, guess);
  pb.num_safety_rows = 0;
  out_.safety_rows_truncated = false;
  out_.hemmed = false;
  committed_escape_ = -1;
  addPlaneRows(neighbours, num_neighbours, turns.start);
  turns.num_planes = pb.num_safety_rows;
  addObstacleRows(obstacles, turns);
  sortSafetyRows();
  out_.safety_rows = pb.num_safety_rows;
}

void FormationController::addSafetyRow(const SafetyRow& row) {
  NmpcProblem& pb = problem_;
  if (pb.num_safety_rows < kMaxSafetyRows) pb.safety_rows[pb.num_safety_rows++] = row;
  else out_.safety_rows_truncated = true;
}

void FormationController::addPlaneRows(const NeighbourView* neighbours, int num_neighbours,
                                       const InputSequence& start) {
  // Neighbours, on the nominal look-ahead (what both UAVs publish).
  const NmpcProblem& pb = problem_;
  const SafetyParams& sp = params_.safety;
  const int L = sp.lookahead_steps;
  const double dt = params_.dt_s;
  if (num_neighbours > 0) solver_.predictLookahead(pb.state, start, pb.tail, L, lookahead_);
  for (int j = 0; j < num_neighbours; ++j) {
    const NeighbourView& nb = neighbours[j];
    // The share of the separation this UAV keeps: half, but a UAV hemmed in by an obstacle (one
    // side left to turn away to: ControlOutput::hemmed, published as the plan's obstacle mode)
    // keeps a fifth and the other four fifths, as the paper's priority favours a UAV in obstacle
    // mode. Both UAVs read the flags from the same two plans of stamp k', so their shares add up
    // to the whole separation.
    const bool mine_hemmed = nb.has_own && nb.own_obstacle_active;
    const bool other_hemmed = nb.priority.obstacle_active;
    const double share = mine_hemmed == other_hemmed ? 0.5 : (mine_hemmed ? 0.2 : 0.8);
    for (int s = 1; s <= L; ++s) {
      // The plane through the midpoint of the two plans of stamp k', normal from the
      // neighbour's towards this UAV's: both UAVs keeping separation / 2 on their side keeps
      // the pair separation apart whatever each of them plans now (Buffered Voronoi Cells in
      // time, Zhou et al. 2017; MADER's separating planes).
      const Position mine = nb.has_own ? nb.own_aligned[s] : lookahead_[s].head<2>();
      const Position other = nb.aligned[s];
      const Position d = mine - other;
      const double dist = d.norm();
      if (!(dist < sp.separation_m + 2 * safetyReach_m(params_, (s + nb.age_steps) * dt)))
        continue;
      if (dist < 1e-6) continue;  // no direction: the penalty and the next step separate them
      const Position n = d / dist;
      const Position mid = 0.5 * (mine + other);
      addSafetyRow({SafetyRow::kPlane, s, LookaheadKind::kNominal, n.x(), n.y(),
                    n.dot(mid) + share * sp.separation_m, nb.id});
      if ((out_.num_avoiding == 0 || out_.avoiding_ids[out_.num_avoiding - 1] != nb.id) &&
          out_.num_avoiding < kMaxAvoidedNeighbours)
        out_.avoiding_ids[out_.num_avoiding++] = nb.id;
    }
  }
}

const LookaheadStates& FormationController::escapeTurn(int side, EscapeTurns& turns) {
  // side 0: left, 1: right; predicted once per step, when an obstacle first asks for it.
  const NmpcProblem& pb = problem_;
  LookaheadStates& x = side == 0 ? escape_left_ : escape_right_;
  if (!turns.predicted[side]) {
    solver_.predictEscape(pb.state, turns.start,
                          side == 0 ? LookaheadKind::kEscapeLeft : LookaheadKind::kEscapeRight,
                          params_.safety.obstacle_lookahead_steps, x);
    turns.predicted[side] = true;
    double v = 0;
    for (int r = 0; r < turns.num_planes; ++r) {
      const SafetyRow& row = pb.safety_rows[r];
      v = std::max(v, row.bound_m - (row.ax * x[row.s][kX] + row.ay * x[row.s][kY]));
    }
    turns.plane_violation[side] = v;
  }
  return x;
}

int FormationController::chooseEscapeSide(int o, const Obstacle& ob, const double clear[2],
                                          const double plane_violation[2]) const {
  // Of the turns that clear the obstacle, the one that does not turn into a neighbour (its
  // planes: two UAVs heading for the same obstacle must not escape towards each other), then the
  // one towards the slot (passing the obstacle on the slot's side), then the one that clears
  // more. Kept while its turn clears (a plan that keeps its rows sits on them: lost only by more
  // than 5 m) and keeps the planes; changed when the other side does clearly better (50 m).
  const NmpcProblem& pb = problem_;
  const int N = params_.horizon;
  const auto clears = [&](int side) { return clear[side] >= -5.0; };
  const auto crosses = [&](int side) { return plane_violation[side] > 10.0; };
  int side = escape_side_[o];
  const bool keep = side >= 0 && clears(side) &&
                    !(crosses(side) && clears(1 - side) &&
                      plane_violation[1 - side] + 50.0 < plane_violation[side]);
  if (!keep && side >= 0 && !clears(side) && !(clear[1 - side] > clear[side] + 50.0)) {
    // Neither turn clears by much: stay on the side already taken.
  } else if (!keep) {
    const Position to_obstacle = ob.centre() - pb.state.head<2>();
    const Position to_slot = Position(pb.desired[N].x_m, pb.desired[N].y_m) - pb.state.head<2>();
    const double cross = to_obstacle.x() * to_slot.y() - to_obstacle.y() * to_slot.x();
    // The slot left of the obstacle: pass it on its left, obstacle on the right, escape left.
    const int goal = to_slot.dot(to_obstacle) > 0 ? (cross > 0 ? 0 : 1) : -1;
    auto better = [&](int a, int b) {  // is side a a better choice than b?
      if (clears(a) != clears(b)) return clears(a);
      if (!clears(a)) return clear[a] > clear[b];
      if (std::abs(plane_violation[a] - plane_violation[b]) > 10.0)
        return plane_violation[a] < plane_violation[b];
      if (goal >= 0) return a == goal;
      return clear[a] > clear[b];
    };
    side = better(1, 0) ? 1 : 0;
  }
  return side;
}

void FormationController::addObstacleRows(const std::vector<Obstacle>& obstacles,
                                          EscapeTurns& turns) {
  // Obstacles, on an escape turn away from each (SafetyRow), sampled (sampledStep).
  const NmpcProblem& pb = problem_;
  const SafetyParams& sp = params_.safety;
  const int N = params_.horizon, L_esc = sp.obstacle_lookahead_steps;
  const double dt = params_.dt_s;
  const int num_obstacles = std::min<int>(static_cast<int>(obstacles.size()), kMaxActiveObstacles);
  double tightest = std::numeric_limits<double>::infinity();
  for (int o = 0; o < num_obstacles; ++o) {
    const Obstacle& ob = obstacles[static_cast<std::size_t>(o)];
    const double bound = ob.radius_m + sp.obstacle_margin_m;
    // Beyond any reach of the look-ahead: no rows, and the side is chosen afresh next time.
    const double reach = L_esc * dt * params_.bounds.speed_max_mps;
    if ((pb.state.head<2>() - ob.centre()).norm() - bound > reach) {
      escape_side_[o] = -1;
      continue;
    }
    double clear[2], slack[2];  // least clearance of each side's escape, and beyond the reach
    for (int side = 0; side < 2; ++side) {
      const LookaheadStates& x = escapeTurn(side, turns);
      clear[side] = slack[side] = std::numeric_limits<double>::infinity();
      for (int s = 1; s <= L_esc; ++s) {
        if (!sampledStep(s, N, L_esc)) continue;
        const double c = (x[s].head<2>() - ob.centre()).norm() - bound;
        clear[side] = std::min(clear[side], c);
        slack[side] = std::min(slack[side], c - 2 * safetyReach_m(params_, s * dt));
      }
    }
    const int side = chooseEscapeSide(o, ob, clear, turns.plane_violation);
    escape_side_[o] = side;
    if (slack[side] >= 0) continue;  // cannot bind
    if (clear[1 - side] < 0) out_.hemmed = true;
    if (clear[side] < tightest) {  // the escape the flown plan continues into (committedPlan)
      tightest = clear[side];
      committed_escape_ = side;
    }
    const LookaheadKind tail = side == 0 ? LookaheadKind::kEscapeLeft : LookaheadKind::kEscapeRight;
    for (int s = 1; s <= L_esc; ++s)
      if (sampledStep(s, N, L_esc)) addSafetyRow({SafetyRow::kCircle, s, tail, ob.x_m, ob.y_m, bound, o});
  }
}

void FormationController::sortSafetyRows() {
  // Insertion sort (stable, no allocation) by group, then step.
  NmpcProblem& pb = problem_;
  const int N = params_.horizon;
  auto key = [&](const SafetyRow& r) {
    return (r.s <= N ? 0 : 1 + static_cast<int>(r.tail)) * (kMaxObstacleLookahead + 1) + r.s;
  };
  for (int i = 1; i < pb.num_safety_rows; ++i) {
    const SafetyRow row = pb.safety_rows[i];
    const int k = key(row);
    int j = i - 1;
    for (; j >= 0 && key(pb.safety_rows[j]) > k; --j) pb.safety_rows[j + 1] = pb.safety_rows[j];
    pb.safety_rows[j + 1] = row;
  }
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
  last_command_ = out_.command;
  return out_;
}

}  // namespace skein
