// skein-agent: one UAV of a distributed run. It needs nothing but its id and the DDS profiles:
// it waits for the ground station's (durable) mission, then every step reads the reference, the
// obstacle map and its neighbours' plans, runs the common/ UavAgentCore (controller + simulated
// vehicle + delay model) and publishes its plan and telemetry.
//
// Plans travel as the mission says (msg::PlanExchange): direct, on skein_plan from every agent to
// every other one; or relayed (lockstep only), inside the telemetry to the ground station, which
// hands every UAV's plan of step k-1 to every agent in tick k. Either way the agent treats a
// received plan alike (validated, then the emulated delay model of its --qos profile).
//
// Lockstep equivalence with skein-sim: the core gets bitwise the same inputs as in
// InProcessSimulation. Before step k it holds every other UAV's plan stamped k-1 (seen, even when
// the emulated model drops it), and it hands the plans stamped <= k-1 to the core, sorted by
// (sender, stamp), right before stepping, as InProcessSimulation delivers step k-1's plans after
// every UAV has stepped k-1.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "skein/dds/context.hpp"
#include "skein/dds/convert.hpp"
#include "skein/dds/latency.hpp"
#include "skein/dds/topics.hpp"
#include "skein/percentile.hpp"
#include "skeinPubSubTypes.h"

namespace {

using namespace skein;
using namespace skein::dds;
using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitAborted = 3;  // the ground station stopped the run before its end
constexpr int kExitGroundLost = 4;

struct Options {
  int id = -1;
  int domain = 0;
  std::string dds_file;
  std::string qos_file;
  bool quiet = false;
};

std::int64_t systemNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Where a lockstep step's wall time goes, per step, in microseconds (logged at the end).
struct StepTimes {
  std::vector<double> dds, listener, wake, inputs, compute, publish;
  static std::string summary(const char* name, const std::vector<double>& v) {
    if (v.empty()) return {};
    return fmt::format(" {} {:.0f}/{:.0f}", name, *percentile(v, 50), *percentile(v, 90));
  }
  std::string text() const {
    return summary("tick transport", dds) + summary("listener", listener) + summary("main-thread wake", wake) +
           summary("wait for plans/reference", inputs) + summary("solve+plant", compute) +
           summary("publish", publish);
  }
};

class AgentError : public std::runtime_error {
 public:
  AgentError(int code, const std::string& what) : std::runtime_error(what), code(code) {}
  int code;
};

class Agent {
 public:
  Agent(const Options& opt, Wakeup& wakeup, SignalWatcher& signals)
      : opt_(opt),
        wakeup_(wakeup),
        signals_(signals),
        mission_in_(wakeup),
        obstacles_in_(wakeup),
        tick_in_(wakeup),
        reference_in_(wakeup),
        plan_in_(wakeup),
        plan_listener_(wakeup),
        telemetry_listener_(wakeup) {}

