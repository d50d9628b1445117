#include "ground_station.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "ground_spawn.hpp"
#include "skein/dds/context.hpp"
#include "skein/dds/convert.hpp"
#include "skein/dds/latency.hpp"
#include "skein/dds/topics.hpp"
#include "skein/percentile.hpp"
#include "skein/run_output.hpp"
#include "skeinPubSubTypes.h"

namespace skein::ground {

namespace {

using namespace skein::dds;
using Clock = std::chrono::steady_clock;
using SysClock = std::chrono::system_clock;
using eprosima::fastrtps::types::ReturnCode_t;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string joinIds(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s;
}

const char* stateName(msg::AgentState s) {
  switch (s) {
    case msg::AGENT_WAITING_MISSION: return "waiting for the mission";
    case msg::AGENT_PREPARING: return "matching its peers";
    case msg::AGENT_READY: return "ready";
    case msg::AGENT_RUNNING: return "running";
    case msg::AGENT_DONE: return "done";
    case msg::AGENT_FAILED: return "failed";
  }
  return "?";
}

std::uint64_t newRunId() {
  std::random_device rd;
  std::uint64_t id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  id ^= static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
  id ^= static_cast<std::uint64_t>(getpid()) << 17;
  return id == 0 ? 1 : id;
}

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "host";
  return buf;
}

}  // namespace

struct GroundStation::Impl {
  struct Uav {
    int id = 0;
    bool appeared = false;
    msg::AgentState state = msg::AGENT_WAITING_MISSION;
    std::string reason;
    int pid = 0;
    std::string host;
    int plan_writers = 0, plan_readers = 0;
    std::int64_t last_step = -1;
    std::int64_t received = 0;
    std::vector<char> got;
    AgentCounters counters;
    Clock::time_point heard;  // last status or telemetry
    // Its plan delivery latencies (histogram of its latest status; see LatencyHistogram).
    std::vector<std::uint32_t> delivery_counts;
    std::uint64_t delivery_count = 0;
    double delivery_max_us = 0;
  };

  const GroundOptions& opt;
  Scenario sc;
  Wakeup& wakeup;
  SignalWatcher& signals;
  AgentProcesses* children;
  std::uint64_t wake_seen = 0;
  Clock::time_point t0 = Clock::now();

  // Listeners outlive the participant (declared before it).
  Inbox<msg::UavTelemetry> telemetry_in;
  Inbox<msg::AgentStatus> status_in;
  WriterListener obstacles_l, tick_l, reference_l, mission_l;
  std::unique_ptr<Participant> dds;
  fdds::DataWriter* mission_w = nullptr;
  fdds::DataWriter* obstacles_w = nullptr;
  fdds::DataWriter* tick_w = nullptr;
  fdds::DataWriter* reference_w = nullptr;
  fdds::DataReader* telemetry_r = nullptr;
  fdds::DataReader* status_r = nullptr;

  RunSettings run;
  msg::Mission mission;
  ReferenceTrajectory reference;
  std::vector<ReferencePoint> window;
  std::map<int, std::size_t> index;  // UAV id -> roster index
  std::vector<Uav> uavs;
  std::map<fdds::InstanceHandle_t, int> status_writers;  // writer handle -> UAV id
  std::vector<StepRecord> records;
  // Relayed plans: per roster index, the plan of the UAV's telemetry of the step in flight (tick
  // k carries those of step k - 1).
  std::vector<msg::UavPlan> relay;
  std::uint64_t invalid_samples = 0;
  std::map<std::string, std::uint64_t> invalid_by_source;  // "topic:sender id" (-1: none); the first is logged
  std::uint32_t obstacle_revision = 1;
  std::size_t next_update = 0;
  std::optional<std::string> failure;
  GroundResult result;
  Clock::time_point tick_sent = Clock::now();
  Clock::time_point reaped = Clock::now();
  bool running = false;  // every agent was ready; the steps are going on
  // Lockstep: the step whose tick is out, and when it went out. While lockstep_active, the
  // telemetry listener (Wakeup's inline handler) publishes the next tick itself as soon as the
  // last telemetry of the step is in: no hop to the main thread on the hot path.
  bool lockstep_active = false;
  std::int64_t cur_step = -1;
  Clock::time_point t_tick;
  ProgressLine* progress = nullptr;

