// skein-agent's DDS adapter (agent.hpp): the samples it reads, converted into the session, and
// the step it runs: plans to the controller, then telemetry, plan and status out.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>

#include "agent.hpp"
#include "skein/dds/profiles.hpp"

namespace skein::agent {

using namespace skein::dds;

namespace {

SessionConfig sessionConfig(const MissionInfo& m) {
  SessionConfig c;
  c.run_id = m.run.run_id;
  c.mission_id = m.run.mission_id;
  for (const UavSpec& u : m.uavs) c.uav_ids.push_back(u.id);
  c.steps = m.steps;
  c.dt_s = m.controller.dt_s;
  c.realtime = m.run.realtime;
  c.time_scale = m.run.time_scale;
  c.start_time_ns = m.run.start_time_ns;
  c.relayed = m.run.plan_exchange == PlanExchange::kRelayed;
  c.plan_timeout_s = m.run.plan_timeout_s;
  c.heartbeat_timeout_s = m.run.heartbeat_timeout_s;
  c.obstacle_revision = m.run.obstacle_revision;
  return c;
}

}  // namespace

void Agent::pump() {
  const Now t = now();
  if (const int sig = signals_.stopSignal()) session_.onStopSignal(sig == SIGINT ? "SIGINT" : "SIGTERM");
  for (auto& item : mission_in_.drain()) handleMission(item.sample, senderOf(item.publication), t);
  takeClaims();
  takeObstacleMaps(t);
  takeHeldState(t);
  if (session_.hasMission()) {
    for (auto& item : tick_in_.drain()) handleTick(item, t);
    for (auto& item : reference_in_.drain()) {
      if (!session_.takesStep(item.sample.run_id(), item.sample.step())) continue;  // past or foreign: not converted
      std::vector<ReferencePoint> window;
      const std::string bad = fromReferenceWindow(item.sample, mission_.controller.horizon, window);
      session_.onReference(item.sample.run_id(), item.sample.step(), std::move(window), bad,
                           senderOf(item.publication), t);
    }
    if (plan_reader_)
      for (auto& item : plan_in_.drain()) {
        // A writer of another UAV's partition: refused before anything else (counted, logged once).
        const std::string speaker = dds_->speakerMismatch(item.publication, item.sample.id());
        if (!speaker.empty())
          session_.invalid("plan", item.sample.id(), speaker);
        else
          handlePlan(item.sample, item.source_ns, item.reception_ns, senderOf(item.publication), t);
      }
  }
  // A neighbour's plan writer gone (lease 2 s, deploy/qos/endpoints.xml): its UAV id is free.
  for (const LivelinessEvent& e : plan_in_.drainLiveliness())
    if (e.alive_change < 0) session_.onPlanWriterGone(senderOf(e.publication));
  for (const LivelinessEvent& e : tick_in_.drainLiveliness()) session_.onGroundLiveliness(e.alive_count, t);
  if (session_.awaitsPeers()) session_.setMatching(matching());
  session_.advance(t);
  logNotices();
  publishDueStatus();
}

std::string Agent::delayRefusal(const dds::MissionInfo& info) const {
  // One communication model per run: the ground station's, carried in the mission. An agent
  // whose --qos file models another refuses to fly (the results would be labelled with the
  // ground station's profile while the plans aged by this one's).
  if (opt_.qos_file.empty()) return {};  // no --qos: the mission's model
  DelayModelParams mine = delayModelFromQosFile(opt_.qos_file);
  const DelayModelParams& g = info.run.delay;
  if (info.run.delay_seed_override) mine.seed = g.seed;
  if (mine == g) return {};
  return fmt::format("--qos {} ({}) is not the mission's {} ({})", profileName(opt_.qos_file),
                     describeDelayModel(mine),
                     info.run.qos_profile.empty() ? "scenario delay" : info.run.qos_profile,
                     describeDelayModel(g));
}

void Agent::handleMission(const msg::Mission& m, const SenderKey& from, Now now) {
  if (session_.hasMission()) {
    session_.onMissionAgain(m.run_id(), m.mission_id().to_string(), m.start_time_ns(), from, now);
    return;
  }
  MissionInfo info;
  const std::string bad = fromMission(m, info);
  if (!bad.empty()) {
    session_.invalid("mission", -1, bad);
    return;
  }
  SessionConfig config = sessionConfig(info);
  config.refusal = delayRefusal(info);
  if (!session_.onMission(config, now, from)) return;
  mission_ = std::move(info);
  me_ = mission_.find(opt_.id);
}

namespace {
Claim claimOf(const msg::AgentStatus& m, const dds::fdds::InstanceHandle_t& publication) {
  Claim c;
  c.from = senderOf(publication);
  c.run_id = m.run_id();
  c.state = agentStateOf(m.state());
  c.step = m.step();
  c.pid = m.pid();
  c.host = m.host().to_string();
  return c;
}
}  // namespace

void Agent::takeClaims() {
  if (!session_.watchesClaims()) {  // flying: the ground station refuses a latecomer
    for (dds::Inbox<msg::AgentStatus>* in : {&claims_in_, &peer_status_in_}) {
      in->mute();
      in->drain();
      in->drainLiveliness();
    }
    return;
  }
  for (auto& item : claims_in_.drain()) {
    const msg::AgentStatus& m = item.sample;
    std::string speaker = dds_->speakerMismatch(item.publication, m.id());
    if (speaker.empty() && m.id() != opt_.id) speaker = "a claim of UAV " + std::to_string(m.id()) + " on UAV " +
                                                        std::to_string(opt_.id) + "'s claim topic";
    if (!speaker.empty()) {
      session_.invalid("status", m.id(), speaker);
      continue;
    }
    session_.onClaim(claimOf(m, item.publication));
  }
  for (const LivelinessEvent& e : claims_in_.drainLiveliness())
    if (e.alive_change < 0) session_.onClaimGone(senderOf(e.publication));
  for (auto& item : peer_status_in_.drain()) {
    const msg::AgentStatus& m = item.sample;
    if (const std::string speaker = dds_->speakerMismatch(item.publication, m.id()); !speaker.empty()) {
      session_.invalid("status", m.id(), speaker);
      continue;
    }
    if (m.id() != opt_.id) session_.onPeerStatus(m.id(), claimOf(m, item.publication));  // whose plans count
  }
  peer_status_in_.drainLiveliness();
}

void Agent::takeHeldState(Now t) {
  for (auto& item : held_state_in_.drain()) {
    const msg::UavTelemetry& m = item.sample;
    if (m.id() != opt_.id) {  // a neighbour lost: its id is free for its restarted agent's plans
      session_.onUavReleased(m.run_id(), m.id(), senderOf(item.publication), t);
      continue;
    }
    if (!session_.ofThisRun(m.run_id()) || session_.nextStep() > 0) continue;
    StepRecord record;
    AgentCounters ignored;
    msg::UavPlan plan;
    NeighbourPlan held_plan;
    std::string bad = fromTelemetry(m, mission_.steps, record, ignored);
    if (bad.empty()) bad = planOfTelemetry(m, mission_.controller.planLength(), 0, plan);
    if (bad.empty()) bad = fromPlan(plan, mission_.controller.planLength(), held_plan);
    if (!bad.empty()) {
      session_.invalid("held state", m.id(), bad);
      continue;
    }
    if (!session_.onResume(m.run_id(), record.step, senderOf(item.publication), t)) continue;
    held_state_ = record;
    held_plan_ = held_plan;
  }
}

// Obstacle maps: each sample on its own (a bad one must not hide a good one). Their reader is
// created with the mission, in the run's partition: none comes before it.
void Agent::takeObstacleMaps(Now now) {
  for (auto& item : obstacles_in_.drain()) {
    const msg::ObstacleMap& map = item.sample;
    if (!session_.ofThisRun(map.run_id())) continue;  // another run's: not converted
    std::vector<Obstacle> obstacles;
    const std::string bad = fromObstacleMap(map, obstacles);
    session_.onObstacleMap(map.run_id(), map.revision(), std::move(obstacles), bad, senderOf(item.publication), now);
  }
}

void Agent::handleTick(const Inbox<msg::StepTick>::Item& item, Now now) {
  const msg::StepTick& m = item.sample;
  TickSample tick;
  tick.from = senderOf(item.publication);
  tick.run_id = m.run_id();
  tick.step = m.step();
  tick.stop = m.stop();
  tick.stop_reason = m.reason().to_string();
  tick.obstacle_revision = m.obstacle_revision();
  // Lockstep: the step's reference rides on its tick (converted only for a step still to come).
  if (!m.stop() && !m.reference().empty() && session_.takesStep(m.run_id(), m.step())) {
    msg::ReferenceWindow w;
    w.run_id(m.run_id());
    w.step(m.step());
    w.points(m.reference());
    tick.has_reference = true;
    tick.bad_reference = fromReferenceWindow(w, mission_.controller.horizon, tick.reference);
  }
  if (!session_.onTick(std::move(tick), now)) return;
  tick_arrivals_[m.step()] = {item.source_ns, item.reception_ns, item.queued_ns, systemNowNs()};
  // Relayed: every UAV's plan of step k-1, from the moment its UAV sent its telemetry.
  for (const msg::UavPlan& p : m.plans()) handlePlan(p, p.sent_ns(), item.reception_ns, {}, now);
}

void Agent::handlePlan(const msg::UavPlan& m, std::int64_t source_ns, std::int64_t reception_ns,
                       const SenderKey& from, Now now) {
  // Another run's or our own (every relayed tick carries it): dropped before it is converted.
  if (!session_.takesPlan(m.run_id(), m.id())) return;
  NeighbourPlan plan;
  const std::string bad = fromPlan(m, mission_.controller.planLength(), plan);
  const auto verdict = session_.onPlan(m.run_id(), m.id(), plan, bad, from, m.held(), now);
  if (verdict == AgentSession::PlanVerdict::kIgnored || verdict == AgentSession::PlanVerdict::kRefused ||
      verdict == AgentSession::PlanVerdict::kDeferred)
    return;
  // Both stamps are this host's system clock (writer and reader on one machine).
  if (source_ns > 0 && reception_ns >= source_ns)
    delivery_.add(static_cast<double>(reception_ns - source_ns) * 1e-3);
}

Matching Agent::matching() const {
  Matching m;
  m.plan_writers = plan_in_.remoteWriters(plan_reader_);
  m.plan_readers = plan_listener_.remoteReaders(plan_writer_);
  m.tick_writers = tick_in_.remoteWriters(tick_reader_);
  m.reference_writers = reference_in_.remoteWriters(reference_reader_);
  m.telemetry_readers = telemetry_listener_.remoteReaders(telemetry_writer_);
  return m;
}

void Agent::runStep(std::int64_t k) {
  const StepInputs in = session_.beginStep(k, now());
  logNotices();
  publishDueStatus();  // RUNNING before step 0's telemetry
  const std::int64_t inputs_ns = systemNowNs();
  step(k, in);
  const auto a = tick_arrivals_.find(k);
  if (a != tick_arrivals_.end()) {
    const TickArrival& t = a->second;
    times_.dds.push_back((t.reception_ns - t.source_ns) * 1e-3);
    times_.listener.push_back((t.queued_ns - t.reception_ns) * 1e-3);
    times_.wake.push_back((t.picked_ns - t.queued_ns) * 1e-3);
    times_.inputs.push_back((inputs_ns - t.picked_ns) * 1e-3);
    tick_arrivals_.erase(tick_arrivals_.begin(), std::next(a));
  }
}

void Agent::step(std::int64_t k, const StepInputs& in) {
  for (const NeighbourPlan& p : in.plans) {
    std::string why;
    if (core_->receivePlan(p, &why) == PlanReceipt::kInvalid) session_.invalid("plan", p.id, why);
  }
  logNotices();
  if (in.reference && me_->group == 0)  // the ground station's window is group 0's
    window_ = *in.reference;
  else
    reference_->window(k, mission_.controller.horizon, mission_.controller.dt_s, window_);
  const std::int64_t t0 = systemNowNs();
  const StepRecord& rec = core_->step(k, window_, *in.obstacles);
  const std::int64_t t1 = systemNowNs();

  // Telemetry first: in lockstep it is what the ground station waits for before the next tick
  // (a neighbour that gets that tick before this plan waits for the plan: nothing changes).
  // It carries the plan too (relayed runs: the only way the plan leaves this agent).
  msg::UavTelemetry tele = toTelemetry(mission_.run.run_id, rec, counters(), core_->plan());
  if (telemetry_writer_->write(&tele) != true) spdlog::warn("step {}: writing the telemetry failed", k);
  if (plan_writer_) {
    msg::UavPlan plan = toPlan(mission_.run.run_id, core_->plan(), systemNowNs());
    if (plan_writer_->write(&plan) != true) spdlog::warn("step {}: writing the plan failed", k);
  }
  times_.compute.push_back((t1 - t0) * 1e-3);
  times_.publish.push_back((systemNowNs() - t1) * 1e-3);
  session_.endStep(k);
}

bool Agent::inlineWork() {
  if (!lockstep_running_) return true;  // start-up and the end: the main thread does it all
  try {
    pump();
    if (session_.mustEnd() || session_.allStepsRun()) return true;
    if (const auto k = session_.readyStep()) {
      runStep(*k);
      ++inline_steps_;
      return session_.allStepsRun();
    }
    // Relayed plans come with the tick: one missing from it never comes, so the main thread
    // (which flies without it, counted) must look now. Otherwise a plan or the obstacle map is
    // still on its way: the sample that completes the step steps here.
    return session_.relayedPlanMissing();
  } catch (...) {
    // The main thread meets the same problem on its own path; stop stepping here.
    lockstep_running_ = false;
    return true;
  }
}

AgentCounters Agent::counters() const {
  AgentCounters c;
  const SessionCounters& s = session_.counters();
  c.invalid_samples = s.invalid_samples;
  c.missing_plans = s.missing_plans;
  c.late_steps = s.late_steps;
  c.local_references = s.local_references;
  c.rejected_samples = s.rejected_samples + s.refused_plans;
  if (core_) {
    c.solver_failures = static_cast<std::uint64_t>(core_->counters().solver_failures);
    c.dropped_plans = static_cast<std::uint64_t>(core_->counters().dropped_plans);
  }
  return c;
}

void Agent::logNotices() {
  for (const Notice& n : session_.takeNotices()) {
    switch (n.level) {
      case Notice::Level::kInfo: spdlog::info("{}", n.text); break;
      case Notice::Level::kWarn: spdlog::warn("{}", n.text); break;
      case Notice::Level::kError: spdlog::error("{}", n.text); break;
    }
  }
}

void Agent::publishDueStatus() {
  if (!status_writer_) return;
  const std::optional<StatusUpdate> due = session_.takeStatus(now());
  if (!due) return;
  msg::AgentStatus s;
  s.id(opt_.id);
  s.run_id(session_.statusRunId());
  s.state(toWire(due->state));
  s.step(session_.nextStep() - 1);
  s.pid(static_cast<std::int32_t>(getpid()));
  s.host(utf8Prefix(host_, 64).c_str());
  s.plan_writers_matched(plan_in_.remoteWriters(plan_reader_));
  s.plan_readers_matched(plan_listener_.remoteReaders(plan_writer_));
  s.reason(utf8Prefix(due->reason, 128).c_str());
  if (delivery_.count() > 0) s.plan_delivery_histogram(delivery_.counts());
  s.plan_delivery_count(delivery_.count());
  s.plan_delivery_max_us(delivery_.maxUs());
  for (const RejectedWriter& w : session_.rejectedWriters()) {
    if (s.rejected_writers().size() >= static_cast<std::size_t>(msg::MAX_REJECTED_WRITER_REPORTS)) break;
    msg::RejectedWriterReport r;
    r.participant(w.from.text().c_str());
    r.topic(utf8Prefix(w.topic, 64).c_str());
    r.count(w.count);
    r.reason(utf8Prefix(w.reason, 160).c_str());
    s.rejected_writers().push_back(r);
  }
  status_writer_->write(&s);
  claim_writer_->write(&s);
}

}  // namespace skein::agent
