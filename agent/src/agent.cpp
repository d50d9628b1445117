// skein-agent's DDS adapter (agent.hpp): samples in, the session's answers out. The protocol
// itself (what is waited for, when a step runs, when the run ends) is AgentSession's.
#include "agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "skein/dds/paths.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/topics.hpp"
#include "skein/model/percentile.hpp"
#include "skeinPubSubTypes.h"

namespace skein::agent {

using namespace skein::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::string summary(const char* name, const std::vector<double>& v) {
  if (v.empty()) return {};
  return fmt::format(" {} {:.0f}/{:.0f}", name, *percentile(v, 50), *percentile(v, 90));
}

}  // namespace

std::string StepTimes::text() const {
  return summary("tick transport", dds) + summary("listener", listener) + summary("main-thread wake", wake) +
         summary("wait for plans/reference", inputs) + summary("solve+plant", compute) +
         summary("publish", publish);
}

Agent::Agent(const Options& opt, Wakeup& wakeup, SignalWatcher& signals)
    : opt_(opt),
      wakeup_(wakeup),
      signals_(signals),
      host_(hostName()),
      session_(opt.id, opt.run_id),
      mission_in_(wakeup),
      obstacles_in_(wakeup),
      tick_in_(wakeup),
      reference_in_(wakeup),
      plan_in_(wakeup),
      claims_in_(wakeup),
      peer_status_in_(wakeup),
      held_state_in_(wakeup),
      plan_listener_(wakeup),
      telemetry_listener_(wakeup) {
  session_.holdForGround(opt.ground_timeout_s);
  if (opt.ground) session_.expectGround(*opt.ground);
}

Agent::~Agent() {
  // No listener may step this agent any more (the members it uses go first).
  wakeup_.setInlineHandler(nullptr);
  // A last status (FAILED / DONE) reaches the ground station before the participant goes.
  if (status_writer_) status_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0.5));
  wakeup_.releaseWork();
}

Now Agent::now() const {
  return {std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(),
          systemNowNs()};
}

int Agent::run() {
  wakeup_.holdWork();
  wakeup_.setInlineHandler([this] { return inlineWork(); });
  createBaseEntities();
  publishDueStatus();
  spdlog::info("waiting for a mission on domain {} ({}, {})", opt_.domain, opt_.dds_file, opt_.qos_file);
  Clock::time_point t_ready;
  for (;;) {
    pump();
    const Decision d = session_.next(now());
    logNotices();
    switch (d.kind) {
      case Decision::Kind::kWait:
        publishDueStatus();
        wakeup_.waitUntil(wake_seen_, Clock::time_point(std::chrono::nanoseconds(d.until_steady_ns)));
        break;
      case Decision::Kind::kStartMission:
        startMission();
        publishDueStatus();
        t_ready = Clock::now();
        break;
      case Decision::Kind::kReady:
        publishDueStatus();
        logReady(t_ready);
        lockstep_running_ = !mission_.run.realtime;  // from now on a listener steps a ready step
        break;
      case Decision::Kind::kStartClock:
        publishDueStatus();
        logClock();
        break;
      case Decision::Kind::kResume:
        core_->resume(held_state_, held_plan_, d.step);
        publishDueStatus();
        break;
      case Decision::Kind::kStep:
        runStep(d.step);
        break;
      case Decision::Kind::kStepsDone:
        if (!mission_.run.realtime)
          spdlog::info("lockstep step times, median/p90 in us:{}; {} of {} steps run in the DDS receive thread",
                       times_.text(), inline_steps_, mission_.steps);
        lockstep_running_ = false;
        break;
      case Decision::Kind::kDone:
        return finish();
      case Decision::Kind::kEnd:
        return end(d);
    }
  }
}

void Agent::logClock() {
  const SessionConfig& m = session_.mission();
  const double lead_s = static_cast<double>(m.start_time_ns - systemNowNs()) * 1e-9;
  spdlog::info("realtime: step 0 in {:.2f} s, a step every {:.3f} s", lead_s, m.dt_s / m.time_scale);
}

