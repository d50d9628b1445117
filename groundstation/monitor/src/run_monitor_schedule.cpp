// RunMonitor's schedule (run_monitor.hpp): what the ground station does next, from the
// bookkeeping and the time passed in: the start-up, the lockstep barrier, the realtime clock.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skein/monitor/run_monitor.hpp"

namespace skein::ground {

namespace {

std::string joinIds(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s;
}

RunDecision decision(RunDecision::Kind kind, std::int64_t step = -1) {
  RunDecision d;
  d.kind = kind;
  d.step = step;
  return d;
}

bool readyState(AgentState s) { return s == AgentState::kReady || s == AgentState::kRunning; }

}  // namespace

RunDecision RunMonitor::next(Now now) {
  advance(now);
  if (failure_) return decision(RunDecision::Kind::kFail);
  if (!hold_state_.empty()) {
    RunDecision d = decision(RunDecision::Kind::kHoldState);
    d.uav = hold_state_.front();
    hold_state_.erase(hold_state_.begin());
    return d;
  }
  switch (phase_) {
    case Phase::kStartup: return startup(now);
    case Phase::kSteps: return config_.realtime ? realtime(now) : lockstep(now);
    case Phase::kDone: break;
  }
  return decision(RunDecision::Kind::kDone);
}

RunDecision RunMonitor::wait(Now now, std::int64_t until_ns) const {
  RunDecision d = decision(RunDecision::Kind::kWait);
  d.until_steady_ns = std::min(until_ns, now.steady_ns + kPollNs);
  return d;
}

std::int64_t RunMonitor::stepsDone() const {
  if (phase_ == Phase::kDone) return config_.steps;
  if (!config_.realtime) return std::max<std::int64_t>(cur_step_, 0);
  std::int64_t done = config_.steps;
  for (const UavRecord& u : uavs_) done = std::min<std::int64_t>(done, u.last_step + 1);
  return done;
}

bool RunMonitor::allReady() const {
  const int n = static_cast<int>(uavs_.size());
  for (const UavRecord& u : uavs_)
    if (!readyState(u.state)) return false;
  return matching_.tick_readers >= n && matching_.reference_readers >= n && matching_.telemetry_writers >= n;
}

RunDecision RunMonitor::startup(Now now) {
  if (allReady()) {
    phase_ = Phase::kSteps;
    tick_ns_ = now.steady_ns;  // resumed: the wait for the first tick's plans counts from here
    for (UavRecord& u : uavs_) u.heard_ns = std::max(u.heard_ns, now.steady_ns);
    return decision(RunDecision::Kind::kReady);
  }
  if (now.steady_ns < startup_deadline_ns_) return wait(now, startup_deadline_ns_);
  std::vector<int> never;
  for (const UavRecord& u : uavs_)
    if (!u.appeared) never.push_back(u.id);
  std::string why;
  if (!never.empty())
    why = fmt::format("UAVs that never appeared within {} s: {}", config_.timeout_s, joinIds(never));
  const std::string not_ready = notReadyReason();
  if (!not_ready.empty()) why += (why.empty() ? "" : "; ") + std::string("not ready: ") + not_ready;
  if (why.empty())
    why = fmt::format("the ground station's endpoints were not matched by every agent within {} s",
                      config_.timeout_s);
  fail(why);
  failure_->missing_ids = never;
  return decision(RunDecision::Kind::kFail);
}

// "UAV 2 matching its peers (plan writers matched 1, readers 1 of 2); UAV 3 ..."
std::string RunMonitor::notReadyReason() const {
  std::string not_ready;
  for (const UavRecord& u : uavs_) {
    if (!u.appeared || readyState(u.state)) continue;
    // Relayed plans: agents have no plan endpoints to match.
    const std::string matched =
        config_.relayed ? std::string()
                        : fmt::format("plan writers matched {}, readers {} of {}", u.plan_writers, u.plan_readers,
                                      uavs_.size() - 1);
    const std::string detail = matched + (!matched.empty() && !u.reason.empty() ? "; " : "") + u.reason;
    not_ready += fmt::format("{}UAV {} {}{}", not_ready.empty() ? "" : "; ", u.id, agentStateName(u.state),
                             detail.empty() ? std::string() : " (" + detail + ")");
  }
  return not_ready;
}

bool RunMonitor::stepComplete(std::int64_t k) const {
  const std::size_t ks = static_cast<std::size_t>(k);
  for (const UavRecord& u : uavs_)
    if (u.got[ks] == kNone) return false;
  return true;
}

RunDecision RunMonitor::tick(std::int64_t k, Now now) {
  RunDecision d = decision(RunDecision::Kind::kTick, k);
  // Relayed: every UAV's plan of step k - 1 (step k - 1 is done: they are all here).
  if (config_.relayed && k > 0)
    for (const RelayedPlan& p : relay_)
      if (p.step == k - 1) d.plans.push_back(p);
  if (resumed_from_) resumedTick(k);
  cur_step_ = k;
  tick_ns_ = now.steady_ns;
  last_tick_ns_ = now.steady_ns;
  return d;
}

RunDecision RunMonitor::lockstep(Now now) {
  if (!pending_tick_ && cur_step_ < 0) pending_tick_ = 0;
  if (!pending_tick_ && stepComplete(cur_step_)) {
    if (!resumed_from_ || cur_step_ >= *resumed_from_)  // a step of log.csv was not ticked here
      round_trip_us_.push_back(static_cast<double>(now.steady_ns - tick_ns_) * 1e-3);
    if (cur_step_ + 1 >= config_.steps) {
      cur_step_ = config_.steps;
      phase_ = Phase::kDone;
      return decision(RunDecision::Kind::kDone);
    }
    pending_tick_ = cur_step_ + 1;
  }
  if (pending_tick_) {
    // The obstacle maps due by step k go out before its tick.
    const std::int64_t k = *pending_tick_;
    if (next_update_ < config_.obstacle_update_steps.size() && config_.obstacle_update_steps[next_update_] <= k) {
      RunDecision d = decision(RunDecision::Kind::kObstacles, k);
      d.update = next_update_++;
      return d;
    }
    if (!relayPlansIn(k)) return awaitRelayPlans(k, now);  // resumed: the first tick's plans
    pending_tick_.reset();
    return tick(k, now);
  }
  if (awaitingRejoin()) {
    // A lost UAV holds the barrier (nothing is flown for it) until it is back or its time is up;
    // one that rejoins gets the tick in flight again every beat until its telemetry is in.
    const std::optional<std::int64_t> rejoin_by = rejoinDeadline(now);
    if (failure_) return decision(RunDecision::Kind::kFail);
    bool rejoining = false;
    for (const UavRecord& u : uavs_)
      rejoining = rejoining || (u.rejoining && u.got[static_cast<std::size_t>(cur_step_)] == kNone);
    if (rejoining && now.steady_ns - retick_ns_ >= ns(config_.heartbeat_timeout_s / 6)) {
      retick_ns_ = now.steady_ns;
      last_tick_ns_ = now.steady_ns;
      return decision(RunDecision::Kind::kRetick, cur_step_);
    }
    if (rejoin_by) return wait(now, *rejoin_by);
  }
  const std::int64_t deadline_ns = tick_ns_ + ns(config_.step_timeout_s);
  if (now.steady_ns < deadline_ns) return wait(now, deadline_ns);
  std::vector<int> late;
  for (const UavRecord& u : uavs_)
    if (u.got[static_cast<std::size_t>(cur_step_)] == kNone) late.push_back(u.id);
  fail(fmt::format("no telemetry for step {} within {} s from UAV {}", cur_step_, config_.step_timeout_s,
                   joinIds(late)));
  failure_->lost_ids = late;
  return decision(RunDecision::Kind::kFail);
}

// A lost UAV's slot, held for its neighbours: its plan of every step until it is back. Also
// for a UAV silent for kHoldLagSteps, before it counts as lost (the heartbeat timeout): its
// neighbours would otherwise lose sight of it once its last plan expires. A UAV merely late
// then has both plans in flight; the newer stamp is used, its own plan continued.
std::optional<RunDecision> RunMonitor::heldPlanDue(double k_now) {
  if (k_now < 0) return std::nullopt;
  const std::int64_t k = std::min(static_cast<std::int64_t>(k_now), config_.steps - 1);
  for (std::size_t i = 0; i < uavs_.size(); ++i) {
    const UavRecord& u = uavs_[i];
    const bool silent = owes(u) && k - u.last_step > kHoldLagSteps;
    if (!(u.lost || u.rejoining || silent) || u.last_step < 0 || held_plan_step_[i] >= k) continue;
    if (!u.lost && !u.rejoining && !resume_wait_.empty() && resume_wait_[i] != kCaughtUp)
      continue;  // resumed: it flies, its history is on the way
    held_plan_step_[i] = k;
    const auto slot = std::find_if(held_slots_.rbegin(), held_slots_.rend(), [&](const HeldSlot& h) { return h.id == u.id; });
    if (slot != held_slots_.rend() && slot->back_at_step < 0)
      slot->to_step = k;
    else
      held_slots_.push_back({u.id, k, k, -1});
    RunDecision d = decision(RunDecision::Kind::kHeldPlan, k);
    d.uav = u.id;
    return d;
  }
  return std::nullopt;
}

void RunMonitor::heldSlotBack(const UavRecord& u, std::int64_t step) {
  const auto slot = std::find_if(held_slots_.rbegin(), held_slots_.rend(), [&](const HeldSlot& h) { return h.id == u.id; });
  // Late rows of the held steps (a reliable writer's history after a link fault) do not end it.
  if (slot == held_slots_.rend() || slot->back_at_step >= 0 || step <= slot->to_step) return;
  slot->back_at_step = step;
  notice(Notice::Level::kInfo,
         fmt::format("UAV {} is heard again at step {} (its slot was held for steps {} .. {})", u.id, step,
                     slot->from_step, slot->to_step));
}

RunDecision RunMonitor::realtime(Now now) {
  const double period_s = periodS();
  if (!start_system_ns_) {
    const double lead_s = std::max(1.0, kLeadPeriods * period_s);
    // Respawned (resume): step clock_back_steps_ is the one due after the lead.
    start_system_ns_ = now.system_ns + ns(lead_s) - ns(period_s * static_cast<double>(clock_back_steps_));
    notice(Notice::Level::kInfo, fmt::format("realtime x{}: step 0 in {:.2f} s, a step every {:.3f} s",
                                                    config_.time_scale, lead_s, period_s));
    RunDecision d = decision(RunDecision::Kind::kStartClock);
    d.start_system_ns = *start_system_ns_;
    return d;
  }
  if (std::none_of(uavs_.begin(), uavs_.end(), [&](const UavRecord& u) { return owes(u); })) {
    phase_ = Phase::kDone;
    return decision(RunDecision::Kind::kDone);
  }
  const auto steps = static_cast<double>(config_.steps);
  const double k_now = static_cast<double>(now.system_ns - *start_system_ns_) * 1e-9 / period_s;
  resumedRealtimeStart(k_now);
  // The reference a few steps ahead, the obstacle map updates half a period ahead.
  if (published_reference_ + 1 < config_.steps && static_cast<double>(published_reference_ + 1) <= k_now + 3)
    return decision(RunDecision::Kind::kReference, ++published_reference_);
  if (next_update_ < config_.obstacle_update_steps.size() &&
      now.system_ns >= *start_system_ns_ +
                           ns(period_s * (static_cast<double>(config_.obstacle_update_steps[next_update_]) - 0.5))) {
    RunDecision d = decision(RunDecision::Kind::kObstacles, config_.obstacle_update_steps[next_update_]);
    d.update = next_update_++;
    return d;
  }
  if (auto held = heldPlanDue(k_now)) return *held;
  // An agent whose telemetry lags the clock by more than the step timeout is lost.
  const double lag_steps = std::ceil(config_.step_timeout_s / period_s);
  rejoinDeadline(now);  // a lost UAV is not lagging: it has its own time to come back
  for (const UavRecord& u : uavs_) {
    if (u.lost || resumedSilence(u, now)) continue;
    if (u.rejoining) {
      if (now.steady_ns - u.back_ns > ns(config_.step_timeout_s))
        fail(fmt::format("UAV {} rejoined but sent no telemetry within {} s", u.id, config_.step_timeout_s), u.id);
      continue;
    }
    const double behind = std::min(k_now, steps) - static_cast<double>(u.last_step + 1);
    if (k_now > 0 && behind > lag_steps && owes(u))
      fail(fmt::format("lost UAV {}: no telemetry for {:.0f} steps ({} s) after step {}", u.id, behind,
                       config_.step_timeout_s, u.last_step),
           u.id);
  }
  if (failure_) return decision(RunDecision::Kind::kFail);
  if (k_now > steps + lag_steps) {
    std::vector<int> short_ids;
    for (const UavRecord& u : uavs_)
      if (owes(u)) short_ids.push_back(u.id);
    fail(fmt::format("the run ended with telemetry rows missing from UAV {}", joinIds(short_ids)));
    failure_->missing_ids = short_ids;
    return decision(RunDecision::Kind::kFail);
  }
  const double poll_ms = std::clamp(period_s * 250, 5.0, 100.0);
  return wait(now, now.steady_ns + static_cast<std::int64_t>(poll_ms) * 1'000'000);
}

}  // namespace skein::ground
