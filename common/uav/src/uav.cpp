#include "skein/uav/uav.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "skein/safety/safe_controller.hpp"
#include "skein/uav/held_plan.hpp"

namespace skein {

namespace {
// The controller is chosen once, here: safe mode's (common/safety) or the paper's.
std::unique_ptr<FormationController> makeController(int id, FormationOffset slot,
                                                    const ControllerParams& params) {
  if (params.safe()) return std::make_unique<SafeFormationController>(id, slot, params);
  return std::make_unique<FormationController>(id, slot, params);
}
}  // namespace

namespace {
// The airspeed the gust field is crossed at: the middle of the speed bounds (the formation's).
double gustAirspeed_mps(const ControllerParams& p) {
  return 0.5 * (p.bounds.speed_min_mps + p.bounds.speed_max_mps);
}
}  // namespace

void UavAgentCore::setDisturbance(const DisturbanceParams& d) {
  plant_ = DisturbedPlant(params_.vehicle, d, id_, params_.dt_s, params_.solver.plant_substeps,
                          gustAirspeed_mps(params_));
}

UavAgentCore::UavAgentCore(int id, FormationOffset slot, const VehicleState& initial,
                           const ControllerParams& params, const DelayModel& delay)
    : id_(id),
      params_(params),
      delay_(delay),
      plant_(params.vehicle, DisturbanceParams{}, id, params.dt_s, params.solver.plant_substeps,
             gustAirspeed_mps(params)),
      state_(initial.vector()),
      measured_(initial.vector()),
      navigation_(params.vehicle),
      controller_(makeController(id, slot, params)),
      store_(std::max(8, maxDueAgeSteps(delay.params(), params.dt_s) + 1)),
      own_plans_(std::max(8, params.max_plan_age_steps + 2)) {
  // Before the run the autopilot holds the vehicle's own speed and roll.
  InputVector held;
  held << initial.speed_mps, initial.roll_rad;
  controller_->reset(held);
  views_.reserve(kMaxNeighbours);
  air_obstacles_.reserve(kMaxActiveObstacles);
  out_of_range_.reserve(kMaxNeighbours);
  record_.avoiding_ids.reserve(kMaxAvoidedNeighbours);
  record_.plan_ages_steps.reserve(kMaxNeighbours);
  record_.predictions.reserve(kMaxNeighbours);
  plan_.id = id;
  plan_.plan_length = params.planLength();
  // Interaction range: paper mode, the penalty's 2 d_D; safe mode also every pair whose
  // separating planes could bind over the look-ahead of a plan of the oldest usable age.
  interaction_range_m_ = 2.0 * params.inter_uav.protection_radius_m;
  if (params.safe()) {
    const double t = (params.safety.lookahead_steps + params.max_plan_age_steps) * params.dt_s;
    interaction_range_m_ = std::max(interaction_range_m_,
                                    params.safety.separation_m + 2 * safetyReach_m(params, t));
  }
}

void UavAgentCore::resume(const StepRecord& last, const NeighbourPlan& last_plan, std::int64_t k) {
  if (k == last.step + 1) {
    state_ = plant_.step(last.state.vector(), last.command, last.step);
    controller_->reset(last.command);
    return;
  }
  VehicleState s = heldState(last_plan, k, params_.dt_s, params_.vehicle.gravity_mps2);
  s.speed_mps = std::clamp(s.speed_mps, params_.bounds.speed_min_mps, params_.bounds.speed_max_mps);
  s.roll_rad = std::clamp(s.roll_rad, -params_.bounds.roll_max_rad, params_.bounds.roll_max_rad);
  state_ = s.vector();
  InputVector held;
  held << s.speed_mps, s.roll_rad;
  controller_->reset(held);
}

double UavAgentCore::rangeAtStamp(const NeighbourPlan& plan) const {
  if (!(delay_.params().range_half_loss_m > 0)) return std::nan("");
  // This UAV's measured position at the plan's stamp (lockstep: always held, as a plan of step
  // k' arrives after this UAV began step k'), else its newest.
  if (newest_fix_ < 0 || plan.step < 0) return std::nan("");
  const auto at = [&](std::int64_t k) -> const OwnFix& {
    return own_fixes_[static_cast<std::size_t>(k) % own_fixes_.size()];
  };
  const OwnFix& f = at(plan.step).step == plan.step ? at(plan.step) : at(newest_fix_);
  return (f.position - plan.positions[0]).norm();
}

PlanReceipt UavAgentCore::receivePlan(const NeighbourPlan& plan, std::string* why) {
  if (plan.id == id_) return PlanReceipt::kOwn;
  const std::string problem = checkPlan(plan, params_.planLength());
  if (!problem.empty()) {
    ++counters_.invalid_plans;
    if (why) *why = problem;
    return PlanReceipt::kInvalid;
  }
  if (delay_.lost(id_, plan.id, plan.step, rangeAtStamp(plan))) {
    ++counters_.dropped_plans;
    return PlanReceipt::kDropped;
  }
  store_.insert(plan);
  return PlanReceipt::kAccepted;
}

FleetStart::FleetStart(std::vector<std::pair<int, VehicleState>> starts,
                       const ControllerParams& params)
    : starts_(std::move(starts)), params_(params) {
  std::sort(starts_.begin(), starts_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
}

const StartManoeuvres& FleetStart::plan(const std::vector<Obstacle>& map) {
  const auto same = [](const Obstacle& a, const Obstacle& b) {
    return a.x_m == b.x_m && a.y_m == b.y_m && a.radius_m == b.radius_m && a.vx_mps == b.vx_mps &&
           a.vy_mps == b.vy_mps;
  };
  if (planned_ && std::equal(map.begin(), map.end(), map_.begin(), map_.end(), same)) return plan_;
  std::vector<VehicleState> states;
  states.reserve(starts_.size());
  for (const auto& [id, s] : starts_) states.push_back(s);
  // The start-feasibility test's options as the scenario loader's verdict takes them.
  plan_ = planStartManoeuvres(states, map, params_, FeasibilityOptions{});
  map_ = map;
  planned_ = true;
  return plan_;
}

void UavAgentCore::takeStartManoeuvre(const std::vector<Obstacle>& obstacles) {
  const auto& starts = fleet_->starts();
  const auto mine = std::find_if(starts.begin(), starts.end(),
                                 [&](const auto& s) { return s.first == id_; });
  auto* safe = dynamic_cast<SafeFormationController*>(controller_.get());
  if (mine == starts.end() || safe == nullptr) return;
  const std::size_t me = static_cast<std::size_t>(mine - starts.begin());
  const StartManoeuvres& start = fleet_->plan(obstacles);
  if (start.paths.size() == starts.size()) {
    // The plans of stamp -1, every UAV's (this one's among its own): the start manoeuvres as
    // committed before step 0, so the planes of step 0 are drawn between trajectories the
    // separation apart rather than between first plans made blind of each other.
    const int L = params_.planLength();
    for (std::size_t u = 0; u < starts.size(); ++u) {
      NeighbourPlan p;
      p.id = starts[u].first;
      p.step = -1;
      p.plan_length = L;
      const VehicleState& s = starts[u].second;
      const Position forward(std::sin(s.heading_rad), std::cos(s.heading_rad));
      p.positions[0] = start.paths[u][0] - s.speed_mps * params_.dt_s * forward;  // at t = -dt_s
      for (int q = 1; q <= L; ++q) p.positions[q] = start.paths[u][static_cast<std::size_t>(q - 1)];
      if (u == me) own_plans_.insert(p);
      else store_.insert(p);
    }
  }
  start_manoeuvre_ = start.found;
  if (!start.found) return;
  const EscapeManoeuvre& m = escapeFamily()[static_cast<std::size_t>(start.manoeuvre[me])];
  safe->setStartManoeuvre(m, escapeSpeedTarget(m, params_.bounds, mine->second.speed_mps),
                          start.handover_step);
}

const StepRecord& UavAgentCore::step(std::int64_t k, const std::vector<ReferencePoint>& window,
                                     const std::vector<Obstacle>& obstacles) {
  if (k == 0 && fleet_) takeStartManoeuvre(obstacles);
  measured_ = plant_.measure(state_, k);
  own_fixes_[static_cast<std::size_t>(k) % own_fixes_.size()] = {k, Position(measured_[kX], measured_[kY])};
  newest_fix_ = k;
  if (params_.safe()) {
    if (have_last_)
      wind_.update(last_measured_, last_command_, measured_, navigation_, params_.dt_s,
                   params_.solver.plant_substeps);
    controller_->setWindEstimate(wind_.wind());
  }
  gatherNeighbours(k);
  const ControlOutput& out = controller_->update(
      k, measured_, window, obstaclesInAirMass(k, obstacles), views_.data(), static_cast<int>(views_.size()),
      out_of_range_.data(), static_cast<int>(out_of_range_.size()));
  if (out.fallback_used && !out.safety_fallback) ++counters_.solver_failures;
  if (out.safety_fallback) ++counters_.safety_fallbacks;
  record(k, out);
  publish(k, out);

  // The simulated vehicle flies the first input for one period (zero-order hold).
  state_ = plant_.step(state_, out.command, k);
  have_last_ = true;
  last_measured_ = measured_;
  last_command_ = out.command;
  return record_;
}

const std::vector<Obstacle>& UavAgentCore::obstaclesInAirMass(std::int64_t k,
                                                              const std::vector<Obstacle>& obstacles) {
  // Safe mode predicts its motion through the air: there an obstacle fixed over the ground
  // drifts against the wind, centre c(t) - w (t - t_k), so x_m + w t_k and v - w.
  const Position& w = wind_.wind();
  if (!params_.safe() || w.isZero()) return obstacles;
  air_obstacles_ = obstacles;  // capacity kept from step to step
  const double t_k = static_cast<double>(k) * params_.dt_s;
  for (Obstacle& o : air_obstacles_) {
    o.x_m += w.x() * t_k;
    o.y_m += w.y() * t_k;
    o.vx_mps -= w.x();
    o.vy_mps -= w.y();
  }
  return air_obstacles_;
}

const StoredPlan* UavAgentCore::usablePlan(int sender, std::int64_t k) const {
  // The freshest usable plan is stamped k-1; the delay model adds d steps, and with latency a plan
  // is used from the step at or after its arrival (delay_model.hpp).
  const int d = delay_.extraDelaySteps(id_, sender, k);
  if (delay_.params().latency_ms <= 0) return store_.newestStoredAtOrBefore(sender, k - 1 - d);
  // The start manoeuvres (stamp -1) are every UAV's own computation, not sent: no latency.
  return store_.newestStoredWhere(sender, k - 1 - d, [&](const NeighbourPlan& p) {
    return p.step < 0 || k - p.step >= delay_.dueAgeSteps(id_, sender, p.step);
  });
}

void UavAgentCore::alignView(NeighbourView& v, const NeighbourPlan& plan, std::int64_t k,
                             const Position& drift_per_step) {
  const int L = params_.planLength();
  v.aligned = alignPlan(plan, k, L);
  const bool drift = !drift_per_step.isZero();  // no wind: not even a + 0.0 (it would turn -0.0)
  if (drift)
    for (auto& p : v.aligned) p += drift_per_step * v.age_steps;
  record_.predictions.push_back({v.id, v.aligned[0]});
  v.has_own = false;
  v.own_obstacle_active = false;
  if (!params_.safe()) return;
  // This UAV's own plan of the neighbour's stamp (the pair's common data, see NeighbourView).
  if (const NeighbourPlan* mine = own_plans_.newestAtOrBefore(id_, plan.step)) {
    v.own_aligned = alignPlan(*mine, k, L);
    if (drift)
      for (auto& p : v.own_aligned) p += drift_per_step * static_cast<double>(k - mine->step);
    v.own_obstacle_active = mine->obstacle_active;
    v.has_own = true;
  }
}

void UavAgentCore::gatherNeighbours(std::int64_t k) {
  const int L = params_.planLength();
  views_.clear();
  out_of_range_.clear();
  record_.plan_ages_steps.clear();
  record_.predictions.clear();
  // Interaction range: the pair must be able to come within 2 d_D over the horizon. This UAV
  // moves at most N dt max(v, v_max) (the speed lags towards commands within the bounds); the
  // factor covers the RK4 stages' rounding.
  const Position own(measured_[kX], measured_[kY]);
  const double own_reach = L * params_.dt_s *
                           std::max(measured_[kSpeed], params_.bounds.speed_max_mps) * (1 + 1e-6);
  // Safe mode in wind: a plan is a prediction in the air mass from its stamp, so a neighbour's
  // plan of age a has drifted w a dt since; this UAV plans in the air mass from step k, where the
  // neighbour is its plan shifted by that drift (the obstacles likewise, obstaclesInAirMass).
  // Without wind (and in paper mode) the shift is exactly zero.
  const Position drift_per_step =
      params_.safe() ? Position(wind_.wind() * params_.dt_s) : Position(Position::Zero());
  store_.forEachSender([&](int sender) {  // ascending id: a fixed order of summation
    if (static_cast<int>(views_.size() + out_of_range_.size()) >= kMaxNeighbours) return;
    const StoredPlan* held = usablePlan(sender, k);
    if (!held) return;
    const NeighbourPlan& plan = held->plan;
    const int age = static_cast<int>(k - plan.step);
    if (age > params_.max_plan_age_steps) return;  // expired (the topic's lifespan)
    record_.plan_ages_steps.push_back(age);
    const PriorityKey priority{plan.obstacle_active, plan.distance_error_m, sender};
    const double reach = own_reach + drift_per_step.norm() * age;
    if (filter_ && !mayInteract(own, reach, plan, held->max_step_m, k, L, interaction_range_m_)) {
      out_of_range_.push_back(priority);
      return;
    }
    views_.emplace_back();
    NeighbourView& v = views_.back();
    v.id = sender;
    v.age_steps = age;
    v.priority = priority;
    alignView(v, plan, k, drift_per_step);
  });
  record_.neighbours_known = static_cast<int>(record_.plan_ages_steps.size());
  record_.neighbours_considered = static_cast<int>(views_.size());
  counters_.neighbours_known += record_.neighbours_known;
  counters_.neighbours_considered += record_.neighbours_considered;
}

void UavAgentCore::record(std::int64_t k, const ControlOutput& out) {
  record_.step = k;
  record_.t_s = static_cast<double>(k) * params_.dt_s;
  record_.id = id_;
  record_.state = VehicleState::fromVector(state_);
  record_.command = out.command;
  record_.desired_position = out.desired_position;
  record_.desired_heading_rad = out.desired_heading_rad;
  record_.distance_error_m = out.distance_error_m;
  record_.priority_rank = out.priority_rank;
  record_.obstacle_active = out.obstacle_active;
  record_.avoiding_ids.assign(out.avoiding_ids.begin(), out.avoiding_ids.begin() + out.num_avoiding);
  record_.solve_us = out.solve.solve_us;
  record_.iterations = out.solve.evaluations;
  record_.solver_status = out.solve.status;
  record_.fallback_used = out.fallback_used;
  record_.cost = out.solve.cost;
  record_.safety_rows = out.safety_rows;
  record_.safety_violation_m = out.safety_violation_m;
  record_.safety_fallback = out.safety_fallback;
}

void UavAgentCore::publish(std::int64_t k, const ControlOutput& out) {
  // The plan published for step k: p_i(k+s | k), s = 0..N (safe mode: 0..L).
  const int L = params_.planLength();
  plan_.step = k;
  for (int s = 0; s <= L; ++s) plan_.positions[s] = out.plan_positions[s];
  plan_.distance_error_m = out.distance_error_m;
  plan_.obstacle_active = params_.safe() ? out.hemmed : out.obstacle_active;
  if (params_.safe()) own_plans_.insert(plan_);
}

}  // namespace skein
