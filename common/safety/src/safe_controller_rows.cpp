// Safe mode's hard rows of one UAV's problem (SafetyRow): the separating planes with each
// neighbour, and the clearance of each near obstacle along an escape turn away from it, with the
// choice of that turn's side.
#include <algorithm>
#include <cmath>
#include <limits>

#include "skein/safety/escape_side.hpp"
#include "skein/safety/safe_controller.hpp"

namespace skein {

namespace {
// Obstacle rows are sampled: every step of the horizon, every second beyond (and the last);
// 1 s of flight is at most 200 m, whose chord cuts into a circle of radius R by 200^2 / 8R
// (12 m at R = 400 m), inside the margin; relative to an obstacle at up to 100 m/s, 300 m,
// 31 m into the smallest moving one (R = 300 m and the margin).
// Beyond L_esc (the moving look-ahead, L), every 2 s: rows that far only keep the escape
// possible, and are sampled every second once they come within L_esc.
bool sampledStep(int s, int N, int L_esc, int L) {
  if (s > L_esc) return s % 4 == 0 || s == L;
  return s <= N || s % 2 == 0 || s == L_esc;
}
int movingLookahead(const SafetyParams& sp) {
  return std::max(sp.obstacle_lookahead_steps, sp.moving_lookahead_steps);
}
}  // namespace

void SafeFormationController::addConstraints(const StepInputs& in, const InputSequence& guess) {
  // Only rows that could bind are added (safetyReach_m, from the warm start), then sorted as
  // SafetyRows::evaluate walks them: rows at s <= N, then each continuation beyond N, by step.
  EscapeTurns turns;
  turns.start = solver_.project(last_command_, guess);
  safety_.num_rows = 0;
  out_.safety_rows_truncated = false;
  out_.hemmed = false;
  committed_escape_ = -1;
  addPlaneRows(in.neighbours, in.num_neighbours, turns.start);
  turns.num_planes = safety_.num_rows;
  addObstacleRows(in.obstacles, turns);
  sortSafetyRows();
  out_.safety_rows = safety_.num_rows;
}

void SafeFormationController::addSafetyRow(const SafetyRow& row) {
  if (safety_.num_rows < kMaxSafetyRows) safety_.rows[safety_.num_rows++] = row;
  else out_.safety_rows_truncated = true;
}

void SafeFormationController::addPlaneRows(const NeighbourView* neighbours, int num_neighbours,
                                       const InputSequence& start) {
  // Neighbours, on the nominal look-ahead (what both UAVs publish).
  const NmpcProblem& pb = problem_;
  const SafetyParams& sp = params_.safety;
  const int L = sp.lookahead_steps;
  const double dt = params_.dt_s;
  if (num_neighbours > 0) rows_.predictLookahead(pb.state, start, safety_.tail, L, lookahead_);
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

const LookaheadStates& SafeFormationController::escapeTurn(int e, EscapeTurns& turns) {
  // Predicted once per step, when an obstacle first asks for it, over turns.steps.
  const NmpcProblem& pb = problem_;
  LookaheadStates& x = escapes_[static_cast<std::size_t>(e)];
  if (!turns.predicted[e]) {
    rows_.predictEscape(pb.state, turns.start, escapeKind(e), turns.steps, x);
    turns.predicted[e] = true;
    double v = 0;
    for (int r = 0; r < turns.num_planes; ++r) {
      const SafetyRow& row = safety_.rows[r];
      v = std::max(v, row.bound_m - (row.ax * x[row.s][kX] + row.ay * x[row.s][kY]));
    }
    turns.plane_violation[e] = v;
  }
  return x;
}

int SafeFormationController::escapeLookahead(const Obstacle& ob, int e) const {
  // A slow turn by a static obstacle ends in its loiter disc; any other escape is only as good
  // as its path, checked over the moving look-ahead.
  return ob.moving() || e >= 2 ? movingLookahead(params_.safety) : params_.safety.obstacle_lookahead_steps;
}

Position SafeFormationController::centreAtStep(const Obstacle& ob, int s) const {
  // Static obstacles take no time arithmetic at all (their rows stay bit for bit).
  if (!ob.moving()) return ob.centre();
  return ob.centreAt(static_cast<double>(problem_.step + s) * params_.dt_s);
}

void SafeFormationController::measureEscapes(const std::vector<Obstacle>& obstacles,
                                             EscapeTurns& turns) {
  // Each obstacle the look-ahead could reach, with each escape turn's least clearance from it
  // over the look-ahead and of its disc at the end (kDisc).
  const NmpcProblem& pb = problem_;
  const SafetyParams& sp = params_.safety;
  const int N = params_.horizon, L_esc = sp.obstacle_lookahead_steps;
  const double dt = params_.dt_s, g = params_.vehicle.gravity_mps2;
  // Beyond the look-ahead's reach and that of the largest disc beyond it: no rows.
  const double max_disc_m = params_.bounds.speed_max_mps * params_.bounds.speed_max_mps /
                            (g * std::tan(params_.bounds.roll_max_rad));
  const double reach = L_esc * dt * params_.bounds.speed_max_mps + 2 * max_disc_m;
  const int num_obstacles = std::min<int>(static_cast<int>(obstacles.size()), kMaxActiveObstacles);
  turns.num_near = 0;
  turns.num_escapes = 2;
  turns.steps = L_esc;
  for (int o = 0; o < num_obstacles; ++o) {
    const Obstacle& ob = obstacles[static_cast<std::size_t>(o)];
    NearObstacle& near = turns.near[turns.num_near];
    near = NearObstacle{};
    near.index = o;
    near.moving = ob.moving();
    near.bound_m = ob.radius_m + sp.obstacle_margin_m;
    // A moving obstacle is met where it will be: its reach grows by its own travel, over its own
    // look-ahead.
    const int L = near.moving ? movingLookahead(sp) : L_esc;
    const double travel = std::hypot(ob.vx_mps, ob.vy_mps) * L * dt;
    const double reach_ob = near.moving ? L * dt * params_.bounds.speed_max_mps : reach;
    if ((pb.state.head<2>() - centreAtStep(ob, 0)).norm() - near.bound_m > reach_ob + travel) continue;
    ++turns.num_near;
    if (near.moving) {
      turns.num_escapes = kNumEscapes;
      turns.steps = std::max(turns.steps, L);
    }
  }
  num_escapes_ = turns.num_escapes;
  for (int q = 0; q < turns.num_near; ++q) {
    NearObstacle& near = turns.near[q];
    const Obstacle& ob = obstacles[static_cast<std::size_t>(near.index)];
    for (int e = 0; e < kNumEscapes; ++e)
      near.path_m[e] = near.slack_m[e] = -std::numeric_limits<double>::infinity();
    for (int e = 0; e < turns.num_escapes; ++e) {
      const int L = escapeLookahead(ob, e);
      const LookaheadStates& x = escapeTurn(e, turns);
      near.path_m[e] = near.slack_m[e] = std::numeric_limits<double>::infinity();
      for (int s = 1; s <= L; ++s) {
        if (!sampledStep(s, N, L_esc, L)) continue;
        const double c = (x[s].head<2>() - centreAtStep(ob, s)).norm() - near.bound_m;
        near.path_m[e] = std::min(near.path_m[e], c);
        near.slack_m[e] = std::min(near.slack_m[e], c - 2 * safetyReach_m(params_, s * dt));
      }
      // A loiter proves nothing against an obstacle that moves on into it: no disc then.
      if (e < 2)
        near.end_m[e] = L_esc > N && !ob.moving()
                            ? escapeDiscClearance(x[L_esc], escapeKind(e), g, ob.centre()) -
                                  near.bound_m
                            : near.path_m[e];
    }
  }
}

void SafeFormationController::groupNearObstacles(const std::vector<Obstacle>& obstacles,
                                                 EscapeTurns& turns) const {
  // Near obstacles with no passage between their margins escape as one: a turn that clears one
  // of them into the other is no escape. (Grouping those with gaps up to 1 km as well, which
  // a UAV has no room to turn in, cut obstacle_field's incursion runs from 4 to 2 in 60 but
  // raised its collision runs from 2 to 8.) Union by a label, smallest wins.
  const double gap_m = 2 * params_.safety.obstacle_margin_m;
  for (int q = 0; q < turns.num_near; ++q) turns.near[q].group = q;
  if (turns.num_escapes > 2) {
    // With a moving obstacle near, one escape from all of them: escapes chosen apart, one per
    // obstacle, led into each other's obstacles (moving seed 9: three crossing at once, 330 m in).
    for (int q = 0; q < turns.num_near; ++q) turns.near[q].group = 0;
    return;
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (int a = 0; a < turns.num_near; ++a)
      for (int b = a + 1; b < turns.num_near; ++b) {
        NearObstacle& na = turns.near[a];
        NearObstacle& nb = turns.near[b];
        if (na.group == nb.group) continue;
        const Obstacle& oa = obstacles[static_cast<std::size_t>(na.index)];
        const Obstacle& ob = obstacles[static_cast<std::size_t>(nb.index)];
        const double gap = (centreAtStep(oa, 0) - centreAtStep(ob, 0)).norm() - oa.radius_m -
                           ob.radius_m;
        if (gap >= gap_m) continue;
        na.group = nb.group = std::min(na.group, nb.group);
        changed = true;
      }
  }
}

namespace {
constexpr double kCommitEscape_m = 50;  // clearance below which the committed plan escapes
static_assert(kMovingEscapes == kNumEscapes, "chooseMovingEscape picks among every escape");
}  // namespace

int SafeFormationController::chooseGroupEscape(const std::vector<Obstacle>& obstacles,
                                               const EscapeTurns& turns, int q,
                                               double& side_clear) {
  // The escape of the group whose first member is near[q], from its members' least clearances
  // (and that escape's, into side_clear); kept in escape_side_ for the next step.
  double clear[2] = {std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity()};
  const NearObstacle* least = &turns.near[q];  // the member that leaves the least room
  double least_m = std::numeric_limits<double>::infinity();
  bool group_moving = false;
  MovingEscapeInputs moving{};
  for (int e = 0; e < kMovingEscapes; ++e) {
    moving.clear_m[e] = std::numeric_limits<double>::infinity();
    moving.plane_violation_m[e] = turns.plane_violation[e];
  }
  for (int m = q; m < turns.num_near; ++m) {
    const NearObstacle& near = turns.near[m];
    if (near.group != q) continue;
    group_moving = group_moving || near.moving;
    double best = -std::numeric_limits<double>::infinity();
    for (int side = 0; side < 2; ++side) {
      const double c = std::min(near.path_m[side], near.end_m[side]);
      clear[side] = std::min(clear[side], c);
      best = std::max(best, c);
    }
    if (best < least_m) {
      least_m = best;
      least = &near;
    }
    for (int e = 0; e < kMovingEscapes; ++e)
      moving.clear_m[e] = std::min(moving.clear_m[e], e < 2 ? std::min(near.path_m[e], near.end_m[e])
                                                            : near.path_m[e]);
  }
  int& kept = escape_side_[static_cast<std::size_t>(turns.near[q].index)];
  int side = 0;
  if (group_moving) {
    // A moving obstacle crosses the formation's way: no split to follow, and the slow turns
    // are no escape from one that chases the UAV (chooseMovingEscape).
    moving.previous = kept;
    side = chooseMovingEscape(moving);
  } else {
    const Position centre = centreAtStep(obstacles[static_cast<std::size_t>(least->index)], 0);
    side = chooseEscapeSide({kept < 2 ? kept : -1, {clear[0], clear[1]},
                             {turns.plane_violation[0], turns.plane_violation[1]},
                             splitSideOf(problem_.state.head<2>(), centre,
                                         safety_.tail.heading_rad)});
  }
  kept = side;
  side_clear = group_moving ? moving.clear_m[side] : clear[side];
  return side;
}

void SafeFormationController::addObstacleRows(const std::vector<Obstacle>& obstacles,
                                              EscapeTurns& turns) {
  // Each near obstacle (or group of obstacles with no passage between them), on an escape turn
  // away from it and the loiter in that turn's disc beyond (SafetyRow), sampled (sampledStep).
  // The side is chosen per group: a loiter disc (1.8 km of radius at the slowest speed) clear of
  // every obstacle of the paper's map exists nowhere near its start, so one escape from all
  // obstacles would bind everywhere; UAVs pass between obstacles apart from each other.
  const double end_reach =
      2 * safetyReach_m(params_, params_.safety.obstacle_lookahead_steps * params_.dt_s);
  measureEscapes(obstacles, turns);
  groupNearObstacles(obstacles, turns);
  std::array<bool, kMaxActiveObstacles> near_now{};
  double tightest = std::numeric_limits<double>::infinity();
  for (int q = 0; q < turns.num_near; ++q) {
    const NearObstacle& first = turns.near[q];
    near_now[static_cast<std::size_t>(first.index)] = true;
    if (first.group != q) continue;  // chosen with its group's first member
    double side_clear = 0;
    const int side = chooseGroupEscape(obstacles, turns, q, side_clear);
    // The escape the next committed plan continues into (committedPlan): that of the tightest
    // group, once its rows are about to bind (a warm start turned into an escape far from
    // binding doubled the solver's evaluations over paper_arrow).
    if (side_clear < tightest && side_clear < kCommitEscape_m) {
      tightest = side_clear;
      committed_escape_ = side;
    }
    for (int m = q; m < turns.num_near; ++m)
      if (turns.near[m].group == q) addEscapeRows(obstacles, turns.near[m], side, end_reach, turns);
  }
  // Beyond reach: the side is chosen afresh when the obstacle comes near again.
  for (std::size_t o = 0; o < escape_side_.size(); ++o)
    if (!near_now[o]) escape_side_[o] = -1;
}

void SafeFormationController::addEscapeRows(const std::vector<Obstacle>& obstacles,
                                            const NearObstacle& near, int e, double end_reach,
                                            const EscapeTurns& turns) {
  // The rows of escape e (LookaheadKind 1 + e) by one obstacle; the loiter disc only on a slow
  // turn by a static obstacle.
  const int N = params_.horizon, L_esc = params_.safety.obstacle_lookahead_steps;
  const Obstacle& ob = obstacles[static_cast<std::size_t>(near.index)];
  const int L = escapeLookahead(ob, e);
  const bool disc = L_esc > N && !ob.moving() && e < 2;
  const bool end_binds = disc && near.end_m[e] < end_reach;
  if (near.slack_m[e] >= 0 && !end_binds) return;  // cannot bind
  // Hemmed: no other escape clears it (of the two slow turns only, by a static obstacle).
  const int others = e < 2 && !near.moving ? 2 : turns.num_escapes;
  bool other_clear = false;
  for (int o = 0; o < others; ++o) other_clear = other_clear || (o != e && near.path_m[o] >= 0);
  if (!other_clear) out_.hemmed = true;
  const LookaheadKind tail = escapeKind(e);
  for (int s = 1; s <= L; ++s) {
    if (!sampledStep(s, N, L_esc, L)) continue;
    const Position c = centreAtStep(ob, s);  // where a moving obstacle is at k+s
    addSafetyRow({SafetyRow::kCircle, s, tail, c.x(), c.y(), near.bound_m, near.index});
  }
  if (disc) addSafetyRow({SafetyRow::kDisc, L_esc, tail, ob.x_m, ob.y_m, near.bound_m, near.index});
}

void SafeFormationController::sortSafetyRows() {
  // Insertion sort (stable, no allocation) by group, then step.
  const int N = params_.horizon;
  auto key = [&](const SafetyRow& r) {
    return (r.s <= N ? 0 : 1 + static_cast<int>(r.tail)) * (kMaxObstacleLookahead + 1) + r.s;
  };
  for (int i = 1; i < safety_.num_rows; ++i) {
    const SafetyRow row = safety_.rows[i];
    const int k = key(row);
    int j = i - 1;
    for (; j >= 0 && key(safety_.rows[j]) > k; --j) safety_.rows[j + 1] = safety_.rows[j];
    safety_.rows[j + 1] = row;
  }
}

}  // namespace skein