  ~Agent() {
    // No listener may step this agent any more (the members it uses go first).
    wakeup_.setInlineHandler(nullptr);
    // A last status (FAILED / DONE) reaches the ground station before the participant goes.
    if (status_writer_) status_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0.5));
    wakeup_.releaseWork();
  }
  int run();

 private:
  // Set-up.
  void createBaseEntities();
  void startMission();
  bool ready();
  // Everything that arrived since the last call.
  void pump();
  void handleMission(const msg::Mission& m);
  // A neighbour's plan, from skein_plan (direct) or from a tick (relayed); both stamps are this
  // host's system clock (0: unknown).
  void handlePlan(const msg::UavPlan& m, std::int64_t source_ns, std::int64_t reception_ns);
  bool relayed() const { return mission_.run.plan_exchange == PlanExchange::kRelayed; }
  void invalid(const std::string& topic, int sender, const std::string& why);
  // Waits (pumping) until pred() holds, the deadline passes or the run must end.
  template <typename Pred>
  bool waitFor(Pred pred, std::optional<Clock::time_point> deadline);
  bool mustEnd() const;
  void checkEnd();
  // One control period.
  void step(std::int64_t k);
  // Lockstep: everything step k needs is here (tick, obstacle revision, reference, plans k-1).
  bool stepReady(std::int64_t k) const;
  bool allPlansSeen(std::int64_t k) const;
  void runStep(std::int64_t k);  // step(k) with the lockstep bookkeeping
  // In a reader listener with the work lock (Wakeup): steps when the step is ready, so the
  // lockstep hot path has no hop to the main thread. True when the main thread must look.
  bool inlineWork();
  void runLockstep();
  void runRealtime();
  void publishStatus(msg::AgentState state, const std::string& reason = {});
  void flush();

  Options opt_;
  Wakeup& wakeup_;
  SignalWatcher& signals_;
  std::uint64_t wake_seen_ = 0;

  // Listeners outlive the participant (declared before it).
  Inbox<msg::Mission> mission_in_;
  Inbox<msg::ObstacleMap> obstacles_in_;
  Inbox<msg::StepTick> tick_in_;
  Inbox<msg::ReferenceWindow> reference_in_;
  Inbox<msg::UavPlan> plan_in_;
  WriterListener plan_listener_;
  WriterListener telemetry_listener_;
  std::unique_ptr<Participant> dds_;
  fdds::Topic* plan_topic_ = nullptr;
  fdds::Topic* telemetry_topic_ = nullptr;
  fdds::DataWriter* status_writer_ = nullptr;
  fdds::DataWriter* plan_writer_ = nullptr;
  fdds::DataWriter* telemetry_writer_ = nullptr;
  fdds::DataReader* mission_reader_ = nullptr;
  fdds::DataReader* obstacles_reader_ = nullptr;
  fdds::DataReader* tick_reader_ = nullptr;
  fdds::DataReader* reference_reader_ = nullptr;
  fdds::DataReader* plan_reader_ = nullptr;

  bool have_mission_ = false;
  MissionInfo mission_;
  const UavSpec* me_ = nullptr;
  std::unique_ptr<UavAgentCore> core_;
  std::unique_ptr<ReferenceTrajectory> reference_;
  std::vector<ReferencePoint> window_;

  // Received, not yet looked at: in arrival order, with the writer of each.
  std::vector<std::pair<fdds::InstanceHandle_t, msg::ObstacleMap>> early_obstacles_;
  std::vector<Obstacle> obstacles_;
  std::uint32_t obstacle_revision_ = 0;
  bool have_obstacles_ = false;
  std::map<std::int64_t, std::uint32_t> ticks_;  // lockstep: step -> obstacle revision
  struct TickArrival {
    std::int64_t source_ns, reception_ns, queued_ns, picked_ns;
  };
  std::map<std::int64_t, TickArrival> tick_arrivals_;
  StepTimes times_;
  std::optional<std::string> stop_reason_;
  std::map<std::int64_t, std::vector<ReferencePoint>> references_;
  std::vector<NeighbourPlan> pending_;      // received, not yet handed to the core
  std::map<int, std::int64_t> seen_;        // highest stamp seen per sender
  std::set<std::string> logged_;            // "topic:sender" already logged as invalid
  std::set<std::uint64_t> ignored_missions_;
  AgentCounters counters_;
  LatencyHistogram delivery_{msg::DELIVERY_BUCKETS};  // neighbours' plans: reception - source
  bool lockstep_running_ = false;  // listeners may step (inlineWork)
  std::int64_t inline_steps_ = 0;
  std::int64_t next_step_ = 0;
  bool ground_alive_seen_ = false;
  std::optional<Clock::time_point> ground_unalive_since_;  // liveliness lost, not regained
  bool ground_lost_ = false;
  bool ground_heartbeats_ = false;
  std::string lost_why_;
  Clock::time_point ground_heard_ = Clock::now();
  msg::AgentState state_ = msg::AGENT_WAITING_MISSION;
  std::string state_reason_;
  Clock::time_point status_sent_ = Clock::now();
};

int Agent::run() {
  wakeup_.holdWork();
  wakeup_.setInlineHandler([this] { return inlineWork(); });
  createBaseEntities();
  publishStatus(msg::AGENT_WAITING_MISSION);
  spdlog::info("waiting for a mission on domain {} ({}, {})", opt_.domain, opt_.dds_file,
               opt_.qos_file);
  waitFor([&] { return have_mission_; }, std::nullopt);
  checkEnd();
  startMission();
  const auto t_ready = Clock::now();
  waitFor([&] { return ready(); }, std::nullopt);
  checkEnd();
  publishStatus(msg::AGENT_READY);
  if (relayed())
    spdlog::info("ready in {:.2f} s (plans relayed by the ground station)",
                 std::chrono::duration<double>(Clock::now() - t_ready).count());
  else
    spdlog::info("ready: {} peers matched in {:.2f} s", mission_.uavs.size() - 1,
                 std::chrono::duration<double>(Clock::now() - t_ready).count());
  if (mission_.run.realtime)
    runRealtime();
  else
    runLockstep();
  flush();
  publishStatus(msg::AGENT_DONE);
  spdlog::info("mission {} done: {} steps, {} plans dropped by the model, {} missing, {} invalid samples; "
               "plan delivery latency p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us over {} plans",
               mission_.run.mission_id, mission_.steps, counters_.dropped_plans,
               counters_.missing_plans, counters_.invalid_samples, delivery_.percentile(50),
               delivery_.percentile(99), delivery_.maxUs(), delivery_.count());
  return kExitOk;
}

