#include "skein/uav.hpp"

#include <algorithm>

namespace skein {

UavAgentCore::UavAgentCore(int id, FormationOffset slot, const VehicleState& initial,
                           const ControllerParams& params, const DelayModel& delay)
    : id_(id),
      params_(params),
      delay_(delay),
      plant_(params.vehicle),
      state_(initial.vector()),
      controller_(id, slot, params),
      store_(std::max(8, delay.params().max_steps + 2)) {
  // Before the run the autopilot holds the vehicle's own speed and roll.
  InputVector held;
  held << initial.speed_mps, initial.roll_rad;
  controller_.reset(held);
  views_.reserve(kMaxNeighbours);
  out_of_range_.reserve(kMaxNeighbours);
  record_.avoiding_ids.reserve(kMaxAvoidedNeighbours);
  record_.plan_ages_steps.reserve(kMaxNeighbours);
  plan_.id = id;
  plan_.horizon = params.horizon;
}

PlanReceipt UavAgentCore::receivePlan(const NeighbourPlan& plan, std::string* why) {
  if (plan.id == id_) return PlanReceipt::kOwn;
  const std::string problem = checkPlan(plan, params_.horizon);
  if (!problem.empty()) {
    ++counters_.invalid_plans;
    if (why) *why = problem;
    return PlanReceipt::kInvalid;
  }
  if (delay_.dropped(id_, plan.id, plan.step)) {
    ++counters_.dropped_plans;
    return PlanReceipt::kDropped;
  }
  store_.insert(plan);
  return PlanReceipt::kAccepted;
}

const StepRecord& UavAgentCore::step(std::int64_t k, const std::vector<ReferencePoint>& window,
                                     const std::vector<Obstacle>& obstacles) {
  const int N = params_.horizon;
  // Neighbour plans: the freshest usable one is stamped k-1; the delay model adds d steps.
  views_.clear();
  out_of_range_.clear();
  record_.plan_ages_steps.clear();
  // Interaction range: the pair must be able to come within 2 d_D over the horizon. This UAV
  // moves at most N dt max(v, v_max) (the speed lags towards commands within the bounds); the
  // factor covers the RK4 stages' rounding.
  const Position own(state_[kX], state_[kY]);
  const double own_reach = N * params_.dt_s *
                           std::max(state_[kSpeed], params_.bounds.speed_max_mps) * (1 + 1e-6);
  const double range = 2.0 * params_.inter_uav.protection_radius_m;
  for (int sender : store_.senders()) {  // ascending id: a fixed order of summation
    if (static_cast<int>(views_.size() + out_of_range_.size()) >= kMaxNeighbours) break;
    const int d = delay_.extraDelaySteps(id_, sender, k);
    const StoredPlan* held = store_.newestStoredAtOrBefore(sender, k - 1 - d);
    if (!held) continue;
    const NeighbourPlan* plan = &held->plan;
    const int age = static_cast<int>(k - plan->step);
    if (age > params_.max_plan_age_steps) continue;  // expired (the topic's lifespan)
    record_.plan_ages_steps.push_back(age);
    const PriorityKey priority{plan->obstacle_active, plan->distance_error_m, sender};
    if (filter_ && !mayInteract(own, own_reach, *plan, held->max_step_m, k, N, range)) {
      out_of_range_.push_back(priority);
      continue;
    }
    NeighbourView v;
    v.id = sender;
    v.age_steps = age;
    v.aligned = alignPlan(*plan, k, N);
    v.priority = priority;
    views_.push_back(v);
  }
  record_.neighbours_known = static_cast<int>(record_.plan_ages_steps.size());
  record_.neighbours_considered = static_cast<int>(views_.size());
  counters_.neighbours_known += record_.neighbours_known;
  counters_.neighbours_considered += record_.neighbours_considered;

  const ControlOutput& out = controller_.update(
      k, state_, window, obstacles, views_.data(), static_cast<int>(views_.size()),
      out_of_range_.data(), static_cast<int>(out_of_range_.size()));
  if (out.fallback_used) ++counters_.solver_failures;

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

  // The plan published for step k: p_i(k+s | k), s = 0..N.
  plan_.step = k;
  for (int s = 0; s <= N; ++s) plan_.positions[s] = out.predicted[s].head<2>();
  plan_.distance_error_m = out.distance_error_m;
  plan_.obstacle_active = out.obstacle_active;

  // The simulated vehicle flies the first input for one period (zero-order hold).
  state_ = plant_.step(state_, out.command, params_.dt_s, params_.solver.plant_substeps);
  return record_;
}

}  // namespace skein
