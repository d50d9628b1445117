// skein-ground's DDS entities and samples (ground_run.hpp): the set-up, the samples read,
// converted into RunMonitor inputs; the mission, obstacle maps, references, ticks and stop written.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <csignal>
#include <random>

#include "ground_run.hpp"
#include "skein/dds/paths.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/topics.hpp"
#include "skein/uav/held_plan.hpp"
#include "skeinPubSubTypes.h"

namespace skein::ground {

using namespace skein::dds;

namespace {

std::uint64_t newRunId() {
  std::random_device rd;
  std::uint64_t id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  id ^= static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
  id ^= static_cast<std::uint64_t>(getpid()) << 17;
  return id == 0 ? 1 : id;
}

}  // namespace

GroundStation::Impl::Endpoints::Endpoints(Wakeup& w)
    : telemetry_in(w), status_in(w), mission_in(w), obstacles_l(w), tick_l(w), reference_l(w), mission_l(w),
      held_state_l(w), plan_l(w) {}

// The mission and the status domain-wide, the rest in the run's partition (topics.hpp).
void GroundStation::Impl::Endpoints::create(int domain, const std::string& dds_file,
                                            const std::string& security_dir, std::uint64_t run_id, bool held_plans,
                                            const MonitorConfig& config) {
  participant = std::make_unique<Participant>(domain, dds_file, security_dir);
  for (const std::string& shortfall : participant->bufferShortfalls()) spdlog::warn("{}", shortfall);
  Participant& p = *participant;
  p.joinRun(run_id);
  const Scope run = Scope::kRun;
  telemetry_r = p.reader(
      p.topic<msg::UavTelemetryPubSubType>(kTelemetryTopic), kTelemetryProfile, &telemetry_in,
      [&](fdds::DataReaderQos& q) {
        setHistoryDepth(q, telemetryHistoryDepth(q.history().depth, config.realtime, config.heartbeat_timeout_s,
                                                 config.time_scale, config.dt_s));
      },
      run);
  status_r = p.reader(p.topic<msg::AgentStatusPubSubType>(kStatusTopic), kStatusProfile, &status_in, {}, Scope::kUav);
  obstacles_w =
      p.writer(p.topic<msg::ObstacleMapPubSubType>(kObstaclesTopic), kObstaclesProfile, &obstacles_l, {}, run);
  tick_w = p.writer(p.topic<msg::StepTickPubSubType>(kTickTopic), kTickProfile, &tick_l, {}, run);
  reference_w = p.writer(p.topic<msg::ReferenceWindowPubSubType>(kReferenceTopic), kReferenceProfile,
                         &reference_l, {}, run);
  // The status's QoS: durable, one sample per UAV id, so that an agent started later gets it.
  held_state_w = p.writer(p.topic<msg::UavTelemetryPubSubType>(kHeldStateTopic), kStatusProfile,
                          &held_state_l, {}, run);
  if (held_plans)  // for a lost UAV's held plan (no lifespan: the agents' readers apply theirs)
    plan_w = p.writer(p.topic<msg::UavPlanPubSubType>(kPlanTopic), kPlanProfile, &plan_l,
                      [](fdds::DataWriterQos& q) { q.lifespan().duration = eprosima::fastrtps::c_TimeInfinite; }, run);
  auto* mission_t = p.topic<msg::MissionPubSubType>(kMissionTopic);
  mission_r = p.reader(mission_t, kMissionProfile, &mission_in);
  mission_w = p.writer(mission_t, kMissionProfile, &mission_l);
}

GroundMatching GroundStation::Impl::Endpoints::matching() {
  return {tick_l.remoteReaders(tick_w), reference_l.remoteReaders(reference_w),
          telemetry_in.remoteWriters(telemetry_r)};
}

MonitorConfig GroundStation::Impl::monitorConfig() const {
  MonitorConfig c;
  for (const UavSpec& u : sc_.uavs) c.uav_ids.push_back(u.id);
  c.steps = steps();
  c.dt_s = sc_.dt_s;
  c.realtime = opt_.realtime;
  c.time_scale = opt_.time_scale;
  c.relayed = relayed();
  c.timeout_s = opt_.timeout_s;
  c.step_timeout_s = opt_.step_timeout_s;
  c.heartbeat_timeout_s = opt_.heartbeat_timeout_s;
  c.rejoin_timeout_s = opt_.rejoin_timeout_s;
  for (const ObstacleUpdate& up : opt_.obstacle_updates) c.obstacle_update_steps.push_back(up.step);
  return c;
}

RunSettings GroundStation::Impl::runSettings() const {
  RunSettings r;
  r.run_id = opt_.run_id.value_or(newRunId());
  r.mission_id = opt_.resume ? opt_.resume->mission_id
                             : fmt::format("{}-{}-{}", sc_.name, skein::dds::hostName(), getpid()).substr(0, 64);
  r.realtime = opt_.realtime;
  r.time_scale = opt_.time_scale;
  r.plan_timeout_s = opt_.plan_timeout_s;
  r.heartbeat_timeout_s = opt_.heartbeat_timeout_s;
  r.obstacle_revision = obstacle_revision_;
  // One source per run, as skein-sim: the --qos file's model, else the scenario's delay: section.
  r.delay = opt_.qos_file.empty() ? sc_.delay : delayModelFromQosFile(opt_.qos_file);
  if (opt_.delay_seed) {
    r.delay.seed = *opt_.delay_seed;
    r.delay_seed_override = true;
  }
  r.qos_profile = opt_.qos_file.empty() ? std::string() : profileName(opt_.qos_file);
  r.plan_exchange = opt_.plan_exchange;
  return r;
}

void GroundStation::Impl::makeMission() {
  mission_ = toMission(sc_, run_);
  // Self-check: what the agents will decode is bitwise what skein-sim flies.
  MissionInfo back;
  const std::string bad = fromMission(mission_, back);
  if (!bad.empty()) throw std::invalid_argument(sc_.source_file + ": " + bad);
  const std::string differs = compareBitwise(back.controller, sc_.controller);
  if (!differs.empty())
    throw std::logic_error("the mission does not carry controller." + differs + " exactly");
  const std::string moved = compareGeometry(back, sc_);  // every group's reference and slot too
  if (!moved.empty()) throw std::logic_error("the mission does not carry " + moved + " exactly");
}

void GroundStation::Impl::setup() {
  // Resumed: the map of the log's last step, with the revision the agents know it by (every
  // update before the log's end was published by the lost ground station).
  const std::vector<Obstacle>* map_now = &sc_.obstacles;
  if (opt_.resume)
    for (const ObstacleUpdate& up : opt_.obstacle_updates)
      if (up.step < opt_.resume->steps_logged) {
        map_now = &up.obstacles;
        ++obstacle_revision_;
      }
  run_ = runSettings();
  if (opt_.resume && opt_.resume->start_time_ns && !opt_.resume->respawn) run_.start_time_ns = *opt_.resume->start_time_ns;
  result_.plan_exchange = planExchangeName(run_.plan_exchange);
  makeMission();
  openOutputs();
  monitor_ = std::make_unique<RunMonitor>(monitorConfig(), run_.run_id, t0_clocks_);
  io_.create(opt_.domain, opt_.dds_file, opt_.security_dir, run_.run_id, opt_.realtime,  // held plans: realtime only
             monitorConfig());
  // Who the agents take the run's control plane from (skein-agent --ground; --spawn passes it).
  result_.ground_participant = io_.participant->key().text();
  spdlog::info("ground station participant {} (skein-agent --ground {})", result_.ground_participant,
               result_.ground_participant);
  status_->set("ground_participant", result_.ground_participant);
  listenForOtherGround();
  if (failed()) return;
  // Before any telemetry is taken (pump): the agents' history of the steps flown meanwhile.
  if (opt_.resume) {
    monitor_->resume(opt_.resume->steps_logged, opt_.resume->start_time_ns, opt_.resume->respawn);
    if (opt_.resume->respawn) heldStatesFromLog();
  }
  msg::ObstacleMap map = toObstacleMap(run_.run_id, obstacle_revision_, *map_now);
  io_.obstacles_w->write(&map);
  mission_written_ns_ = readClocks().system_ns;
  io_.mission_w->write(&mission_);
  logMission();
}

// A random run id cannot clash; one given with --run-id can. Discovery on loopback takes well
// under this; a ground station heard later is still refused until step 0 (RunMonitor).
void GroundStation::Impl::listenForOtherGround() {
  if (!opt_.run_id) return;
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (Clock::now() < until && !failed()) {
    wakeup_.waitUntil(wake_seen_, std::min(until, Clock::now() + std::chrono::milliseconds(50)));
    takeMissions();
  }
  logNotices();
}

void GroundStation::Impl::takeMissions() {
  const SenderKey self = io_.participant->key();
  for (auto& item : io_.mission_in.drain()) {
    const SenderKey from = senderOf(item.publication);
    // Written after ours (source timestamps, one host's clock or synchronised ones): a copy.
    const bool after_ours = mission_written_ns_ > 0 && item.source_ns > mission_written_ns_;
    if (from != self && item.sample.run_id() == run_.run_id)
      monitor_->onOtherGround(from, item.sample.mission_id().to_string(), after_ours);
  }
}

void GroundStation::Impl::logMission() const {
  spdlog::info("mission {}: {} UAVs, {} steps of {} s, {} clock{}, plans {}, QoS {} (d {}..{}, drop {}, seed {}), "
               "domain {}",
               run_.mission_id, sc_.uavs.size(), steps(), sc_.dt_s,
               run_.realtime ? "realtime" : "lockstep",
               run_.realtime ? fmt::format(" x{}", run_.time_scale) : std::string(),
               planExchangeName(run_.plan_exchange), run_.qos_profile,
               run_.delay.min_steps, run_.delay.max_steps, run_.delay.drop_probability, run_.delay.seed,
               opt_.domain);
}

void GroundStation::Impl::takeStatuses(Now t) {
  for (auto& item : io_.status_in.drain()) {
    const msg::AgentStatus& m = item.sample;
    StatusSample s;
    s.from = senderOf(item.publication);
    s.id = m.id();
    s.run_id = m.run_id();
    s.state = agentStateOf(m.state());
    s.reason = m.reason().to_string();
    s.step = m.step();
    s.pid = m.pid();
    s.host = m.host().to_string();
    s.plan_writers = m.plan_writers_matched();
    s.plan_readers = m.plan_readers_matched();
    s.delivery_counts = m.plan_delivery_histogram();
    s.delivery_count = m.plan_delivery_count();
    s.delivery_max_us = m.plan_delivery_max_us();
    s.bad = checkStatus(m);
    if (s.bad.empty()) s.bad = io_.participant->speakerMismatch(item.publication, m.id());
    if (!monitor_->onStatus(s, t)) continue;
    status_writers_[item.publication] = s.id;
    nlohmann::json seen = nlohmann::json::array();
    for (const msg::RejectedWriterReport& w : m.rejected_writers())
      seen.push_back({{"participant", w.participant().to_string()}, {"topic", w.topic().to_string()},
                      {"count", w.count()}, {"reason", w.reason().to_string()}, {"seen_by", s.id}});
    if (!seen.empty()) agent_rejected_writers_[s.id] = std::move(seen);
  }
  for (const LivelinessEvent& e : io_.status_in.drainLiveliness()) {
    if (e.alive_change >= 0) continue;
    const auto it = status_writers_.find(e.publication);
    if (it != status_writers_.end()) monitor_->onLivelinessLost(it->second, senderOf(e.publication), t);
  }
}

void GroundStation::Impl::takeTelemetry(Now t) {
  const int plan_length = sc_.controller.planLength();
  for (auto& item : io_.telemetry_in.drain()) {
    const msg::UavTelemetry& m = item.sample;
    if (m.run_id() != run_.run_id) continue;  // another run's (the monitor would ignore it too)
    TelemetrySample s;
    s.from = senderOf(item.publication);
    s.run_id = m.run_id();
    s.id = m.id();
    AgentCounters c;
    s.bad = fromTelemetry(m, steps(), s.record, c);
    // The plan it carries is checked in every run (a sample with a bad plan is a bad sample).
    msg::UavPlan plan;
    if (s.bad.empty()) s.bad = planOfTelemetry(m, plan_length, item.source_ns, plan);
    if (s.bad.empty()) s.bad = io_.participant->speakerMismatch(item.publication, m.id());
    // A duplicate's plan too: resumed, the first tick relays the plans of a step in log.csv.
    const RunMonitor::TelemetryVerdict v = monitor_->onTelemetry(std::move(s), t);
    if (v != RunMonitor::TelemetryVerdict::kAccepted && v != RunMonitor::TelemetryVerdict::kDuplicate) continue;
    counters_[m.id()] = c;
    last_telemetry_[m.id()] = m;  // copy-assigned: the sequences' storage is reused
    // Relayed as it came (no round trip through NeighbourPlan): the ticks carry the agents' bits.
    if (relayed()) relay_plans_[{m.id(), m.step()}] = std::move(plan);
  }
}

// waitpid for every child on every sample would be N syscalls per sample: only on SIGCHLD (and
// every 0.5 s, in case one was missed).
void GroundStation::Impl::reapChildren() {
  const auto now = Clock::now();
  if (!children_ || !(signals_.takeChildEvent() || now - reaped_ > std::chrono::milliseconds(500))) return;
  reaped_ = now;
  for (const ChildExit& e : children_->reap()) monitor_->onChildExit(e.id, e.pid, e.how, e.success, readClocks());
}

// Our own heartbeat, when no tick went out lately.
void GroundStation::Impl::sendHeartbeat(Now t) {
  if (!io_.tick_w || !monitor_->takeHeartbeat(t)) return;
  msg::StepTick beat;
  beat.run_id(run_.run_id);
  beat.step(-1);
  beat.obstacle_revision(obstacle_revision_);
  beat.stop(false);
  io_.tick_w->write(&beat);
}

void GroundStation::Impl::pump() {
  const Now t = readClocks();
  takeStatuses(t);
  takeTelemetry(t);
  takeMissions();
  reapChildren();
  monitor_->advance(t);
  sendHeartbeat(t);
  if (signals_.stopSignal() != 0) monitor_->onStopSignal(signals_.stopSignal() == SIGINT ? "SIGINT" : "SIGTERM");
  logNotices();
}

void GroundStation::Impl::logNotices() {
  for (const Notice& n : monitor_->takeNotices()) {
    switch (n.level) {
      case Notice::Level::kInfo: spdlog::info("{}", n.text); break;
      case Notice::Level::kWarn: spdlog::warn("{}", n.text); break;
      case Notice::Level::kError: spdlog::error("{}", n.text); break;
    }
  }
}

void GroundStation::Impl::publishObstacleUpdate(const ObstacleUpdate& up) {
  ++obstacle_revision_;
  msg::ObstacleMap map = toObstacleMap(run_.run_id, obstacle_revision_, up.obstacles);
  io_.obstacles_w->write(&map);
  spdlog::info("obstacle map revision {} ({} obstacles from {}) for step {}", obstacle_revision_,
               up.obstacles.size(), up.file, up.step);
}

void GroundStation::Impl::publishReference(std::int64_t k) {
  reference_.window(k, sc_.controller.horizon, sc_.dt_s, window_);
  msg::ReferenceWindow w = toReferenceWindow(run_.run_id, k, window_);
  io_.reference_w->write(&w);
}

// Lockstep step k: the tick, which carries the reference and (relayed) the plans of step k - 1.
void GroundStation::Impl::publishTick(const RunDecision& d) {
  reference_.window(d.step, sc_.controller.horizon, sc_.dt_s, window_);
  msg::StepTick tick;
  tick.run_id(run_.run_id);
  tick.step(d.step);
  tick.obstacle_revision(obstacle_revision_);
  tick.stop(false);
  tick.reference(toReferenceWindow(run_.run_id, d.step, window_).points());
  for (const RelayedPlan& p : d.plans) {
    const auto it = relay_plans_.find({p.id, p.step});
    if (it == relay_plans_.end())
      throw std::logic_error(fmt::format("tick {}: no plan of UAV {} step {} to relay", d.step, p.id, p.step));
    tick.plans().push_back(std::move(it->second));
  }
  // The plans of the steps before this tick's are no longer needed.
  for (auto it = relay_plans_.begin(); it != relay_plans_.end();)
    it = it->first.second < d.step ? relay_plans_.erase(it) : std::next(it);
  io_.tick_w->write(&tick);
  last_tick_ = std::move(tick);
}

// A lost UAV's last telemetry, durable in the run's partition: the restarted agent of its id
// resumes from it (AgentSession::onResume).
void GroundStation::Impl::publishHeldState(int id) {
  const auto it = last_telemetry_.find(id);
  if (it == last_telemetry_.end()) return;
  io_.held_state_w->write(&it->second);
  spdlog::info("UAV {}: its last state (step {}) published for its restart", id, it->second.step());
}

// Direct plans: a lost UAV's plan of step k, its last one continued (held_plan.hpp), flagged held.
void GroundStation::Impl::publishHeldPlan(int id, std::int64_t k) {
  const auto it = last_telemetry_.find(id);
  if (!io_.plan_w || it == last_telemetry_.end()) return;
  const int plan_length = sc_.controller.planLength();
  msg::UavPlan last;
  NeighbourPlan plan;
  if (!planOfTelemetry(it->second, plan_length, 0, last).empty() || !fromPlan(last, plan_length, plan).empty()) return;
  const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch()).count();
  msg::UavPlan held = toPlan(run_.run_id, heldPlan(plan, k), now_ns);
  held.held(true);
  io_.plan_w->write(&held);
}

void GroundStation::Impl::publishStop(const std::string& reason) {
  if (!io_.tick_w) return;
  msg::StepTick tick;
  tick.run_id(run_.run_id);
  tick.step(steps());
  tick.obstacle_revision(obstacle_revision_);
  tick.stop(true);
  tick.reason(reason.substr(0, 128).c_str());
  io_.tick_w->write(&tick);
  // A lost agent never acknowledges: after a failure, do not wait for it long.
  io_.tick_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(failed() ? 0.5 : 2.0));
}

}  // namespace skein::ground