void Agent::createBaseEntities() {
  dds_ = std::make_unique<Participant>(opt_.domain, opt_.dds_file);
  auto* mission_t = dds_->topic<msg::MissionPubSubType>(kMissionTopic);
  auto* obstacles_t = dds_->topic<msg::ObstacleMapPubSubType>(kObstaclesTopic);
  auto* tick_t = dds_->topic<msg::StepTickPubSubType>(kTickTopic);
  auto* reference_t = dds_->topic<msg::ReferenceWindowPubSubType>(kReferenceTopic);
  auto* status_t = dds_->topic<msg::AgentStatusPubSubType>(kStatusTopic);
  plan_topic_ = dds_->topic<msg::UavPlanPubSubType>(kPlanTopic);
  telemetry_topic_ = dds_->topic<msg::UavTelemetryPubSubType>(kTelemetryTopic);
  status_writer_ = dds_->writer(status_t, kStatusProfile);
  mission_reader_ = dds_->reader(mission_t, kMissionProfile, &mission_in_);
  obstacles_reader_ = dds_->reader(obstacles_t, kObstaclesProfile, &obstacles_in_);
  tick_reader_ = dds_->reader(tick_t, kTickProfile, &tick_in_);
  reference_reader_ = dds_->reader(reference_t, kReferenceProfile, &reference_in_);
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
  // Relayed plans come with the ticks: no plan endpoints, so nothing to match between agents
  // (N (N - 1) fewer endpoint pairs at start-up).
  if (!relayed()) {
    plan_reader_ = dds_->reader(plan_topic_, kPlanProfile, &plan_in_,
                                [&](fdds::DataReaderQos& q) { lifespan(q.lifespan().duration); });
    plan_writer_ = dds_->writer(plan_topic_, kPlanProfile, &plan_listener_,
                                [&](fdds::DataWriterQos& q) { lifespan(q.lifespan().duration); });
  }
  telemetry_writer_ = dds_->writer(telemetry_topic_, kTelemetryProfile, &telemetry_listener_);

  // The emulated communication model of the --qos file, read as skein-ground and skein-sim read it.
  DelayModelParams delay = delayModelFromQosFile(opt_.qos_file);
  if (mission_.run.delay_seed_override) delay.seed = mission_.run.delay.seed;
  const DelayModelParams& g = mission_.run.delay;
  if (delay.min_steps != g.min_steps || delay.max_steps != g.max_steps ||
      delay.drop_probability != g.drop_probability || delay.seed != g.seed)
    spdlog::warn("this agent's delay model (--qos {}: d {}..{}, drop {}, seed {}) differs from the "
                 "ground station's ({}: d {}..{}, drop {}, seed {})",
                 opt_.qos_file, delay.min_steps, delay.max_steps, delay.drop_probability, delay.seed,
                 mission_.run.qos_profile, g.min_steps, g.max_steps, g.drop_probability, g.seed);
  core_ = std::make_unique<UavAgentCore>(me_->id, me_->offset, me_->initial, mission_.controller,
                                         DelayModel(delay));
  reference_ = std::make_unique<ReferenceTrajectory>(mission_.reference);
  spdlog::info("mission {} ({}): {} UAVs, {} steps of {} s, {} clock{}, plans {}, delay d {}..{} drop {} seed {}",
               mission_.run.mission_id, mission_.scenario, mission_.uavs.size(), mission_.steps,
               mission_.controller.dt_s, mission_.run.realtime ? "realtime" : "lockstep",
               mission_.run.realtime ? fmt::format(" x{}", scale) : std::string(),
               planExchangeName(mission_.run.plan_exchange), delay.min_steps,
               delay.max_steps, delay.drop_probability, delay.seed);
  publishStatus(msg::AGENT_PREPARING);
}