  Impl(const GroundOptions& o, const Scenario& s, Wakeup& w, SignalWatcher& sig, AgentProcesses* c)
      : opt(o),
        sc(s),
        wakeup(w),
        signals(sig),
        children(c),
        telemetry_in(w),
        status_in(w),
        obstacles_l(w),
        tick_l(w),
        reference_l(w),
        mission_l(w),
        reference(s.reference) {
    for (const UavSpec& u : sc.uavs) {
      index[u.id] = uavs.size();
      Uav v;
      v.id = u.id;
      v.got.assign(static_cast<std::size_t>(sc.steps()), 0);
      uavs.push_back(std::move(v));
    }
    relay.resize(uavs.size());
    for (msg::UavPlan& p : relay) p.step(-1);  // none yet
  }

  std::int64_t steps() const { return sc.steps(); }
  bool owes(const Uav& u) const { return u.received < steps(); }

  void fail(const std::string& why, int lost_id = -1) {
    if (failure) return;  // the first problem is the reason; what follows is its consequence
    if (lost_id >= 0 &&
        std::find(result.lost_ids.begin(), result.lost_ids.end(), lost_id) == result.lost_ids.end())
      result.lost_ids.push_back(lost_id);
    failure = why;
    spdlog::error("{}", why);
  }

  void invalid(const std::string& topic, int sender, const std::string& why) {
    ++invalid_samples;
    if (++invalid_by_source[topic + ":" + std::to_string(sender)] == 1)
      spdlog::warn("dropped an invalid {} sample{}: {} (further ones from this sender are counted, "
                   "not logged)",
                   topic, sender >= 0 ? fmt::format(" from UAV {}", sender) : std::string(), why);
  }

