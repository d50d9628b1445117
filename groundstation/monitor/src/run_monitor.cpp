// RunMonitor's intake (run_monitor.hpp): statuses, liveliness, telemetry, child exits and
// signals into the per-UAV bookkeeping. The schedule (next) is in run_monitor_schedule.cpp.
#include "skein/monitor/run_monitor.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace skein::ground {

RunMonitor::RunMonitor(MonitorConfig config, std::uint64_t run_id, Now now)
    : config_(std::move(config)),
      run_id_(run_id),
      startup_deadline_ns_(now.steady_ns + ns(config_.timeout_s)),
      last_tick_ns_(now.steady_ns) {
  for (int id : config_.uav_ids) {
    UavRecord u;
    u.id = id;
    u.got.assign(static_cast<std::size_t>(config_.steps), 0);
    uavs_.push_back(std::move(u));
  }
  for (const UavRecord& u : uavs_) relay_.push_back({u.id, -1});
  held_plan_step_.assign(uavs_.size(), -1);
}

UavRecord* RunMonitor::find(int id) {
  for (UavRecord& u : uavs_)
    if (u.id == id) return &u;
  return nullptr;
}

std::vector<Notice> RunMonitor::takeNotices() { return notices_.take(); }

void RunMonitor::fail(const std::string& why, int lost_id) {
  if (failure_) return;  // the first problem is the reason; what follows is its consequence
  failure_ = RunFailure{why, false, {}, {}};
  if (lost_id >= 0) failure_->lost_ids.push_back(lost_id);
  notice(Notice::Level::kError, why);
}

void RunMonitor::invalid(int sender, const std::string& why, const char* kind) {
  invalid_.add(kind, sender, why, notices_);
}

// The first participant of this run to speak for a UAV holds it (GroundOrigins); before step 0
// a lower key takes it over, as the agents settle it among themselves.
bool RunMonitor::claim(UavRecord& u, const SenderKey& from, int pid, const std::string& host) {
  return origins_.claim(u.id, from, {pid, host}, {u.pid, u.host}, phase_ == Phase::kStartup, notices_);
}

bool RunMonitor::onStatus(const StatusSample& s, Now now) {
  UavRecord* u = find(s.id);
  if (!u) return false;                                   // not one of ours
  if (s.run_id != 0 && s.run_id != run_id_) return false;  // another run's agent
  if (!s.bad.empty()) {
    invalid(s.id, s.bad, "status");
    return false;
  }
  // Without a mission yet an agent claims nothing; once the id is held, only its holder speaks.
  if (s.run_id == 0 && !origins_.speaksFor(u->id, s.from)) return false;
  if (s.run_id == run_id_ && !claim(*u, s.from, s.pid, s.host)) return false;
  if (s.run_id == run_id_ && u->lost && s.state != AgentState::kFailed && s.state != AgentState::kDone) {
    u->pid = s.pid;
    u->host = s.host;
    rejoined(*u, now);
  }
  if (!u->appeared) notice(Notice::Level::kInfo, fmt::format("UAV {} appeared (pid {} on {})", u->id, s.pid, s.host));
  u->appeared = true;
  u->heard_ns = now.steady_ns;
  u->pid = s.pid;
  u->host = s.host;
  u->plan_writers = s.plan_writers;
  u->plan_readers = s.plan_readers;
  if (s.delivery_count > 0 && s.delivery_count >= u->delivery_count) {
    u->delivery_counts = s.delivery_counts;
    u->delivery_count = s.delivery_count;
    u->delivery_max_us = s.delivery_max_us;
  }
  if (s.run_id != run_id_) return false;
  u->state = s.state;
  u->reason = s.reason;
  if (u->state == AgentState::kFailed && owes(*u))
    fail(fmt::format("UAV {} failed at step {}: {}", u->id, s.step + 1, u->reason), u->id);
  return true;
}

void RunMonitor::onLivelinessLost(int id, const SenderKey& from, Now now) {
  UavRecord* u = find(id);
  if (!u || !origins_.speaksFor(id, from)) return;  // a refused claimant's loss changes nothing
  if (u->lost) return;                                // lost already (its silence)
  origins_.release(id);
  if (owes(*u))
    lose(*u,
         fmt::format("lost UAV {} (pid {} on {}): its DDS liveliness ended at step {}", u->id, u->pid, u->host,
                     u->last_step + 1),
         now);
}

void RunMonitor::lose(UavRecord& u, const std::string& why, Now now) {
  origins_.release(u.id);  // the way back in: a restarted agent binds the id again
  if (config_.rejoin_timeout_s <= 0 || phase_ != Phase::kSteps) {
    fail(why, u.id);
    return;
  }
  if (u.lost) return;
  const bool again = u.rejoining;  // lost before its first telemetry back: the same outage
  u.lost = true;
  u.rejoining = false;
  u.lost_ns = now.steady_ns;
  if (!again) u.silent_ns = u.heard_ns;
  if (!again) {
    outages_.push_back({u.id, u.last_step + 1, -1, 0, 0, why});
    if (u.last_step >= 0) hold_state_.push_back(u.id);
  }
  notice(Notice::Level::kWarn,
         fmt::format("{}: waiting up to {} s for it to rejoin", why, config_.rejoin_timeout_s));
}

