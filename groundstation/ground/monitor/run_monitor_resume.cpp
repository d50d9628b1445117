// RunMonitor resumed (run_monitor.hpp, resume()): a ground station restarted with --resume takes
// the run up from the steps in log.csv, with the agents that kept flying.
#include <fmt/format.h>

#include <algorithm>

#include "skein/ground/run_monitor.hpp"

namespace skein::ground {

void RunMonitor::resume(std::int64_t steps_logged) {
  const std::int64_t logged = std::clamp<std::int64_t>(steps_logged, 0, config_.steps);
  resumed_from_ = logged;
  for (UavRecord& u : uavs_) {
    std::fill(u.got.begin(), u.got.begin() + logged, 1);
    u.received = logged;
    u.last_step = logged - 1;
  }
  complete_steps_ = logged;
  cur_step_ = logged - 1;  // complete: the schedule's next tick is that of step `logged`
  for (std::int64_t k : config_.obstacle_update_steps)
    if (k < logged) ++next_update_;  // published before the lost ground station's ticks
}

// A step of log.csv: its row is there already. Relayed, the log's last step's plan is the one
// the first tick carries.
RunMonitor::TelemetryVerdict RunMonitor::resumedLogged(UavRecord& u, std::int64_t k) {
  if (config_.relayed && k == cur_step_) relay_[static_cast<std::size_t>(&u - uavs_.data())].step = k;
  return TelemetryVerdict::kDuplicate;
}

bool RunMonitor::relayPlansIn(std::int64_t k) const {
  if (!config_.relayed || k == 0) return true;
  return std::all_of(relay_.begin(), relay_.end(), [&](const RelayedPlan& p) { return p.step == k - 1; });
}

// Tick k is going out: whether its step was flown already (on the lost one's tick), and the
// plans of step k taken ahead of it (the telemetry history) become the relayed ones of step k.
void RunMonitor::resumedTick(std::int64_t k) {
  if (!resumed_at_ && !stepComplete(k)) resumed_at_ = k;
  for (auto it = early_plans_.begin(); it != early_plans_.end();) {
    if (it->second == k) relay_[it->first].step = k;
    it = it->second <= k ? early_plans_.erase(it) : std::next(it);
  }
}

// The plans of step k - 1 for the first tick after a resume come with the agents' telemetry
// history; a UAV whose sample never comes fails the run after the step timeout.
RunDecision RunMonitor::awaitRelayPlans(std::int64_t k, Now now) {
  const std::int64_t deadline_ns = tick_ns_ + ns(config_.step_timeout_s);
  if (now.steady_ns < deadline_ns) return wait(now, deadline_ns);
  std::vector<int> late;
  for (const RelayedPlan& p : relay_)
    if (p.step != k - 1) late.push_back(p.id);
  std::string ids;
  for (int id : late) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
  fail(fmt::format("no telemetry for step {} within {} s from UAV {}", k - 1, config_.step_timeout_s, ids));
  failure_->lost_ids = late;
  RunDecision d;
  d.kind = RunDecision::Kind::kFail;
  return d;
}

}  // namespace skein::ground