  void setup() {
    run.run_id = newRunId();
    run.mission_id = fmt::format("{}-{}-{}", sc.name, hostName(), getpid()).substr(0, 64);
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

  void pump() {
    for (auto& item : status_in.drain()) {
      const msg::AgentStatus& s = item.sample;
      const auto it = index.find(s.id());
      if (it == index.end()) continue;  // not one of ours
      if (s.run_id() != 0 && s.run_id() != run.run_id) continue;  // another run's agent
      Uav& u = uavs[it->second];
      if (!u.appeared) spdlog::info("UAV {} appeared (pid {} on {})", u.id, s.pid(), s.host().to_string());
      u.appeared = true;
      u.heard = Clock::now();
      status_writers[item.publication] = u.id;
      u.pid = s.pid();
      u.host = s.host().to_string();
      u.plan_writers = s.plan_writers_matched();
      u.plan_readers = s.plan_readers_matched();
      if (s.plan_delivery_count() > 0 && s.plan_delivery_count() >= u.delivery_count) {
        u.delivery_counts = s.plan_delivery_histogram();
        u.delivery_count = s.plan_delivery_count();
        u.delivery_max_us = s.plan_delivery_max_us();
      }
      if (s.run_id() == run.run_id) {
        u.state = s.state();
        u.reason = s.reason().to_string();
        if (u.state == msg::AGENT_FAILED && owes(u))
          fail(fmt::format("UAV {} failed at step {}: {}", u.id, s.step() + 1, u.reason), u.id);
      }
    }
    for (const LivelinessEvent& e : status_in.drainLiveliness()) {
      if (e.alive_change >= 0) continue;
      const auto it = status_writers.find(e.publication);
      if (it == status_writers.end()) continue;
      const Uav& u = uavs[index[it->second]];
      if (owes(u))
        fail(fmt::format("lost UAV {} (pid {} on {}): its DDS liveliness ended at step {}", u.id, u.pid,
                         u.host, u.last_step + 1),
             u.id);
    }
    for (auto& item : telemetry_in.drain()) {
      const msg::UavTelemetry& t = item.sample;
      if (t.run_id() != run.run_id) continue;
      const auto it = index.find(t.id());
      if (it == index.end()) {
        invalid("telemetry", t.id(), fmt::format("UAV {} is not in the mission", t.id()));
        continue;
      }
      StepRecord rec;
      AgentCounters counters;
      std::string bad = fromTelemetry(t, steps(), rec, counters);
      msg::UavPlan plan;
      // The plan it carries is checked in every run (a sample with a bad plan is a bad sample).
      if (bad.empty()) bad = planOfTelemetry(t, sc.controller.planSteps(), item.source_ns, plan);
      if (!bad.empty()) {
        invalid("telemetry", t.id(), bad);
        continue;
      }
      // Lockstep: the step in flight is the only one an agent can have flown; a sample for a later
      // step is not any agent's (and taking it would shadow the real one when it comes).
      if (!run.realtime && rec.step > cur_step) {
        invalid("telemetry", t.id(),
                fmt::format("step {} is ahead of the lockstep step {}", rec.step, cur_step));
        continue;
      }
      Uav& u = uavs[it->second];
      u.heard = Clock::now();
      char& got = u.got[static_cast<std::size_t>(rec.step)];
      if (got) continue;  // a duplicate
      got = 1;
      ++u.received;
      u.last_step = std::max(u.last_step, rec.step);
      u.counters = counters;
      if (run.plan_exchange == PlanExchange::kRelayed && rec.step == cur_step) relay[it->second] = std::move(plan);
      records.push_back(std::move(rec));
    }
    const auto now = Clock::now();
    // waitpid for every child on every sample would be N syscalls per sample: only on SIGCHLD
    // (and every 0.5 s, in case one was missed).
    if (children && (signals.takeChildEvent() || now - reaped > std::chrono::milliseconds(500))) {
      reaped = now;
      for (const ChildExit& e : children->reap()) {
        const Uav& u = uavs[index[e.id]];
        if (owes(u))
          fail(fmt::format("lost UAV {} (pid {}): the agent {} at step {}", e.id, e.pid, e.how,
                           u.last_step + 1),
               e.id);
        else if (!e.success)
          spdlog::warn("UAV {} (pid {}) {} after its last step", e.id, e.pid, e.how);
      }
    }
    const auto silence = std::chrono::duration<double>(opt.heartbeat_timeout_s);
    // Silence counts from step 0 on (while everybody starts up, a loaded machine may be slow to
    // deliver; the start-up has its own --timeout-s).
    for (const Uav& u : uavs)
      if (running && u.appeared && owes(u) && now - u.heard > silence)
        fail(fmt::format("lost UAV {} (pid {} on {}): not heard from for {} s, at step {}", u.id, u.pid, u.host,
                         opt.heartbeat_timeout_s, u.last_step + 1),
             u.id);
    // Our own heartbeat, when no tick went out lately.
    if (tick_w && now - tick_sent > silence / 6) {
      msg::StepTick beat;
      beat.run_id(run.run_id);
      beat.step(-1);
      beat.obstacle_revision(obstacle_revision);
      beat.stop(false);
      tick_w->write(&beat);
      tick_sent = now;
    }
    if (signals.stopSignal() != 0)
      fail(fmt::format("interrupted by {}", signals.stopSignal() == SIGINT ? "SIGINT" : "SIGTERM"));
  }

  template <typename Pred>
  bool waitFor(Pred pred, Clock::time_point deadline) {
    for (;;) {
      pump();
      if (failure) return false;
      if (pred()) return true;
      const auto now = Clock::now();
      if (now >= deadline) return false;
      wakeup.waitUntil(wake_seen, std::min(deadline, now + std::chrono::milliseconds(100)));
    }
  }

  bool allReady() {
    const int n = static_cast<int>(uavs.size());
    for (const Uav& u : uavs)
      if (u.state != msg::AGENT_READY && u.state != msg::AGENT_RUNNING) return false;
    return tick_l.remoteReaders(tick_w) >= n && reference_l.remoteReaders(reference_w) >= n &&
           telemetry_in.remoteWriters(telemetry_r) >= n;
  }

  bool waitReady() {
    std::vector<int> ids;
    for (const Uav& u : uavs) ids.push_back(u.id);
    spdlog::info("waiting up to {} s for UAVs {}", opt.timeout_s, joinIds(ids));
    const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(opt.timeout_s));
    if (waitFor([&] { return allReady(); }, deadline)) {
      result.startup_s = since(t0);
      spdlog::info("all {} UAVs ready in {:.2f} s", uavs.size(), result.startup_s);
      return true;
    }
    if (failure) return false;
    std::vector<int> never;
    std::string not_ready;
    for (const Uav& u : uavs) {
      if (!u.appeared) {
        never.push_back(u.id);
      } else if (u.state != msg::AGENT_READY && u.state != msg::AGENT_RUNNING) {
        // Relayed plans: agents have no plan endpoints to match.
        const std::string matched =
            run.plan_exchange == PlanExchange::kRelayed
                ? std::string()
                : fmt::format("plan writers matched {}, readers {} of {}", u.plan_writers, u.plan_readers,
                              uavs.size() - 1);
        const std::string detail = matched + (!matched.empty() && !u.reason.empty() ? "; " : "") + u.reason;
        not_ready += fmt::format("{}UAV {} {}{}", not_ready.empty() ? "" : "; ", u.id, stateName(u.state),
                                 detail.empty() ? std::string() : " (" + detail + ")");
      }
    }
    result.missing_ids = never;
    std::string why;
    if (!never.empty()) why = fmt::format("UAVs that never appeared within {} s: {}", opt.timeout_s, joinIds(never));
    if (!not_ready.empty()) why += (why.empty() ? "" : "; ") + std::string("not ready: ") + not_ready;
    if (why.empty())
      why = fmt::format("the ground station's endpoints were not matched by every agent within {} s",
                        opt.timeout_s);
    fail(why);
    return false;
  }