void RunMonitor::rejoined(UavRecord& u, Now now) {
  u.lost = false;
  u.rejoining = true;
  u.heard_ns = now.steady_ns;
  u.back_ns = now.steady_ns;
  tick_ns_ = now.steady_ns;  // lockstep: the step timeout counts from its return
  retick_ns_ = 0;            // repeat the tick in flight at once
  notice(Notice::Level::kInfo,
         fmt::format("UAV {} rejoins (pid {} on {}, participant {})", u.id, u.pid, u.host, origins_.holder(u.id).text()));
}

// Its first telemetry after an outage: the outage ends; the steps it skipped have no row.
void RunMonitor::backWith(UavRecord& u, std::int64_t step, Now now) {
  u.rejoining = false;
  for (auto it = outages_.rbegin(); it != outages_.rend(); ++it) {
    if (it->id != u.id || it->rejoined_at_step >= 0) continue;
    for (std::int64_t k = it->lost_at_step; k < step; ++k) {
      char& got = u.got[static_cast<std::size_t>(k)];
      if (got == kNone) {
        got = kSkipped;
        ++u.skipped;
        ++it->steps_missing;
      }
    }
    it->rejoined_at_step = step;
    it->outage_s = static_cast<double>(now.steady_ns - u.silent_ns) * 1e-9;
    notice(Notice::Level::kInfo,
           fmt::format("UAV {} is back at step {} (lost at step {}, {} steps without it)", u.id, step,
                       it->lost_at_step, it->steps_missing));
    break;
  }
}

bool RunMonitor::awaitingRejoin() const {
  for (const UavRecord& u : uavs_)
    if (u.lost || u.rejoining) return true;
  return false;
}

std::optional<std::int64_t> RunMonitor::rejoinDeadline(Now now) {
  std::optional<std::int64_t> earliest;
  for (const UavRecord& u : uavs_) {
    if (!u.lost) continue;
    const std::int64_t deadline = u.lost_ns + ns(config_.rejoin_timeout_s);
    if (now.steady_ns >= deadline) {
      const Outage* o = nullptr;
      for (const Outage& x : outages_)
        if (x.id == u.id) o = &x;
      // Every UAV still away is named: a host cut off loses all of its UAVs at once.
      std::vector<int> also;
      for (const UavRecord& v : uavs_)
        if (v.lost && v.id != u.id) also.push_back(v.id);
      const bool first = !failure_;
      fail(fmt::format("UAV {} did not rejoin within {} s ({}){}", u.id, config_.rejoin_timeout_s,
                       o ? o->cause : std::string("lost"),
                       also.empty() ? std::string() : fmt::format("; not back either: UAV {}", fmt::join(also, ", "))),
           u.id);
      if (first) {
        failure_->lost_ids.insert(failure_->lost_ids.end(), also.begin(), also.end());
        std::sort(failure_->lost_ids.begin(), failure_->lost_ids.end());
      }
      continue;
    }
    earliest = std::min(earliest.value_or(deadline), deadline);
  }
  return earliest;
}

RunMonitor::TelemetryVerdict RunMonitor::onTelemetry(TelemetrySample s, Now now) {
  if (s.run_id != run_id_) return TelemetryVerdict::kIgnored;
  UavRecord* u = find(s.id);
  if (!u) {
    invalid(s.id, fmt::format("UAV {} is not in the mission", s.id));
    return TelemetryVerdict::kInvalid;
  }
  if (!s.bad.empty()) {
    invalid(s.id, s.bad);
    return TelemetryVerdict::kInvalid;
  }
  const std::int64_t k = s.record.step;
  if (k < 0 || k >= config_.steps) {
    invalid(s.id, fmt::format("step {} outside [0, {})", k, config_.steps));
    return TelemetryVerdict::kInvalid;
  }
  // The step in flight is the newest one an agent can have flown; a sample for a later step is
  // not any agent's (taking it would shadow the real one when it comes, or bind the UAV id to
  // its writer before the agent speaks).
  if (k > newestStampAllowed(now)) {
    origins_.reject(s.from, fmt::format("telemetry of UAV {}", s.id),
                 config_.realtime ? fmt::format("step {} is ahead of the realtime clock's step {}", k,
                                                newestStampAllowed(now) - 1)
                                  : fmt::format("step {} is ahead of the lockstep step {}", k, cur_step_),
                     notices_);
    return TelemetryVerdict::kInvalid;
  }
  if (!claim(*u, s.from, 0, {})) return TelemetryVerdict::kRefused;
  if (u->lost) rejoined(*u, now);  // its telemetry came before its status
  u->heard_ns = now.steady_ns;
  if (resumed_from_ && k < *resumed_from_) return resumedLogged(*u, k);
  char& got = u->got[static_cast<std::size_t>(k)];
  if (got != kNone) return TelemetryVerdict::kDuplicate;
  if (!resume_wait_.empty()) resumedFirst(*u, k, now);
  if (u->rejoining) backWith(*u, k, now);
  heldSlotBack(*u, k);
  got = kGot;
  ++u->received;
  u->last_step = std::max(u->last_step, k);
  if (config_.relayed && k == cur_step_) relay_[static_cast<std::size_t>(u - uavs_.data())].step = k;
  if (config_.relayed && k > cur_step_) early_plans_.insert({static_cast<std::size_t>(u - uavs_.data()), k});
  records_.push_back(std::move(s.record));
  while (complete_steps_ < config_.steps && stepComplete(complete_steps_)) ++complete_steps_;
  return TelemetryVerdict::kAccepted;
}

