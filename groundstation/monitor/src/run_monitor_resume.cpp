// RunMonitor resumed (run_monitor.hpp, resume()): a ground station restarted with --resume takes
// the run up from the steps in log.csv, with the agents that kept flying.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skein/monitor/run_monitor.hpp"

namespace skein::ground {

void RunMonitor::resume(std::int64_t steps_logged, std::optional<std::int64_t> start_system_ns, bool respawned) {
  const std::int64_t logged = std::clamp<std::int64_t>(steps_logged, 0, config_.steps);
  resumed_from_ = logged;
  if (config_.realtime) {
    if (!respawned) start_system_ns_ = start_system_ns;
    resume_wait_.assign(uavs_.size(), kNothingYet);
  }
  if (respawned && logged > 0) {
    clock_back_steps_ = logged;
    for (std::size_t i = 0; i < uavs_.size(); ++i) {
      hold_state_.push_back(uavs_[i].id);
      if (config_.relayed) relay_[i].step = logged - 1;
    }
  }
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

// Realtime: u's first telemetry since the resume is of step k; what it flew from the log's end
// to k - 1 is gone from its writer's history (it sends oldest first): those rows never come.
// Then, until its history has caught up with the clock, its slot is not held (it flies).
void RunMonitor::resumedFirst(UavRecord& u, std::int64_t k, Now now) {
  char& waiting = resume_wait_[static_cast<std::size_t>(&u - uavs_.data())];
  if (waiting == kCaughtUp) return;
  const bool first_since_resume = waiting == kNothingYet;
  waiting = k + kHoldLagSteps >= newestStampAllowed(now) - 1 ? kCaughtUp : kCatchingUp;
  if (!first_since_resume) return;
  std::int64_t first = -1;
  for (std::int64_t s = *resumed_from_; s < k; ++s) {
    char& got = u.got[static_cast<std::size_t>(s)];
    if (got != kNone) continue;
    got = kSkipped;
    ++u.skipped;
    if (first < 0) first = s;
  }
  if (first < 0) return;
  ground_gaps_.push_back({u.id, first, k - 1});
  notice(Notice::Level::kWarn,
         fmt::format("UAV {}: its telemetry of steps {}..{} was flown while no ground station listened and is gone "
                     "from its history: no rows ({} steps)",
                     u.id, first, k - 1, k - first));
}

void RunMonitor::resumedRealtimeStart(double k_now) {
  if (resumed_at_ || !resumed_from_) return;
  const auto due = static_cast<std::int64_t>(std::ceil(std::max(k_now, 0.0)));
  resumed_at_ = std::clamp(due, *resumed_from_, config_.steps);
  // Past steps' references are of no use: the agents flew them with their own.
  published_reference_ = std::max(published_reference_, *resumed_at_ - 1);
  notice(Notice::Level::kInfo, fmt::format("resumed at step {} of the realtime clock ({} steps after "
                                                  "log.csv's end)",
                                                  *resumed_at_, *resumed_at_ - *resumed_from_));
}

bool RunMonitor::resumedSilence(const UavRecord& u, Now now) {
  if (resume_wait_.empty() || resume_wait_[static_cast<std::size_t>(&u - uavs_.data())] != kNothingYet)
    return false;
  if (now.steady_ns - tick_ns_ > ns(config_.step_timeout_s) && owes(u))
    fail(fmt::format("UAV {} sent no telemetry within {} s of the resume", u.id, config_.step_timeout_s), u.id);
  return true;
}

std::int64_t RunMonitor::rowsRecovered() const {
  if (!resumed_from_ || !resumed_at_) return 0;
  std::int64_t n = 0;
  for (const UavRecord& u : uavs_)
    for (std::int64_t k = *resumed_from_; k < *resumed_at_; ++k) n += u.got[static_cast<std::size_t>(k)] == kGot;
  return n;
}

}  // namespace skein::ground