bool Agent::ready() {
  const int peers = relayed() ? 0 : static_cast<int>(mission_.uavs.size()) - 1;
  const bool ok = have_obstacles_ && obstacle_revision_ >= mission_.run.obstacle_revision &&
                  plan_listener_.remoteReaders(plan_writer_) >= peers &&
                  plan_in_.remoteWriters(plan_reader_) >= peers &&
                  tick_in_.remoteWriters(tick_reader_) >= 1 &&
                  reference_in_.remoteWriters(reference_reader_) >= 1 &&
                  telemetry_listener_.remoteReaders(telemetry_writer_) >= 1;
  // Keep the ground station informed of the progress of matching (it names who is missing).
  static int last_w = -1, last_r = -1;
  static std::string last_why;
  const int w = plan_in_.remoteWriters(plan_reader_), r = plan_listener_.remoteReaders(plan_writer_);
  std::string why;
  if (!ok) {
    if (!have_obstacles_ || obstacle_revision_ < mission_.run.obstacle_revision)
      why += fmt::format(" obstacle map revision {} (holds {})", mission_.run.obstacle_revision,
                         have_obstacles_ ? std::to_string(obstacle_revision_) : std::string("none"));
    if (tick_in_.remoteWriters(tick_reader_) < 1) why += " tick writer";
    if (reference_in_.remoteWriters(reference_reader_) < 1) why += " reference writer";
    if (telemetry_listener_.remoteReaders(telemetry_writer_) < 1) why += " telemetry reader";
    if (w < peers || r < peers) why += " plan endpoints";
    if (!why.empty()) why = "waiting for:" + why;
  }
  if (!ok && (w != last_w || r != last_r || why != last_why)) {
    last_w = w;
    last_r = r;
    last_why = why;
    publishStatus(msg::AGENT_PREPARING, why);
  }
  return ok;
}

void Agent::invalid(const std::string& topic, int sender, const std::string& why) {
  ++counters_.invalid_samples;
  if (logged_.insert(topic + ":" + std::to_string(sender)).second)
    spdlog::warn("dropped an invalid {} sample{}: {} (further ones from this sender are counted, "
                 "not logged)",
                 topic, sender >= 0 ? fmt::format(" from UAV {}", sender) : std::string(), why);
}

void Agent::handleMission(const msg::Mission& m) {
  if (have_mission_) {
    if (m.run_id() == mission_.run.run_id) {
      if (mission_.run.start_time_ns == 0 && m.start_time_ns() > 0)
        mission_.run.start_time_ns = m.start_time_ns();
    } else if (ignored_missions_.insert(m.run_id()).second) {
      spdlog::warn("ignoring mission '{}': already flying mission '{}'", m.mission_id().to_string(),
                   mission_.run.mission_id);
    }
    return;
  }
  MissionInfo info;
  const std::string bad = fromMission(m, info);
  if (!bad.empty()) {
    invalid("mission", -1, bad);
    return;
  }
  const UavSpec* me = info.find(opt_.id);
  if (!me) {
    const std::string why = fmt::format("UAV id {} is not in mission '{}' (its UAV ids: {})", opt_.id,
                                        info.run.mission_id, info.rosterText());
    publishStatus(msg::AGENT_FAILED, why);
    throw AgentError(kExitBadInput, why);
  }
  mission_ = std::move(info);
  me_ = mission_.find(opt_.id);
  have_mission_ = true;
  ground_heard_ = Clock::now();
}

void Agent::handlePlan(const msg::UavPlan& m, std::int64_t source_ns, std::int64_t reception_ns) {
  if (m.run_id() != mission_.run.run_id) return;  // another run's
  const int sender = m.id();
  if (sender == opt_.id) return;  // our own, through the participant's own reader or a tick
  // Both stamps are this host's system clock (writer and reader on one machine).
  if (source_ns > 0 && reception_ns >= source_ns)
    delivery_.add(static_cast<double>(reception_ns - source_ns) * 1e-3);
  if (!mission_.find(sender)) {
    invalid("plan", sender, fmt::format("UAV {} is not in the mission", sender));
    return;
  }
  NeighbourPlan plan;
  std::string bad = fromPlan(m, mission_.controller.planSteps(), plan);
  if (bad.empty() && plan.step >= mission_.steps)
    bad = fmt::format("step {} beyond the mission's {} steps", plan.step, mission_.steps);
  if (!bad.empty()) {
    invalid("plan", sender, bad);
    return;
  }
  auto [it, inserted] = seen_.emplace(sender, plan.step);
  if (!inserted) it->second = std::max(it->second, plan.step);
  pending_.push_back(plan);
}