void RunMonitor::onChildExit(int id, int pid, const std::string& how, bool success, Now now) {
  UavRecord* u = find(id);
  if (!u) return;
  // A child of ours that flew a UAV since taken up by another agent (a restart) loses nothing.
  const bool taken_up = std::any_of(outages_.begin(), outages_.end(), [&](const Outage& o) { return o.id == id; }) &&
                        (u->lost || u->rejoining || pid != u->pid);
  if (taken_up) return;
  if (owes(*u))
    lose(*u, fmt::format("lost UAV {} (pid {}): the agent {} at step {}", id, pid, how, u->last_step + 1), now);
  else if (!success)
    notice(Notice::Level::kWarn, fmt::format("UAV {} (pid {}) {} after its last step", id, pid, how));
}

void RunMonitor::onStopSignal(const std::string& name) { fail(fmt::format("interrupted by {}", name)); }

// Lockstep: the tick out (resumed: the lost ground station may have ticked one step past its
// log). Realtime: the step due by the clock, plus one for the hosts' clocks; none before step 0's
// time is set.
std::int64_t RunMonitor::newestStampAllowed(Now now) const {
  if (!config_.realtime) return resumed_from_ ? std::max(cur_step_, *resumed_from_ + 1) : cur_step_;
  if (!start_system_ns_) return -1;
  return static_cast<std::int64_t>(
             std::floor(static_cast<double>(now.system_ns - *start_system_ns_) * 1e-9 / periodS())) + 1;
}

void RunMonitor::onOtherGround(const SenderKey& who, const std::string& mission_id, bool after_ours) {
  if (after_ours) {
    origins_.reject(who, "mission",
                     fmt::format("a mission of run {} ('{}') written after this ground station's", run_id_, mission_id),
                     notices_);
    return;
  }
  if (!origins_.newOtherGround(who)) return;
  if (phase_ != Phase::kStartup) {
    notice(Notice::Level::kWarn,
           fmt::format("another ground station (participant {}, mission '{}') claims run {}: this one already "
                       "flies it and keeps it",
                       who.text(), mission_id, run_id_));
    return;
  }
  if (failure_) return;  // failed already: that is the reason
  fail(fmt::format("run {} already has a ground station: mission '{}' (participant {}); refusing to run it "
                   "twice",
                   run_id_, mission_id, who.text()));
  failure_->refused = true;
}

void RunMonitor::advance(Now now) {
  // Silence counts from step 0 on (while everybody starts up, a loaded machine may be slow to
  // deliver; the start-up has its own timeout).
  if (phase_ == Phase::kStartup) return;
  for (UavRecord& u : uavs_)
    if (u.appeared && owes(u) && !u.lost && now.steady_ns - u.heard_ns > ns(config_.heartbeat_timeout_s))
      lose(u,
           fmt::format("lost UAV {} (pid {} on {}): not heard from for {} s, at step {}", u.id, u.pid, u.host,
                       config_.heartbeat_timeout_s, u.last_step + 1),
           now);
  rejoinDeadline(now);
}

bool RunMonitor::takeHeartbeat(Now now) {
  if (now.steady_ns - last_tick_ns_ <= ns(config_.heartbeat_timeout_s / 6)) return false;
  last_tick_ns_ = now.steady_ns;
  return true;
}

bool RunMonitor::finalStatusesIn() const {
  for (const UavRecord& u : uavs_) {
    const bool lost = failure_ && std::find(failure_->lost_ids.begin(), failure_->lost_ids.end(), u.id) !=
                                      failure_->lost_ids.end();
    if (u.appeared && u.state != AgentState::kDone && u.state != AgentState::kFailed && !lost && !u.lost) return false;
  }
  return true;
}

std::vector<StepRecord> RunMonitor::takeRecords() {
  std::map<int, std::size_t> index;
  for (std::size_t i = 0; i < uavs_.size(); ++i) index[uavs_[i].id] = i;
  std::sort(records_.begin(), records_.end(), [&](const StepRecord& a, const StepRecord& b) {
    return a.step != b.step ? a.step < b.step : index[a.id] < index[b.id];
  });
  std::vector<StepRecord> out;
  out.swap(records_);
  return out;
}

}  // namespace skein::ground