  void publishObstacleUpdate(const ObstacleUpdate& up) {
    ++obstacle_revision;
    msg::ObstacleMap map = toObstacleMap(run.run_id, obstacle_revision, up.obstacles);
    obstacles_w->write(&map);
    spdlog::info("obstacle map revision {} ({} obstacles from {}) for step {}", obstacle_revision,
                 up.obstacles.size(), up.file, up.step);
  }

  void publishReference(std::int64_t k) {
    reference.window(k, sc.horizon, sc.dt_s, window);
    msg::ReferenceWindow w = toReferenceWindow(run.run_id, k, window);
    reference_w->write(&w);
  }

  std::vector<double> round_trip_us;

  // Lockstep step k: the obstacle updates due, then the tick, which carries the reference.
  void startStep(std::int64_t k) {
    while (next_update < opt.obstacle_updates.size() && opt.obstacle_updates[next_update].step <= k)
      publishObstacleUpdate(opt.obstacle_updates[next_update++]);
    reference.window(k, sc.horizon, sc.dt_s, window);
    msg::StepTick tick;
    tick.run_id(run.run_id);
    tick.step(k);
    tick.obstacle_revision(obstacle_revision);
    tick.stop(false);
    tick.reference(toReferenceWindow(run.run_id, k, window).points());
    // Relayed: every UAV's plan of step k - 1 (step k - 1 is done: they are all here).
    if (run.plan_exchange == PlanExchange::kRelayed && k > 0)
      for (const msg::UavPlan& p : relay)
        if (p.step() == k - 1) tick.plans().push_back(p);
    cur_step = k;
    t_tick = Clock::now();
    tick_w->write(&tick);
    tick_sent = Clock::now();
  }

  bool stepDone(std::int64_t k) const {
    const std::size_t ks = static_cast<std::size_t>(k);
    for (const Uav& u : uavs)
      if (!u.got[ks]) return false;
    return true;
  }