void Agent::pump() {
  for (auto& item : mission_in_.drain()) handleMission(item.sample);
  // Obstacle maps: each sample on its own (a bad one must not hide a good one); the newest valid
  // revision wins. Maps that came before the mission wait for it.
  for (auto& item : obstacles_in_.drain()) early_obstacles_.emplace_back(item.publication, std::move(item.sample));
  if (!have_mission_ && early_obstacles_.size() > 64) {
    // Before a mission only each writer's newest map matters; a writer that floods the topic
    // must not push the ground station's (durable, sent once) map out.
    std::vector<std::pair<fdds::InstanceHandle_t, msg::ObstacleMap>> newest;
    for (auto it = early_obstacles_.rbegin(); it != early_obstacles_.rend(); ++it)
      if (std::none_of(newest.begin(), newest.end(), [&](const auto& n) { return n.first == it->first; }))
        newest.push_back(std::move(*it));
    early_obstacles_.assign(std::make_move_iterator(newest.rbegin()), std::make_move_iterator(newest.rend()));
  }
  if (have_mission_) {
    for (const auto& [writer, map] : early_obstacles_) {
      if (map.run_id() != mission_.run.run_id) continue;
      std::vector<Obstacle> obstacles;
      const std::string bad = fromObstacleMap(map, obstacles);
      if (!bad.empty()) {
        invalid("obstacles", -1, bad);
      } else if (!have_obstacles_ || map.revision() > obstacle_revision_) {
        if (have_obstacles_)
          spdlog::info("obstacle map revision {}: {} obstacles (from step {})", map.revision(), obstacles.size(),
                       next_step_);
        obstacles_ = std::move(obstacles);
        obstacle_revision_ = map.revision();
        have_obstacles_ = true;
      }
    }
    early_obstacles_.clear();
    for (auto& item : tick_in_.drain()) {
      const auto& t = item.sample;
      if (t.run_id() != mission_.run.run_id) continue;
      ground_heard_ = Clock::now();  // every tick is a sign of life (step -1: only that)
      if (state_ == msg::AGENT_RUNNING || state_ == msg::AGENT_READY) ground_heartbeats_ = true;
      if (t.stop()) {
        if (!stop_reason_) stop_reason_ = t.reason().to_string();
      } else if (t.step() >= next_step_) {
        ticks_[t.step()] = t.obstacle_revision();
        tick_arrivals_[t.step()] = {item.source_ns, item.reception_ns, item.queued_ns, systemNowNs()};
        // Relayed: every UAV's plan of step k-1, from the moment its UAV sent its telemetry.
        for (const msg::UavPlan& p : t.plans()) handlePlan(p, p.sent_ns(), item.reception_ns);
        if (!t.reference().empty()) {  // lockstep: the step's reference rides on its tick
          msg::ReferenceWindow w;
          w.run_id(t.run_id());
          w.step(t.step());
          w.points(t.reference());
          std::vector<ReferencePoint> window;
          const std::string bad = fromReferenceWindow(w, mission_.controller.horizon, window);
          if (bad.empty())
            references_[t.step()] = std::move(window);
          else
            invalid("tick", -1, bad);
        }
      }
    }
    for (auto& item : reference_in_.drain()) {
      const auto& r = item.sample;
      if (r.run_id() != mission_.run.run_id || r.step() < next_step_) continue;
      std::vector<ReferencePoint> window;
      const std::string bad = fromReferenceWindow(r, mission_.controller.horizon, window);
      if (!bad.empty()) {
        invalid("reference", -1, bad);
        continue;
      }
      references_.emplace(r.step(), std::move(window));  // never replaces the tick's
    }
    if (plan_reader_)
      for (auto& item : plan_in_.drain()) handlePlan(item.sample, item.source_ns, item.reception_ns);
  }
  // The ground station's liveliness, through its tick writer, and its heartbeats.
  // Once its heartbeats count, only their silence (heartbeat_timeout_s) decides: a lease of 2 s
  // also "ends" when this agent itself was paused or starved, and that is not a lost ground.
  // Before that, lost liveliness counts only if it is not regained within heartbeat_timeout_s
  // (50 agents starting on 2 cores starve the ground station's announcements for seconds).
  const auto now = Clock::now();
  for (const LivelinessEvent& e : tick_in_.drainLiveliness()) {
    if (e.alive_count > 0) {
      ground_alive_seen_ = true;
      ground_unalive_since_.reset();
    } else if (ground_alive_seen_ && !ground_unalive_since_) {
      ground_unalive_since_ = now;
    }
  }
  if (ground_unalive_since_ && have_mission_ && !ground_lost_ && !ground_heartbeats_ &&
      now - *ground_unalive_since_ > std::chrono::duration<double>(mission_.run.heartbeat_timeout_s)) {
    ground_lost_ = true;
    lost_why_ = "its DDS liveliness ended";
  }
  // Its silence counts once its ticks reach us (before that, matching may still be going on).
  if (ground_heartbeats_ && !ground_lost_ &&
      now - ground_heard_ > std::chrono::duration<double>(mission_.run.heartbeat_timeout_s)) {
    ground_lost_ = true;
    lost_why_ = fmt::format("not heard from for {} s", mission_.run.heartbeat_timeout_s);
  }
  // Our own heartbeat.
  const double beat_s = have_mission_ ? mission_.run.heartbeat_timeout_s / 6 : 0.5;
  if (now - status_sent_ > std::chrono::duration<double>(beat_s)) publishStatus(state_, state_reason_);
}

