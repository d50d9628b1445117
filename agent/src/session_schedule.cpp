// AgentSession's answers: readiness, when a step may run (lockstep: its tick and inputs, or the
// plan timeout; realtime: its system time), what it is handed, and how a run ends.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skein/agent/session.hpp"

namespace skein::agent {

Decision AgentSession::wait(Now now, std::optional<std::int64_t> deadline_ns) const {
  Decision d = Decision::of(Decision::Kind::kWait);
  d.until_steady_ns = now.steady_ns + kPollNs;
  if (deadline_ns) d.until_steady_ns = std::min(d.until_steady_ns, *deadline_ns);
  return d;
}

// Before its first step: a live claimant of this UAV id in this run that has flown, or has the
// lower key, keeps the id (session.hpp).
std::optional<Decision> AgentSession::idTaken() {
  if (!have_mission_ || next_step_ > 0) return std::nullopt;
  const Claim* c = origins_.idTakenBy(mission_.run_id);
  if (!c) return std::nullopt;
  Decision d = Decision::of(Decision::Kind::kEnd);
  d.end = EndReason::kIdTaken;
  d.message = fmt::format("UAV id {} is already flown in mission '{}' (run id {}) by participant {} (pid {} on "
                          "{}){}: refusing to fly it twice",
                          my_id_, mission_.mission_id, mission_.run_id, c->from.text(), c->pid, c->host,
                          c->step >= 0 ? fmt::format(", at step {}", c->step) : std::string());
  setState(AgentState::kFailed, fmt::format("UAV id {} already flown by pid {} on {}", my_id_, c->pid, c->host));
  return d;
}

std::optional<Decision> AgentSession::endDecision() {
  if (fatal_) return fatal_;
  if (auto taken = idTaken()) {
    fatal_ = taken;
    return taken;
  }
  Decision d = Decision::of(Decision::Kind::kEnd);
  if (stop_signal_) {
    d.end = EndReason::kStopSignal;
    d.message = fmt::format("stopped by {} at step {}", *stop_signal_, next_step_);
    setState(AgentState::kFailed, d.message);
  } else if (stop_reason_) {
    // The stop that follows the last step is the normal end (flush, then DONE).
    if (allStepsRun()) return std::nullopt;
    d.end = EndReason::kStoppedByGround;
    d.message = fmt::format("the ground station stopped the run at step {}: {}", next_step_, *stop_reason_);
  } else if (ground_watch_.lost()) {
    d.end = EndReason::kGroundLost;
    d.message = fmt::format("lost the ground station ({}) at step {}", ground_watch_.lostWhy(), next_step_);
    setState(AgentState::kFailed, "ground station lost");
  } else {
    return std::nullopt;
  }
  fatal_ = d;  // the answer from now on
  return d;
}

Decision AgentSession::next(Now now) {
  advance(now);
  if (phase_ == Phase::kFinished) return Decision::of(Decision::Kind::kDone);
  if (phase_ == Phase::kFlushing) {
    // The ground station sends the stop tick once it holds every UAV's last telemetry, which
    // each UAV sent after using our last plans: then nothing we wrote is still needed.
    if (!mustEnd() && now.steady_ns < flush_deadline_ns_) return wait(now, flush_deadline_ns_);
    phase_ = Phase::kFinished;
    setState(AgentState::kDone);
    return Decision::of(Decision::Kind::kDone);
  }
  if (phase_ == Phase::kRunning && allStepsRun()) {
    phase_ = Phase::kFlushing;
    // A ground station lost after the last telemetry may be resumed within the hold window:
    // its stop is waited for that long (a lost one ends the wait, mustEnd()).
    flush_deadline_ns_ = now.steady_ns + std::max(kFlushWaitNs, timeoutNs(ground_watch_.holdS()));
    return Decision::of(Decision::Kind::kStepsDone);
  }
  if (auto end = endDecision()) {
    phase_ = Phase::kEnded;
    return *end;
  }
  switch (phase_) {
    case Phase::kWaitingMission:
      if (!have_mission_) return wait(now);
      phase_ = Phase::kPreparing;
      setState(AgentState::kPreparing);
      return Decision::of(Decision::Kind::kStartMission);
    case Phase::kPreparing:
      return readiness(now);
    case Phase::kWaitingStart:
      if (mission_.start_time_ns <= 0) return wait(now);
      // Ready only after step 0's time: the run began without this agent (a restarted one).
      late_start_ = now.system_ns > mission_.start_time_ns;
      phase_ = Phase::kRunning;
      setState(AgentState::kRunning);
      return Decision::of(Decision::Kind::kStartClock);
    case Phase::kRunning:
      if (auto r = resume(now)) return *r;
      return mission_.realtime ? realtimeStep(now) : lockstepStep(now);
    default:
      return wait(now);
  }
}

Decision AgentSession::readiness(Now now) {
  const int peers = mission_.relayed ? 0 : static_cast<int>(mission_.uav_ids.size()) - 1;
  const Matching& m = matching_;
  const bool map_held = have_obstacles_ && obstacle_revision_ >= mission_.obstacle_revision;
  bool ok = map_held && m.plan_readers >= peers && m.plan_writers >= peers && m.tick_writers >= 1 &&
             m.reference_writers >= 1 && m.telemetry_readers >= 1;
  // Direct plans: the other UAVs' statuses bind their ids before step 0 (onPeerStatus), so that
  // no outsider's plan can take an id first. Waited for at most plan_timeout_s once matched: a
  // lost agent sends none, and its id is then bound by the first plan after its tick.
  std::string unbound;
  if (ok && peers > 0 && origins_.self().known()) {
    for (int id : mission_.uav_ids)
      if (id != my_id_ && !plan_senders_.bound(id)) unbound += (unbound.empty() ? "" : ", ") + std::to_string(id);
    if (unbound.empty() || (statuses_wait_since_ns_ >= 0 &&
                            now.steady_ns - statuses_wait_since_ns_ >= timeoutNs(mission_.plan_timeout_s))) {
      unbound.clear();
    } else {
      if (statuses_wait_since_ns_ < 0) statuses_wait_since_ns_ = now.steady_ns;
      ok = false;
    }
  }
  if (ok) {
    phase_ = mission_.realtime ? Phase::kWaitingStart : Phase::kRunning;
    setState(AgentState::kReady);
    return Decision::of(Decision::Kind::kReady);
  }
  // Keep the ground station informed of the progress of matching (it names who is missing).
  std::string why;
  if (!map_held)
    why += fmt::format(" obstacle map revision {} (holds {})", mission_.obstacle_revision,
                       have_obstacles_ ? std::to_string(obstacle_revision_) : std::string("none"));
  if (m.tick_writers < 1) why += " tick writer";
  if (m.reference_writers < 1) why += " reference writer";
  if (m.telemetry_readers < 1) why += " telemetry reader";
  if (m.plan_writers < peers || m.plan_readers < peers) why += " plan endpoints";
  if (!unbound.empty()) why += " statuses of UAVs " + unbound;
  if (!why.empty()) why = "waiting for:" + why;
  if (m.plan_writers != last_plan_writers_ || m.plan_readers != last_plan_readers_ || why != last_waiting_for_) {
    last_plan_writers_ = m.plan_writers;
    last_plan_readers_ = m.plan_readers;
    last_waiting_for_ = why;
    setState(AgentState::kPreparing, why);
  }
  return wait(now);
}

bool AgentSession::obstaclesFor(std::int64_t k) const {
  const auto tick = ticks_.find(k);
  return tick != ticks_.end() && have_obstacles_ && obstacle_revision_ >= tick->second;
}

bool AgentSession::allPlansSeen(std::int64_t k) const {
  for (int id : mission_.uav_ids) {
    if (id == my_id_) continue;
    const auto it = seen_.find(id);
    if (it == seen_.end() || it->second < k - 1) return false;
  }
  return true;
}

// Everything step k needs is here: its tick, its obstacle revision, its reference, plans k-1.
bool AgentSession::stepReady(std::int64_t k) const {
  return obstaclesFor(k) && references_.count(k) > 0 && (k == 0 || allPlansSeen(k));
}

std::optional<std::int64_t> AgentSession::readyStep() const {
  if (phase_ != Phase::kRunning || mission_.realtime || allStepsRun() || !stepReady(next_step_))
    return std::nullopt;
  return next_step_;
}

bool AgentSession::relayedPlanMissing() const {
  return mission_.relayed && ticks_.count(next_step_) > 0 && !allPlansSeen(next_step_);
}

// Step k runs once its tick is here and its inputs are, or plan_timeout_s after the tick was
// first looked at, with what there is (counted, logged). Relayed plans all come with the tick:
// one missing then never comes, so it is not waited for.
Decision AgentSession::lockstepStep(Now now) {
  const std::int64_t k = next_step_;
  if (ticks_.count(k) == 0) return wait(now);
  const Decision step = Decision::of(Decision::Kind::kStep, k);
  if (stepReady(k)) return step;
  if (deadline_step_ != k) {
    deadline_step_ = k;
    deadline_ns_ = now.steady_ns + timeoutNs(mission_.plan_timeout_s);
  }
  const bool plans_awaited = !mission_.relayed && k > 0 && !allPlansSeen(k);
  const bool inputs_awaited = !obstaclesFor(k) || references_.count(k) == 0 || plans_awaited;
  if (inputs_awaited && now.steady_ns < deadline_ns_) return wait(now, deadline_ns_);
  return step;
}

// A restarted agent: it takes its UAV up at the step the run is at (AgentSession::onResume).
std::optional<Decision> AgentSession::resume(Now now) {
  if (!resume_from_ || resumed_) return std::nullopt;
  std::int64_t k = *resume_from_ + 1;
  if (mission_.realtime) {
    const double period_ns = mission_.dt_s / mission_.time_scale * 1e9;
    const double due = std::ceil(static_cast<double>(now.system_ns - mission_.start_time_ns) / period_ns);
    k = std::max<std::int64_t>(k, static_cast<std::int64_t>(due));
  }
  if (k >= mission_.steps) return std::nullopt;
  resumed_ = true;
  next_step_ = k;
  references_.erase(references_.begin(), references_.lower_bound(k));
  ticks_.erase(ticks_.begin(), ticks_.lower_bound(k));
  notice(Notice::Level::kInfo, fmt::format("rejoining the run at step {} from the ground station's last state of "
                                           "UAV {} (step {})",
                                           k, my_id_, *resume_from_));
  setState(AgentState::kRunning);
  return Decision::of(Decision::Kind::kResume, k);
}

bool AgentSession::underWayWithoutUs() {
  const bool late = late_start_ && !resumed_;
  if (late && !under_way_noticed_) {
    under_way_noticed_ = true;
    notice(Notice::Level::kInfo, fmt::format("the run is under way: waiting for the ground station's last state "
                                             "of UAV {} to rejoin it",
                                             my_id_));
  }
  return late;
}

Decision AgentSession::realtimeStep(Now now) {
  const std::int64_t k = next_step_;
  const double period_s = mission_.dt_s / mission_.time_scale;
  if (underWayWithoutUs()) return wait(now);
  const std::int64_t t_k = mission_.start_time_ns + timeoutNs(period_s * static_cast<double>(k));
  if (now.system_ns < t_k) return wait(now, now.steady_ns + (t_k - now.system_ns));
  return Decision::of(Decision::Kind::kStep, k);
}

void AgentSession::countMissingPlans(std::int64_t k) {
  std::string who;
  for (int id : mission_.uav_ids) {
    const auto it = seen_.find(id);
    if (id == my_id_ || (it != seen_.end() && it->second >= k - 1)) continue;
    ++counters_.missing_plans;
    who += (who.empty() ? "" : ", ") + std::to_string(id);
  }
  if (missing_logged_++ < 5)
    notice(Notice::Level::kWarn,
           fmt::format("step {}: no plan stamped {} from UAV {} {}: flying without it "
                       "(the run is no longer equivalent to skein-sim)",
                       k, k - 1, who,
                       mission_.relayed ? std::string("in the tick")
                                        : fmt::format("within {} s", mission_.plan_timeout_s)));
}

StepInputs AgentSession::beginStep(std::int64_t k, Now now) {
  if (mission_.realtime) {
    const double period_s = mission_.dt_s / mission_.time_scale;
    const std::int64_t t_k = mission_.start_time_ns + timeoutNs(period_s * static_cast<double>(k));
    if (static_cast<double>(now.system_ns - t_k) > period_s / 2 * 1e9) ++counters_.late_steps;
  } else {
    if (k == 0) setState(AgentState::kRunning);
    if (!obstaclesFor(k))
      notice(Notice::Level::kWarn,
             fmt::format("step {}: obstacle map revision {} not received in time, flying with revision {}", k,
                         ticks_.count(k) ? ticks_.at(k) : 0u, obstacle_revision_));
    if (k > 0 && !allPlansSeen(k)) countMissingPlans(k);
  }
  StepInputs in;
  // Plans stamped <= k-1, in a fixed order; the rest wait for a later step. The two buffers
  // swap, so both keep their capacity (no allocation per step).
  in.plans.reserve(pending_.size());
  later_plans_.clear();
  for (NeighbourPlan& p : pending_) (p.step <= k - 1 ? in.plans : later_plans_).push_back(std::move(p));
  pending_.swap(later_plans_);
  std::sort(in.plans.begin(), in.plans.end(), [](const NeighbourPlan& a, const NeighbourPlan& b) {
    return a.id != b.id ? a.id < b.id : a.step < b.step;
  });
  const auto ref = references_.find(k);
  if (ref != references_.end())
    in.reference = &ref->second;
  else
    ++counters_.local_references;
  in.obstacles = &obstacles_;
  return in;
}

void AgentSession::endStep(std::int64_t k) {
  next_step_ = k + 1;
  references_.erase(references_.begin(), references_.upper_bound(k));
  ticks_.erase(ticks_.begin(), ticks_.upper_bound(k));
}

}  // namespace skein::agent