  // Ends every step whose telemetry is all in and ticks the next one.
  void advance() {
    while (!failure && cur_step >= 0 && cur_step < steps() && stepDone(cur_step)) {
      round_trip_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t_tick).count());
      if (progress) progress->update(cur_step + 1, steps());
      if (cur_step + 1 < steps())
        startStep(cur_step + 1);
      else
        cur_step = steps();
    }
  }

  // In a reader listener, with the work lock. True when the main thread must look.
  bool inlineWork() {
    if (!lockstep_active) return true;
    try {
      pump();
      advance();
    } catch (const std::exception& e) {
      fail(std::string("lockstep: ") + e.what());
    }
    return failure.has_value() || cur_step >= steps();
  }

  void runLockstep(ProgressLine& line) {
    const auto step_timeout = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(opt.step_timeout_s));
    progress = &line;
    startStep(0);
    lockstep_active = true;
    while (!failure && cur_step < steps()) {
      const std::int64_t k = cur_step;
      auto moved = [&] {
        advance();
        return cur_step != k;
      };
      if (waitFor(moved, t_tick + step_timeout)) continue;
      if (failure) break;
      std::vector<int> late;
      for (const Uav& u : uavs)
        if (!u.got[static_cast<std::size_t>(k)]) late.push_back(u.id);
      for (int id : late) result.lost_ids.push_back(id);
      fail(fmt::format("no telemetry for step {} within {} s from UAV {}", k, opt.step_timeout_s,
                       joinIds(late)));
    }
    lockstep_active = false;
    progress = nullptr;
    if (!round_trip_us.empty()) {
      result.step_latency_p50_us = percentile(round_trip_us, 50).value_or(0);
      result.step_latency_p99_us = percentile(round_trip_us, 99).value_or(0);
      result.step_latency_max_us = *std::max_element(round_trip_us.begin(), round_trip_us.end());
      spdlog::info("lockstep: tick to the last UAV's telemetry p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us",
                   result.step_latency_p50_us, result.step_latency_p99_us, result.step_latency_max_us);
    }
  }

  // After the stop tick: the agents' last statuses (DONE) carry their delivery latencies.
  void collectDeliveryLatencies() {
    const auto until = Clock::now() + std::chrono::seconds(2);
    for (;;) {
      pump();
      bool all = true;
      for (const Uav& u : uavs)
        if (u.appeared && u.state != msg::AGENT_DONE && u.state != msg::AGENT_FAILED &&
            std::find(result.lost_ids.begin(), result.lost_ids.end(), u.id) == result.lost_ids.end())
          all = false;
      const auto now = Clock::now();
      if (all || now >= until) break;
      wakeup.waitUntil(wake_seen, std::min(until, now + std::chrono::milliseconds(50)));
    }
    LatencyHistogram h(msg::DELIVERY_BUCKETS);
    for (const Uav& u : uavs) {
      if (u.delivery_count == 0) continue;
      h.merge(u.delivery_counts, u.delivery_count, u.delivery_max_us);
      ++result.delivery_agents;
    }
    result.delivery_samples = h.count();
    result.delivery_p50_us = h.percentile(50);
    result.delivery_p99_us = h.percentile(99);
    result.delivery_max_us = h.maxUs();
    if (h.count() > 0)
      spdlog::info("plan delivery (source timestamp to reception at a neighbour, measured by {} agents; relayed: from the telemetry that carried it): p50 {:.0f} us, "
                   "p99 {:.0f} us, max {:.0f} us over {} plans",
                   result.delivery_agents, result.delivery_p50_us, result.delivery_p99_us,
                   result.delivery_max_us, result.delivery_samples);
  }

  void runRealtime(ProgressLine& progress) {
    const double period_s = sc.dt_s / opt.time_scale;
    const double lead_s = std::max(1.0, 2 * period_s);
    const auto start = SysClock::now() + std::chrono::duration_cast<SysClock::duration>(
                                             std::chrono::duration<double>(lead_s));
    run.start_time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count();
    mission.start_time_ns(run.start_time_ns);
    mission_w->write(&mission);
    spdlog::info("realtime x{}: step 0 in {:.2f} s, a step every {:.3f} s", opt.time_scale, lead_s, period_s);
    auto at = [&](double k) {
      return start + std::chrono::duration_cast<SysClock::duration>(std::chrono::duration<double>(period_s * k));
    };
    const double lag_steps = std::ceil(opt.step_timeout_s / period_s);
    std::int64_t published = -1;
    const std::size_t expected = uavs.size() * static_cast<std::size_t>(steps());
    for (;;) {
      pump();
      if (failure) return;
      std::int64_t done = steps();
      for (const Uav& u : uavs) done = std::min<std::int64_t>(done, u.last_step + 1);
      progress.update(done, steps());
      if (records.size() == expected) return;
      const auto now = SysClock::now();
      const double k_now = std::chrono::duration<double>(now - start).count() / period_s;
      // The reference a few steps ahead, the obstacle map updates half a period ahead.
      while (published + 1 < steps() && published + 1 <= k_now + 3) publishReference(++published);
      while (next_update < opt.obstacle_updates.size() &&
             now >= at(static_cast<double>(opt.obstacle_updates[next_update].step) - 0.5))
        publishObstacleUpdate(opt.obstacle_updates[next_update++]);
      // An agent whose telemetry lags the clock by more than the step timeout is lost.
      for (const Uav& u : uavs) {
        const double behind = std::min(k_now, static_cast<double>(steps())) - static_cast<double>(u.last_step + 1);
        if (k_now > 0 && behind > lag_steps && owes(u))
          fail(fmt::format("lost UAV {}: no telemetry for {:.0f} steps ({} s) after step {}", u.id, behind,
                           opt.step_timeout_s, u.last_step),
               u.id);
      }
      if (failure) return;
      if (k_now > static_cast<double>(steps()) + lag_steps) {
        std::vector<int> short_ids;
        for (const Uav& u : uavs)
          if (owes(u)) short_ids.push_back(u.id);
        result.missing_ids = short_ids;
        fail(fmt::format("the run ended with telemetry rows missing from UAV {}", joinIds(short_ids)));
        return;
      }
      wakeup.waitFor(wake_seen, std::chrono::milliseconds(static_cast<int>(std::clamp(period_s * 250, 5.0, 100.0))));
    }
  }

  void stopAgents(const std::string& reason) {
    if (!tick_w) return;
    msg::StepTick tick;
    tick.run_id(run.run_id);
    tick.step(steps());
    tick.obstacle_revision(obstacle_revision);
    tick.stop(true);
    tick.reason(reason.substr(0, 128).c_str());
    tick_w->write(&tick);
    // A lost agent never acknowledges: after a failure, do not wait for it long.
    tick_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(failure ? 0.5 : 2.0));
  }

  GroundResult runAll() {
    setup();
    if (opt.spawn && children) {
      const std::string exe = (executableDir() / "skein-agent").string();
      if (access(exe.c_str(), X_OK) != 0)
        throw DdsError("--spawn: cannot execute " + exe + " (skein-agent is expected next to skein-ground)");
      for (const UavSpec& u : sc.uavs) {
        std::vector<std::string> args = {"--id",  std::to_string(u.id), "--domain", std::to_string(opt.domain),
                                         "--dds", opt.dds_file,          "--qos",    opt.qos_file};
        if (opt.quiet) args.push_back("--quiet");
        children->spawn(u.id, exe, args);
      }
      children->startForwarding();
      spdlog::info("spawned {} agents", sc.uavs.size());
    }
    ProgressLine progress("skein-ground", opt.quiet);
    if (waitReady()) {
      const auto t_steps = Clock::now();
      running = true;
      for (Uav& u : uavs) u.heard = std::max(u.heard, t_steps);
      if (opt.realtime)
        runRealtime(progress);
      else
        runLockstep(progress);
      result.steps_s = since(t_steps);
    }
    progress.finish();
    result.completed = !failure;
    result.reason = failure ? *failure : "mission complete";
    stopAgents(result.reason);
    if (result.completed) collectDeliveryLatencies();
    if (children) {
      // Agents leave by themselves at the end of the mission or on the stop tick.
      if (!children->waitAll(std::chrono::milliseconds(5000)))
        spdlog::warn("some agents did not exit within 5 s of the end: stopping them");
      children->stopAll(std::chrono::milliseconds(2000));
      pump();
    }
    result.exit_code = result.completed ? 0 : 1;
    for (const Uav& u : uavs) {
      result.agents[std::to_string(u.id)] = {
          {"telemetry_rows", u.received},
          {"solver_failures", u.counters.solver_failures},
          {"invalid_samples", u.counters.invalid_samples},
          {"dropped_plans", u.counters.dropped_plans},
          {"missing_plans", u.counters.missing_plans},
          {"late_steps", u.counters.late_steps},
          {"local_references", u.counters.local_references}};
      if (!opt.realtime && (u.counters.missing_plans > 0 || u.counters.local_references > 0))
        spdlog::warn("UAV {} flew {} steps without a neighbour's plan and {} with a locally computed "
                     "reference: this lockstep run is not equivalent to skein-sim",
                     u.id, u.counters.missing_plans, u.counters.local_references);
    }
    std::sort(records.begin(), records.end(), [&](const StepRecord& a, const StepRecord& b) {
      return a.step != b.step ? a.step < b.step : index[a.id] < index[b.id];
    });
    result.records = std::move(records);
    return result;
  }
};

GroundStation::GroundStation(const GroundOptions& options, const Scenario& scenario, dds::Wakeup& wakeup,
                             dds::SignalWatcher& signals, AgentProcesses* children)
    : impl_(std::make_unique<Impl>(options, scenario, wakeup, signals, children)) {}

GroundStation::~GroundStation() = default;

GroundResult GroundStation::run() {
  // The main thread holds the work lock but while it sleeps; the telemetry listener may then
  // advance the lockstep itself (Wakeup). Given up on every way out, before the Impl goes.
  Impl& impl = *impl_;
  impl.wakeup.holdWork();
  impl.wakeup.setInlineHandler([&impl] { return impl.inlineWork(); });
  struct Release {
    Impl& impl;
    ~Release() {
      impl.wakeup.setInlineHandler(nullptr);
      impl.wakeup.releaseWork();
    }
  } release{impl};
  GroundResult r = impl_->runAll();
  r.invalid_samples = impl_->invalid_samples;
  r.invalid_by_source = impl_->invalid_by_source;
  r.run_id = std::to_string(impl_->run.run_id);
  r.mission_id = impl_->run.mission_id;
  return r;
}

}  // namespace skein::ground