bool Agent::mustEnd() const {
  return signals_.stopSignal() != 0 || stop_reason_.has_value() || ground_lost_;
}

void Agent::checkEnd() {
  if (signals_.stopSignal() != 0) {
    const char* name = signals_.stopSignal() == SIGINT ? "SIGINT" : "SIGTERM";
    spdlog::info("stopped by {} at step {}", name, next_step_);
    publishStatus(msg::AGENT_FAILED, fmt::format("stopped by {} at step {}", name, next_step_));
    throw AgentError(kExitOk, "");
  }
  if (stop_reason_) {
    // The stop that follows the last step is the normal end: the caller goes on to flush() and
    // the final status (DONE, with the delivery latencies). Throwing here when the stop tick was
    // pumped together with the last step skipped both.
    if (have_mission_ && next_step_ >= mission_.steps) return;
    spdlog::warn("the ground station stopped the run at step {}: {}", next_step_, *stop_reason_);
    throw AgentError(kExitAborted, "");
  }
  if (ground_lost_) {
    publishStatus(msg::AGENT_FAILED, "ground station lost");
    throw AgentError(kExitGroundLost,
                     fmt::format("lost the ground station ({}) at step {}", lost_why_, next_step_));
  }
}

template <typename Pred>
bool Agent::waitFor(Pred pred, std::optional<Clock::time_point> deadline) {
  for (;;) {
    pump();
    if (pred()) return true;
    if (mustEnd()) return false;
    const auto now = Clock::now();
    if (deadline && now >= *deadline) return false;
    auto until = now + std::chrono::milliseconds(200);
    if (deadline && *deadline < until) until = *deadline;
    wakeup_.waitUntil(wake_seen_, until);
  }
}

void Agent::step(std::int64_t k) {
  // Plans stamped <= k-1, in a fixed order; the rest wait for a later step.
  std::vector<NeighbourPlan> now, later;
  for (NeighbourPlan& p : pending_) (p.step <= k - 1 ? now : later).push_back(std::move(p));
  pending_ = std::move(later);
  std::sort(now.begin(), now.end(), [](const NeighbourPlan& a, const NeighbourPlan& b) {
    return a.id != b.id ? a.id < b.id : a.step < b.step;
  });
  for (const NeighbourPlan& p : now) {
    std::string why;
    if (core_->receivePlan(p, &why) == PlanReceipt::kInvalid) invalid("plan", p.id, why);
  }
  const auto ref = references_.find(k);
  if (ref != references_.end()) {
    window_ = ref->second;
  } else {
    reference_->window(k, mission_.controller.horizon, mission_.controller.dt_s, window_);
    ++counters_.local_references;
  }
  const std::int64_t t0 = systemNowNs();
  const StepRecord& rec = core_->step(k, window_, obstacles_);
  const std::int64_t t1 = systemNowNs();
  counters_.solver_failures = static_cast<std::uint64_t>(core_->counters().solver_failures);
  counters_.dropped_plans = static_cast<std::uint64_t>(core_->counters().dropped_plans);

  // Telemetry first: in lockstep it is what the ground station waits for before the next tick
  // (a neighbour that gets that tick before this plan waits for the plan: nothing changes).
  // It carries the plan too (relayed runs: the only way the plan leaves this agent).
  msg::UavTelemetry tele = toTelemetry(mission_.run.run_id, rec, counters_, core_->plan());
  if (telemetry_writer_->write(&tele) != true) spdlog::warn("step {}: writing the telemetry failed", k);
  if (plan_writer_) {
    msg::UavPlan plan = toPlan(mission_.run.run_id, core_->plan(), systemNowNs());
    if (plan_writer_->write(&plan) != true) spdlog::warn("step {}: writing the plan failed", k);
  }
  times_.compute.push_back((t1 - t0) * 1e-3);
  times_.publish.push_back((systemNowNs() - t1) * 1e-3);

  next_step_ = k + 1;
  references_.erase(references_.begin(), references_.upper_bound(k));
  ticks_.erase(ticks_.begin(), ticks_.upper_bound(k));
}