void Agent::logReady(Clock::time_point t_ready) {
  const double ready_s = std::chrono::duration<double>(Clock::now() - t_ready).count();
  if (relayed())
    spdlog::info("ready in {:.2f} s (plans relayed by the ground station)", ready_s);
  else
    spdlog::info("ready: {} peers matched in {:.2f} s", mission_.uavs.size() - 1, ready_s);
}

int Agent::end(const Decision& d) {
  if (d.end == EndReason::kStopSignal) spdlog::info("{}", d.message);
  publishDueStatus();  // FAILED, with why (not for the ground station's own stop)
  switch (d.end) {
    case EndReason::kStopSignal:
      return kExitOk;
    case EndReason::kStoppedByGround:
      spdlog::warn("{}", d.message);
      return kExitAgentStopped;
    case EndReason::kGroundLost:
      spdlog::error("{}", d.message);
      return kExitAgentGroundLost;
    case EndReason::kNotInMission:
    case EndReason::kMissionRefused:
      spdlog::error("{}", d.message);
      return kExitBadInput;
    case EndReason::kIdTaken:
      spdlog::error("{}", d.message);
      return kExitIdentityTaken;
  }
  return kExitRunFailed;
}

int Agent::finish() {
  if (!session_.stopReceived() && telemetry_writer_ &&
      telemetry_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2.0)) != ReturnCode_t::RETCODE_OK)
    spdlog::warn("no stop from the ground station, and it did not acknowledge the last telemetry");
  publishDueStatus();
  const AgentCounters c = counters();
  spdlog::info("mission {} done: {} steps, {} plans dropped by the model, {} missing, {} invalid samples; "
               "plan delivery latency p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us over {} plans",
               mission_.run.mission_id, mission_.steps, c.dropped_plans, c.missing_plans, c.invalid_samples,
               delivery_.percentile(50), delivery_.percentile(99), delivery_.maxUs(), delivery_.count());
  return kExitOk;
}

// Domain-wide: the mission and the status (the run's own endpoints come with its mission).
void Agent::createBaseEntities() {
  dds_ = std::make_unique<Participant>(opt_.domain, opt_.dds_file, opt_.security_dir);
  for (const std::string& shortfall : dds_->bufferShortfalls()) spdlog::warn("{}", shortfall);
  dds_->speakAs(opt_.id);
  session_.setSelf(dds_->key());
  auto* mission_t = dds_->topic<msg::MissionPubSubType>(kMissionTopic);
  status_topic_ = dds_->topic<msg::AgentStatusPubSubType>(kStatusTopic);
  obstacles_topic_ = dds_->topic<msg::ObstacleMapPubSubType>(kObstaclesTopic);
  tick_topic_ = dds_->topic<msg::StepTickPubSubType>(kTickTopic);
  reference_topic_ = dds_->topic<msg::ReferenceWindowPubSubType>(kReferenceTopic);
  plan_topic_ = dds_->topic<msg::UavPlanPubSubType>(kPlanTopic);
  telemetry_topic_ = dds_->topic<msg::UavTelemetryPubSubType>(kTelemetryTopic);
  // The status in this UAV's own partition (what DDS Security permissions grant it), for the
  // ground station; the same again on this id's claim topic, the only status an agent reads
  // before its mission (with relayed plans, no endpoints between agents: a star around the
  // ground station).
  status_writer_ = dds_->writer(status_topic_, kStatusProfile, nullptr, {}, Scope::kUav);
  auto* claim_t = dds_->topic<msg::AgentStatusPubSubType>(claimTopic(opt_.id).c_str());
  claim_writer_ = dds_->writer(claim_t, kStatusProfile, nullptr, {}, Scope::kUav);
  claim_reader_ = dds_->reader(claim_t, kStatusProfile, &claims_in_, {}, Scope::kUav);
  mission_reader_ = dds_->reader(mission_t, kMissionProfile, &mission_in_);
}

