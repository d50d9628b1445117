// RunMonitor's schedule (run_monitor.hpp): what the ground station does next, from the
// bookkeeping and the time passed in: the start-up, the lockstep barrier, the realtime clock.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skein/ground/run_monitor.hpp"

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

bool readyState(UavState s) { return s == UavState::kReady || s == UavState::kRunning; }

}  // namespace

RunDecision RunMonitor::next(Now now) {
  advance(now);
  if (failure_) return decision(RunDecision::Kind::kFail);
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
    not_ready += fmt::format("{}UAV {} {}{}", not_ready.empty() ? "" : "; ", u.id, uavStateName(u.state),
                             detail.empty() ? std::string() : " (" + detail + ")");
  }
  return not_ready;
}

bool RunMonitor::stepComplete(std::int64_t k) const {
  const std::size_t ks = static_cast<std::size_t>(k);
  for (const UavRecord& u : uavs_)
    if (!u.got[ks]) return false;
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
  const std::int64_t deadline_ns = tick_ns_ + ns(config_.step_timeout_s);
  if (now.steady_ns < deadline_ns) return wait(now, deadline_ns);
  std::vector<int> late;
  for (const UavRecord& u : uavs_)
    if (!u.got[static_cast<std::size_t>(cur_step_)]) late.push_back(u.id);
  fail(fmt::format("no telemetry for step {} within {} s from UAV {}", cur_step_, config_.step_timeout_s,
                   joinIds(late)));
  failure_->lost_ids = late;
  return decision(RunDecision::Kind::kFail);
}

RunDecision RunMonitor::realtime(Now now) {
  const double period_s = periodS();
  if (!start_system_ns_) {
    const double lead_s = std::max(1.0, kLeadPeriods * period_s);
    start_system_ns_ = now.system_ns + ns(lead_s);
    notice(MonitorNotice::Level::kInfo, fmt::format("realtime x{}: step 0 in {:.2f} s, a step every {:.3f} s",
                                                    config_.time_scale, lead_s, period_s));
    RunDecision d = decision(RunDecision::Kind::kStartClock);
    d.start_system_ns = *start_system_ns_;
    return d;
  }
  const std::size_t expected = uavs_.size() * static_cast<std::size_t>(config_.steps);
  if (records_.size() == expected) {
    phase_ = Phase::kDone;
    return decision(RunDecision::Kind::kDone);
  }
  const auto steps = static_cast<double>(config_.steps);
  const double k_now = static_cast<double>(now.system_ns - *start_system_ns_) * 1e-9 / period_s;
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
  // An agent whose telemetry lags the clock by more than the step timeout is lost.
  const double lag_steps = std::ceil(config_.step_timeout_s / period_s);
  for (const UavRecord& u : uavs_) {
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