bool Agent::allPlansSeen(std::int64_t k) const {
  for (const UavSpec& u : mission_.uavs) {
    if (u.id == opt_.id) continue;
    const auto it = seen_.find(u.id);
    if (it == seen_.end() || it->second < k - 1) return false;
  }
  return true;
}

bool Agent::stepReady(std::int64_t k) const {
  const auto tick = ticks_.find(k);
  return tick != ticks_.end() && have_obstacles_ && obstacle_revision_ >= tick->second &&
         references_.count(k) > 0 && (k == 0 || allPlansSeen(k));
}

void Agent::runStep(std::int64_t k) {
  if (k == 0) publishStatus(msg::AGENT_RUNNING);
  const std::int64_t inputs_ns = systemNowNs();
  step(k);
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

bool Agent::inlineWork() {
  if (!lockstep_running_) return true;  // start-up and the end: the main thread does it all
  try {
    pump();
    if (mustEnd() || next_step_ >= mission_.steps) return true;
    if (stepReady(next_step_)) {
      runStep(next_step_);
      ++inline_steps_;
      return next_step_ >= mission_.steps;
    }
    // Relayed plans come with the tick: one missing from it never comes, so the main thread
    // (which flies without it, counted) must look now.
    if (relayed() && ticks_.count(next_step_) > 0 && !allPlansSeen(next_step_)) return true;
    // Not ready (a plan or the obstacle map still on its way): the sample that completes it
    // steps here. The main thread's timeouts start when its next poll (<= 0.2 s) sees the tick.
    return false;
  } catch (...) {
    // The main thread meets the same problem on its own path; stop stepping here.
    lockstep_running_ = false;
    return true;
  }
}

void Agent::runLockstep() {
  const auto timeout = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(mission_.run.plan_timeout_s));
  std::int64_t missing_logged = 0;
  lockstep_running_ = true;  // from now on a listener steps as soon as a step is ready
  while (next_step_ < mission_.steps) {
    const std::int64_t k = next_step_;
    auto moved = [&] { return next_step_ != k; };  // a listener did step k meanwhile
    waitFor([&] { return moved() || ticks_.count(k) > 0; }, std::nullopt);
    checkEnd();
    if (moved()) continue;
    const std::uint32_t revision = ticks_[k];
    const auto deadline = Clock::now() + timeout;
    if (!waitFor([&] { return moved() || (have_obstacles_ && obstacle_revision_ >= revision); }, deadline)) {
      checkEnd();
      spdlog::warn("step {}: obstacle map revision {} not received in time, flying with revision {}", k,
                   revision, obstacle_revision_);
    }
    if (moved()) continue;
    waitFor([&] { return moved() || references_.count(k) > 0; }, deadline);
    checkEnd();
    if (moved()) continue;
    // Relayed plans all come with the tick: one missing now never comes, so do not wait for it.
    if (k > 0 && !waitFor([&] { return moved() || allPlansSeen(k); }, relayed() ? Clock::now() : deadline)) {
      checkEnd();
      std::string who;
      for (const UavSpec& u : mission_.uavs) {
        const auto it = seen_.find(u.id);
        if (u.id == opt_.id || (it != seen_.end() && it->second >= k - 1)) continue;
        ++counters_.missing_plans;
        who += (who.empty() ? "" : ", ") + std::to_string(u.id);
      }
      if (missing_logged++ < 5)
        spdlog::warn("step {}: no plan stamped {} from UAV {} {}: flying without it "
                     "(the run is no longer equivalent to skein-sim)",
                     k, k - 1, who,
                     relayed() ? std::string("in the tick") : fmt::format("within {} s", mission_.run.plan_timeout_s));
    }
    if (moved()) continue;
    runStep(k);
  }
  lockstep_running_ = false;
  spdlog::info("lockstep step times, median/p90 in us:{}; {} of {} steps run in the DDS receive thread",
               times_.text(), inline_steps_, mission_.steps);
}