void Agent::startMission() {
  const bool lockstep = !mission_.run.realtime;
  const double scale = mission_.run.time_scale;
  // Lifespan is wall-clock time; the profile gives it in simulated seconds (at time_scale 1).
  // Lockstep runs may be slower than real time: there the controller discards plans by their
  // step age (max_plan_age_steps) and the lifespan is not applied at all.
  auto lifespan = [&](eprosima::fastrtps::Duration_t& d) {
    if (d == eprosima::fastrtps::c_TimeInfinite) return;
    if (lockstep) {
      d = eprosima::fastrtps::c_TimeInfinite;
    } else {
      const long double s = d.seconds + static_cast<long double>(d.nanosec) * 1e-9L;
      d = eprosima::fastrtps::Duration_t(s / scale);
    }
  };
  // The run's partition: only this run's ground station and agents match these.
  dds_->joinRun(mission_.run.run_id);
  const Scope run = Scope::kRun;
  obstacles_reader_ = dds_->reader(obstacles_topic_, kObstaclesProfile, &obstacles_in_, {}, run);
  tick_reader_ = dds_->reader(tick_topic_, kTickProfile, &tick_in_, {}, run);
  reference_reader_ = dds_->reader(reference_topic_, kReferenceProfile, &reference_in_, {}, run);
  // Relayed plans come with the ticks: no plan endpoints, so nothing to match between agents
  // (N (N - 1) fewer endpoint pairs at start-up).
  if (!relayed()) {
    // Whose plans count for which id: the other UAVs' statuses (durable: the current ones now).
    peer_status_reader_ = dds_->reader(status_topic_, kStatusProfile, &peer_status_in_, {}, Scope::kUav);
    plan_reader_ = dds_->reader(
        plan_topic_, kPlanProfile, &plan_in_, [&](fdds::DataReaderQos& q) { lifespan(q.lifespan().duration); },
        run);
    plan_writer_ = dds_->writer(
        plan_topic_, kPlanProfile, &plan_listener_,
        [&](fdds::DataWriterQos& q) { lifespan(q.lifespan().duration); }, Scope::kRunUav);
  }
  telemetry_writer_ = dds_->writer(
      telemetry_topic_, kTelemetryProfile, &telemetry_listener_,
      [&](fdds::DataWriterQos& q) {
        setHistoryDepth(q, telemetryHistoryDepth(q.history().depth, mission_.run.realtime,
                                                 mission_.run.heartbeat_timeout_s, mission_.run.time_scale,
                                                 mission_.controller.dt_s));
      },
      Scope::kRunUav);
  held_state_reader_ = dds_->reader(dds_->topic<msg::UavTelemetryPubSubType>(kHeldStateTopic), kStatusProfile,
                                    &held_state_in_, {}, run);
  startController();
}

void Agent::startController() {
  // The mission's model: handleMission refused it unless the --qos file models the same.
  const DelayModelParams& delay = mission_.run.delay;
  core_ = std::make_unique<UavAgentCore>(me_->id, me_->offset, me_->initial, mission_.controller,
                                         DelayModel(delay, mission_.controller.dt_s));
  std::vector<std::pair<int, VehicleState>> starts;
  for (const auto& u : mission_.uavs) starts.emplace_back(u.id, u.initial);
  core_->setFleetStart(std::make_shared<FleetStart>(std::move(starts), mission_.controller));
  core_->setDisturbance(mission_.disturbance);
  // Its own formation's reference (the ticks carry group 0's window only).
  reference_ = std::make_unique<ReferenceTrajectory>(mission_.referenceOf(me_->group));
  spdlog::info("mission {} ({}): {} UAVs, {} steps of {} s, {} clock{}, plans {}, delay d {}..{} drop {} seed {}",
               mission_.run.mission_id, mission_.scenario, mission_.uavs.size(), mission_.steps,
               mission_.controller.dt_s, mission_.run.realtime ? "realtime" : "lockstep",
               mission_.run.realtime ? fmt::format(" x{}", mission_.run.time_scale) : std::string(),
               planExchangeName(mission_.run.plan_exchange), delay.min_steps,
               delay.max_steps, delay.drop_probability, delay.seed);
}

}  // namespace skein::agent
