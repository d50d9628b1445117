// AgentSession's inputs: which samples count, which are stale or invalid, and the timers that
// decide when the ground station is lost. The schedule (next()) is in session_schedule.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <tuple>

#include "skein/agent/session.hpp"

namespace skein::agent {

AgentSession::AgentSession(int my_id, std::optional<std::uint64_t> run_id) : my_id_(my_id), wanted_run_(run_id) {}

void AgentSession::notice(Notice::Level level, std::string text) { notices_.add(level, std::move(text)); }

std::vector<Notice> AgentSession::takeNotices() { return notices_.take(); }

SessionCounters AgentSession::counters() const {
  SessionCounters c = counters_;
  c.invalid_samples = invalid_.total();
  c.refused_plans = plan_senders_.refused();
  c.rejected_samples = origins_.rejected().total();
  return c;
}

void AgentSession::invalid(const std::string& topic, int sender, const std::string& why) {
  invalid_.add(topic, sender, why, notices_);
}

bool AgentSession::onMission(const SessionConfig& mission, Now now, const SenderKey& from) {
  if (have_mission_ || fatal_) return false;
  if (!origins_.missionFrom(from, notices_)) return false;
  if (wanted_run_ && mission.run_id != *wanted_run_) {
    if (ignored_missions_.insert(mission.run_id).second)
      notice(Notice::Level::kInfo, fmt::format("ignoring mission '{}' (run id {}): this agent was started for run {}",
                                               mission.mission_id, mission.run_id, *wanted_run_));
    return false;
  }
  if (std::find(mission.uav_ids.begin(), mission.uav_ids.end(), my_id_) == mission.uav_ids.end()) {
    std::string roster;
    for (int id : mission.uav_ids) roster += (roster.empty() ? "" : ", ") + std::to_string(id);
    const std::string why =
        fmt::format("UAV id {} is not in mission '{}' (its UAV ids: {})", my_id_, mission.mission_id, roster);
    setState(AgentState::kFailed, why);
    Decision d = Decision::of(Decision::Kind::kEnd);
    d.end = EndReason::kNotInMission;
    d.message = why;
    fatal_ = d;
    return false;
  }
  mission_ = mission;
  have_mission_ = true;
  origins_.bindGround(from);
  if (!mission.refusal.empty()) {
    setState(AgentState::kFailed, mission.refusal);
    Decision d = Decision::of(Decision::Kind::kEnd);
    d.end = EndReason::kMissionRefused;
    d.message = mission.refusal;
    fatal_ = d;
    return false;
  }
  ground_watch_.start(mission.heartbeat_timeout_s, mission.realtime, now);
  return true;
}

void AgentSession::onMissionAgain(std::uint64_t run_id, const std::string& mission_id,
                                  std::int64_t start_time_ns, const SenderKey& from, Now now) {
  if (!have_mission_) return;
  if (run_id == mission_.run_id) {
    if (!fromGround(from, "mission", now)) return;
    if (mission_.start_time_ns == 0 && start_time_ns > 0) mission_.start_time_ns = start_time_ns;
  } else if (ignored_missions_.insert(run_id).second) {
    notice(Notice::Level::kWarn,
           fmt::format("ignoring mission '{}': already flying mission '{}'", mission_id, mission_.mission_id));
  }
}

void AgentSession::onObstacleMap(std::uint64_t run_id, std::uint32_t revision, std::vector<Obstacle> obstacles,
                                 const std::string& bad, const SenderKey& from, Now now) {
  if (!ofThisRun(run_id) || !fromGround(from, "obstacle map", now)) return;
  if (!bad.empty()) {
    invalid("obstacles", -1, bad);
    return;
  }
  // The newest valid revision wins.
  if (have_obstacles_ && revision <= obstacle_revision_) return;
  if (have_obstacles_)
    notice(Notice::Level::kInfo, fmt::format("obstacle map revision {}: {} obstacles (from step {})", revision,
                                             obstacles.size(), next_step_));
  obstacles_ = std::move(obstacles);
  obstacle_revision_ = revision;
  have_obstacles_ = true;
}

void AgentSession::onReference(std::uint64_t run_id, std::int64_t step, std::vector<ReferencePoint> window,
                               const std::string& bad, const SenderKey& from, Now now) {
  if (!takesStep(run_id, step) || !fromGround(from, "reference", now)) return;
  if (!bad.empty()) {
    invalid("reference", -1, bad);
    return;
  }
  references_.emplace(step, std::move(window));  // never replaces the tick's
}

bool AgentSession::onTick(TickSample t, Now now) {
  if (!ofThisRun(t.run_id) || !fromGround(t.from, t.stop ? "stop tick" : "tick", now)) return false;
  // Every tick is a sign of life (step -1: only that); its silence counts from READY on.
  ground_watch_.onTick(now, state_ == AgentState::kRunning || state_ == AgentState::kReady, next_step_, notices_);
  if (t.stop) {
    if (!stop_reason_) stop_reason_ = t.stop_reason;
    return false;
  }
  if (t.step < next_step_ || ticks_.count(t.step) > 0) return false;
  ticks_[t.step] = t.obstacle_revision;
  newest_tick_ = std::max(newest_tick_, t.step);
  takeDeferredPlans(now);
  if (t.has_reference) {  // lockstep: the step's reference rides on its tick
    if (t.bad_reference.empty())
      references_[t.step] = std::move(t.reference);
    else
      invalid("tick", -1, t.bad_reference);
  }
  return true;
}

bool AgentSession::onResume(std::uint64_t run_id, std::int64_t last_step, const SenderKey& from, Now now) {
  if (!ofThisRun(run_id) || resumed_ || next_step_ > 0 || last_step < 0 || last_step + 1 >= mission_.steps)
    return false;
  if (!fromGround(from, "held state", now)) return false;
  resume_from_ = last_step;
  return true;
}

std::string AgentSession::planFault(int sender, const NeighbourPlan& plan, const std::string& bad) const {
  if (std::find(mission_.uav_ids.begin(), mission_.uav_ids.end(), sender) == mission_.uav_ids.end())
    return fmt::format("UAV {} is not in the mission", sender);
  if (!bad.empty()) return bad;
  if (plan.step >= mission_.steps) return fmt::format("step {} beyond the mission's {} steps", plan.step, mission_.steps);
  return {};
}

AgentSession::PlanVerdict AgentSession::onPlan(std::uint64_t run_id, int sender, const NeighbourPlan& plan,
                                               const std::string& bad, const SenderKey& from, bool held,
                                               Now now) {
  // Another run's, or our own (through our own reader or a tick).
  if (!takesPlan(run_id, sender)) return PlanVerdict::kIgnored;
  if (const std::string why = planFault(sender, plan, bad); !why.empty()) {
    invalid("plan", sender, why);
    return PlanVerdict::kInvalid;
  }
  if (!from.known()) return accept(sender, plan);  // relayed: the ground station checked it
  // A held plan is the ground station's to write and binds no id; any other is bounded by the
  // step in flight, and its sender must hold the id (PlanSenders).
  if (held) return fromGround(from, "held plan", now) ? accept(sender, plan) : PlanVerdict::kRefused;
  if (!stampInBounds(plan, from, now)) return PlanVerdict::kRefused;
  const bool early = !mission_.realtime && plan.step > newest_tick_;  // a plan binds only once ticked
  const double stale_steps =
      mission_.heartbeat_timeout_s * (mission_.realtime ? mission_.time_scale : 1) / mission_.dt_s;
  switch (plan_senders_.admit(sender, plan, from, early, stale_steps, origins_, notices_)) {
    case PlanAdmission::kDeferred: return PlanVerdict::kDeferred;
    case PlanAdmission::kRefused: return PlanVerdict::kRefused;
    case PlanAdmission::kAccepted: break;
  }
  return accept(sender, plan);
}

AgentSession::PlanVerdict AgentSession::accept(int sender, const NeighbourPlan& plan) {
  auto [it, inserted] = seen_.emplace(sender, plan.step);
  if (!inserted) it->second = std::max(it->second, plan.step);
  pending_.push_back(plan);
  return PlanVerdict::kAccepted;
}

void AgentSession::takeDeferredPlans(Now now) {
  plan_senders_.takeDue(newest_tick_, origins_, notices_, [&](int id, const SenderKey& from, const NeighbourPlan& p) {
    onPlan(mission_.run_id, id, p, "", from, false, now);
  });
}

void AgentSession::onPlanWriterGone(const SenderKey& from) {
  if (!have_mission_ || !from.known()) return;
  for (int id : plan_senders_.heldBy(from))
    releasePlanSender(id, fmt::format("UAV {}'s plan writer (participant {}) is gone", id, from.text()));
}

void AgentSession::onUavReleased(std::uint64_t run_id, int id, const SenderKey& from, Now now) {
  if (!ofThisRun(run_id) || id == my_id_ || !plan_senders_.bound(id)) return;
  if (!fromGround(from, "held state", now)) return;  // only the run's ground station frees an id
  releasePlanSender(id, fmt::format("the ground station released UAV {} (its held state came)", id));
}

void AgentSession::releasePlanSender(int id, const std::string& why) {
  plan_senders_.release(id, why, notices_, [&](int uav, const SenderKey& from, const NeighbourPlan& p) {
    onPlan(mission_.run_id, uav, p, "", from);
  });
}

void AgentSession::onPeerStatus(int id, const Claim& c) {
  if (!have_mission_ || c.run_id != mission_.run_id || id == my_id_ || !c.from.known() || next_step_ > 0) return;
  if (c.state == AgentState::kFailed || c.state == AgentState::kDone) return;
  if (std::find(mission_.uav_ids.begin(), mission_.uav_ids.end(), id) == mission_.uav_ids.end()) return;
  plan_senders_.bindByStatus(id, c.from);
}

void AgentSession::onGroundLiveliness(int alive_count, Now now) { ground_watch_.onLiveliness(alive_count, now); }

void AgentSession::onStopSignal(const std::string& name) {
  if (!stop_signal_) stop_signal_ = name;
}

void AgentSession::advance(Now now) {
  if (have_mission_) ground_watch_.advance(now, next_step_, notices_);
}

bool AgentSession::mustEnd() const {
  return fatal_.has_value() || stop_signal_.has_value() || stop_reason_.has_value() || ground_watch_.lost();
}

void AgentSession::setState(AgentState s, const std::string& reason) {
  state_ = s;
  state_reason_ = reason;
  status_pending_ = true;
}

std::optional<StatusUpdate> AgentSession::takeStatus(Now now) {
  const double beat_s = have_mission_ ? mission_.heartbeat_timeout_s / 6 : kBeatBeforeMissionS;
  if (!status_pending_ && now.steady_ns - status_sent_ns_ <= timeoutNs(beat_s)) return std::nullopt;
  status_pending_ = false;
  status_sent_ns_ = now.steady_ns;
  return StatusUpdate{state_, state_reason_};
}

}  // namespace skein::agent
