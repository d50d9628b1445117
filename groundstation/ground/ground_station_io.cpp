// skein-ground's DDS entities and samples (ground_station_impl.hpp): the samples read, converted
// into RunMonitor inputs; the mission, obstacle maps, references and ticks written.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <csignal>
#include <random>

#include "ground_station_impl.hpp"
#include "skein/dds/paths.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/topics.hpp"
#include "skeinPubSubTypes.h"

namespace skein::ground {

using namespace skein::dds;

namespace {

UavState stateOf(msg::AgentState s) {
  switch (s) {
    case msg::AGENT_WAITING_MISSION: return UavState::kWaitingMission;
    case msg::AGENT_PREPARING: return UavState::kPreparing;
    case msg::AGENT_READY: return UavState::kReady;
    case msg::AGENT_RUNNING: return UavState::kRunning;
    case msg::AGENT_DONE: return UavState::kDone;
    case msg::AGENT_FAILED: return UavState::kFailed;
  }
  return UavState::kFailed;
}

std::uint64_t newRunId() {
  std::random_device rd;
  std::uint64_t id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  id ^= static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
  id ^= static_cast<std::uint64_t>(getpid()) << 17;
  return id == 0 ? 1 : id;
}

}  // namespace

MonitorConfig GroundStation::Impl::monitorConfig() const {
  MonitorConfig c;
  for (const UavSpec& u : sc.uavs) c.uav_ids.push_back(u.id);
  c.steps = steps();
  c.dt_s = sc.dt_s;
  c.realtime = opt.realtime;
  c.time_scale = opt.time_scale;
  c.relayed = run.plan_exchange == PlanExchange::kRelayed;
  c.timeout_s = opt.timeout_s;
  c.step_timeout_s = opt.step_timeout_s;
  c.heartbeat_timeout_s = opt.heartbeat_timeout_s;
  for (const ObstacleUpdate& up : opt.obstacle_updates) c.obstacle_update_steps.push_back(up.step);
  return c;
}

void GroundStation::Impl::setup() {
  run.run_id = newRunId();
  run.mission_id = fmt::format("{}-{}-{}", sc.name, skein::dds::hostName(), getpid()).substr(0, 64);
  run.realtime = opt.realtime;
  run.time_scale = opt.time_scale;
  run.plan_timeout_s = opt.plan_timeout_s;
  run.heartbeat_timeout_s = opt.heartbeat_timeout_s;
  run.obstacle_revision = obstacle_revision;
  run.delay = delayModelFromQosFile(opt.qos_file);
  if (opt.delay_seed) {
    run.delay.seed = *opt.delay_seed;
    run.delay_seed_override = true;
  }
  run.qos_profile = profileName(opt.qos_file);
  run.plan_exchange = opt.plan_exchange;
  result.plan_exchange = planExchangeName(run.plan_exchange);
  mission = toMission(sc, run);
  // Self-check: what the agents will decode is bitwise what skein-sim flies.
  MissionInfo back;
  const std::string bad = fromMission(mission, back);
  if (!bad.empty()) throw std::invalid_argument(sc.source_file + ": " + bad);
  const std::string differs = compareBitwise(back.controller, sc.controller);
  if (!differs.empty())
    throw std::logic_error("the mission does not carry controller." + differs + " exactly");
  monitor = std::make_unique<RunMonitor>(monitorConfig(), run.run_id, t0_clocks);

  dds = std::make_unique<Participant>(opt.domain, opt.dds_file);
  auto* mission_t = dds->topic<msg::MissionPubSubType>(kMissionTopic);
  auto* obstacles_t = dds->topic<msg::ObstacleMapPubSubType>(kObstaclesTopic);
  auto* tick_t = dds->topic<msg::StepTickPubSubType>(kTickTopic);
  auto* reference_t = dds->topic<msg::ReferenceWindowPubSubType>(kReferenceTopic);
  auto* telemetry_t = dds->topic<msg::UavTelemetryPubSubType>(kTelemetryTopic);
  auto* status_t = dds->topic<msg::AgentStatusPubSubType>(kStatusTopic);
  telemetry_r = dds->reader(telemetry_t, kTelemetryProfile, &telemetry_in);
  status_r = dds->reader(status_t, kStatusProfile, &status_in);
  obstacles_w = dds->writer(obstacles_t, kObstaclesProfile, &obstacles_l);
  tick_w = dds->writer(tick_t, kTickProfile, &tick_l);
  reference_w = dds->writer(reference_t, kReferenceProfile, &reference_l);
  mission_w = dds->writer(mission_t, kMissionProfile, &mission_l);

  msg::ObstacleMap map = toObstacleMap(run.run_id, obstacle_revision, sc.obstacles);
  obstacles_w->write(&map);
  mission_w->write(&mission);
  spdlog::info("mission {}: {} UAVs, {} steps of {} s, {} clock{}, plans {}, QoS {} (d {}..{}, drop {}, seed {}), "
               "domain {}",
               run.mission_id, sc.uavs.size(), steps(), sc.dt_s,
               run.realtime ? "realtime" : "lockstep",
               run.realtime ? fmt::format(" x{}", run.time_scale) : std::string(),
               planExchangeName(run.plan_exchange), run.qos_profile,
               run.delay.min_steps, run.delay.max_steps, run.delay.drop_probability, run.delay.seed,
               opt.domain);
}

void GroundStation::Impl::takeStatuses(Now t) {
  for (auto& item : status_in.drain()) {
    const msg::AgentStatus& m = item.sample;
    StatusSample s;
    s.id = m.id();
    s.run_id = m.run_id();
    s.state = stateOf(m.state());
    s.reason = m.reason().to_string();
    s.step = m.step();
    s.pid = m.pid();
    s.host = m.host().to_string();
    s.plan_writers = m.plan_writers_matched();
    s.plan_readers = m.plan_readers_matched();
    s.delivery_counts = m.plan_delivery_histogram();
    s.delivery_count = m.plan_delivery_count();
    s.delivery_max_us = m.plan_delivery_max_us();
    if (monitor->onStatus(s, t)) status_writers[item.publication] = s.id;
  }
  for (const LivelinessEvent& e : status_in.drainLiveliness()) {
    if (e.alive_change >= 0) continue;
    const auto it = status_writers.find(e.publication);
    if (it != status_writers.end()) monitor->onLivelinessLost(it->second);
  }
}

void GroundStation::Impl::takeTelemetry(Now t) {
  const int horizon = sc.controller.planSteps();
  const bool relayed = run.plan_exchange == PlanExchange::kRelayed;
  for (auto& item : telemetry_in.drain()) {
    const msg::UavTelemetry& m = item.sample;
    if (m.run_id() != run.run_id) continue;  // another run's (the monitor would ignore it too)
    TelemetrySample s;
    s.run_id = m.run_id();
    s.id = m.id();
    AgentCounters c;
    s.bad = fromTelemetry(m, steps(), s.record, c);
    // The plan it carries is checked in every run (a sample with a bad plan is a bad sample).
    msg::UavPlan plan;
    if (s.bad.empty()) s.bad = planOfTelemetry(m, horizon, item.source_ns, plan);
    if (monitor->onTelemetry(std::move(s), t) != RunMonitor::TelemetryVerdict::kAccepted) continue;
    counters[m.id()] = c;
    // Relayed as it came (no round trip through NeighbourPlan): the ticks carry the agents' bits.
    if (relayed) relay_plans[m.id()] = std::move(plan);
  }
}

void GroundStation::Impl::pump() {
  const Now t = readClocks();
  takeStatuses(t);
  takeTelemetry(t);
  const auto clock_now = Clock::now();
  // waitpid for every child on every sample would be N syscalls per sample: only on SIGCHLD
  // (and every 0.5 s, in case one was missed).
  if (children && (signals.takeChildEvent() || clock_now - reaped > std::chrono::milliseconds(500))) {
    reaped = clock_now;
    for (const ChildExit& e : children->reap()) monitor->onChildExit(e.id, e.pid, e.how, e.success);
  }
  monitor->advance(t);
  // Our own heartbeat, when no tick went out lately.
  if (tick_w && monitor->takeHeartbeat(t)) {
    msg::StepTick beat;
    beat.run_id(run.run_id);
    beat.step(-1);
    beat.obstacle_revision(obstacle_revision);
    beat.stop(false);
    tick_w->write(&beat);
  }
  if (signals.stopSignal() != 0) monitor->onStopSignal(signals.stopSignal() == SIGINT ? "SIGINT" : "SIGTERM");
  logNotices();
}

void GroundStation::Impl::logNotices() {
  for (const MonitorNotice& n : monitor->takeNotices()) {
    switch (n.level) {
      case MonitorNotice::Level::kInfo: spdlog::info("{}", n.text); break;
      case MonitorNotice::Level::kWarn: spdlog::warn("{}", n.text); break;
      case MonitorNotice::Level::kError: spdlog::error("{}", n.text); break;
    }
  }
}

GroundMatching GroundStation::Impl::matching() {
  return {tick_l.remoteReaders(tick_w), reference_l.remoteReaders(reference_w),
          telemetry_in.remoteWriters(telemetry_r)};
}

void GroundStation::Impl::publishObstacleUpdate(const ObstacleUpdate& up) {
  ++obstacle_revision;
  msg::ObstacleMap map = toObstacleMap(run.run_id, obstacle_revision, up.obstacles);
  obstacles_w->write(&map);
  spdlog::info("obstacle map revision {} ({} obstacles from {}) for step {}", obstacle_revision,
               up.obstacles.size(), up.file, up.step);
}

void GroundStation::Impl::publishReference(std::int64_t k) {
  reference.window(k, sc.horizon, sc.dt_s, window);
  msg::ReferenceWindow w = toReferenceWindow(run.run_id, k, window);
  reference_w->write(&w);
}

// Lockstep step k: the tick, which carries the reference and (relayed) the plans of step k - 1.
void GroundStation::Impl::publishTick(const RunDecision& d) {
  reference.window(d.step, sc.horizon, sc.dt_s, window);
  msg::StepTick tick;
  tick.run_id(run.run_id);
  tick.step(d.step);
  tick.obstacle_revision(obstacle_revision);
  tick.stop(false);
  tick.reference(toReferenceWindow(run.run_id, d.step, window).points());
  for (const RelayedPlan& p : d.plans) {
    const auto it = relay_plans.find(p.id);
    if (it == relay_plans.end() || it->second.step() != p.step)
      throw std::logic_error(fmt::format("tick {}: no plan of UAV {} step {} to relay", d.step, p.id, p.step));
    tick.plans().push_back(std::move(it->second));
    relay_plans.erase(it);
  }
  tick_w->write(&tick);
}

}  // namespace skein::ground