void Agent::runRealtime() {
  waitFor([&] { return mission_.run.start_time_ns > 0; }, std::nullopt);
  checkEnd();
  publishStatus(msg::AGENT_RUNNING);
  using SysClock = std::chrono::system_clock;
  const double period_s = mission_.controller.dt_s / mission_.run.time_scale;
  const auto start = SysClock::time_point(std::chrono::nanoseconds(mission_.run.start_time_ns));
  const double lead_s = std::chrono::duration<double>(start - SysClock::now()).count();
  spdlog::info("realtime: step 0 in {:.2f} s, a step every {:.3f} s", lead_s, period_s);
  for (std::int64_t k = 0; k < mission_.steps; ++k) {
    const auto t_k = start + std::chrono::duration_cast<SysClock::duration>(
                                 std::chrono::duration<double>(period_s * static_cast<double>(k)));
    // Sleep until t_k, taking in whatever arrives meanwhile.
    for (;;) {
      pump();
      checkEnd();
      const auto now = SysClock::now();
      if (now >= t_k) break;
      const auto steady_deadline = Clock::now() + (t_k - now);
      wakeup_.waitUntil(wake_seen_, std::min(steady_deadline, Clock::now() + std::chrono::milliseconds(200)));
    }
    if (SysClock::now() - t_k > std::chrono::duration<double>(period_s / 2)) ++counters_.late_steps;
    step(k);
  }
}

void Agent::flush() {
  // The ground station sends the stop tick once it holds every UAV's last telemetry, which each
  // UAV sent after using our last plans: then nothing we wrote is still needed.
  waitFor([&] { return stop_reason_.has_value(); }, Clock::now() + std::chrono::seconds(10));
  if (!stop_reason_ && telemetry_writer_ &&
      telemetry_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2.0)) != ReturnCode_t::RETCODE_OK)
    spdlog::warn("no stop from the ground station, and it did not acknowledge the last telemetry");
}

void Agent::publishStatus(msg::AgentState state, const std::string& reason) {
  if (!status_writer_) return;
  state_ = state;
  state_reason_ = reason;
  status_sent_ = Clock::now();
  static const std::string host = hostName();
  msg::AgentStatus s;
  s.id(opt_.id);
  s.run_id(have_mission_ ? mission_.run.run_id : 0);
  s.state(state);
  s.step(next_step_ - 1);
  s.pid(static_cast<std::int32_t>(getpid()));
  s.host(host.substr(0, 64).c_str());
  s.plan_writers_matched(plan_in_.remoteWriters(plan_reader_));
  s.plan_readers_matched(plan_listener_.remoteReaders(plan_writer_));
  s.reason(reason.substr(0, 128).c_str());
  if (delivery_.count() > 0) s.plan_delivery_histogram(delivery_.counts());
  s.plan_delivery_count(delivery_.count());
  s.plan_delivery_max_us(delivery_.maxUs());
  status_writer_->write(&s);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skein-agent: one UAV of a distributed Skein run (Fast DDS). It waits for the ground "
               "station's mission, then flies it."};
  Options opt;
  app.add_option("--id", opt.id, "This UAV's id (as in the scenario's uavs)")->required()->check(CLI::NonNegativeNumber);
  app.add_option("--domain", opt.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 231));
  app.add_option("--dds", opt.dds_file, "Fast DDS participant profile file (default deploy/dds/loopback.xml)");
  app.add_option("--qos", opt.qos_file, "QoS profile file: the communication model (default deploy/qos/ideal.xml)");
  app.add_flag("--quiet,-q", opt.quiet, "Only print warnings and errors");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern(fmt::format("[%H:%M:%S.%e] [%^%l%$] uav {}: %v", opt.id));
  if (opt.quiet) spdlog::set_level(spdlog::level::warn);

  Wakeup wakeup;
  SignalWatcher signals(wakeup, false);  // before any other thread
  try {
    if (opt.dds_file.empty()) opt.dds_file = findDeployFile("dds/loopback.xml");
    if (opt.qos_file.empty()) opt.qos_file = findDeployFile("qos/ideal.xml");
    loadProfileFile(opt.dds_file, "--dds");
    loadQosFiles(opt.qos_file);
    checkQosProfiles(opt.qos_file);
    delayModelFromQosFile(opt.qos_file);  // the profile's delay model is valid
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  }
  try {
    Agent agent(opt, wakeup, signals);
    return agent.run();
  } catch (const AgentError& e) {
    if (e.what()[0] != '\0') spdlog::error("{}", e.what());
    return e.code;
  } catch (const DdsError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitFailed;
  }
}
