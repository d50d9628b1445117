// skein-ground's run (ground_station_impl.hpp): the RunMonitor asked what to do next and its
// answers carried out, on the main thread or (lockstep) in the telemetry listener; then the stop,
// the agents' final statuses and the result.
#include "ground_station.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>

#include "ground_station_impl.hpp"
#include "skein/dds/latency.hpp"
#include "skein/dds/paths.hpp"
#include "skein/percentile.hpp"
#include "skeinPubSubTypes.h"

namespace skein::ground {

using namespace skein::dds;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

// Carries out one of the monitor's answers other than wait / done / fail.
void GroundStation::Impl::execute(const RunDecision& d) {
  switch (d.kind) {
    case RunDecision::Kind::kReady:
      result.startup_s = since(t0);
      spdlog::info("all {} UAVs ready in {:.2f} s", sc.uavs.size(), result.startup_s);
      t_steps = Clock::now();
      lockstep_active = !opt.realtime;
      break;
    case RunDecision::Kind::kStartClock:
      run.start_time_ns = d.start_system_ns;
      mission.start_time_ns(run.start_time_ns);
      mission_w->write(&mission);
      break;
    case RunDecision::Kind::kObstacles: publishObstacleUpdate(opt.obstacle_updates[d.update]); break;
    case RunDecision::Kind::kTick: publishTick(d); break;
    case RunDecision::Kind::kReference: publishReference(d.step); break;
    case RunDecision::Kind::kWait:
    case RunDecision::Kind::kDone:
    case RunDecision::Kind::kFail: break;
  }
  logNotices();
  if (progress && monitor->running()) progress->update(monitor->stepsDone(), steps());
}

// In a reader listener, with the work lock. True when the main thread must look.
bool GroundStation::Impl::inlineWork() {
  if (!lockstep_active) return true;
  try {
    pump();
    for (;;) {
      const RunDecision d = monitor->next(readClocks());
      if (d.kind == RunDecision::Kind::kWait) return false;
      if (d.kind == RunDecision::Kind::kDone || d.kind == RunDecision::Kind::kFail) return true;
      execute(d);
    }
  } catch (const std::exception& e) {
    monitor->abort(std::string("lockstep: ") + e.what());
    logNotices();
  }
  return true;
}

// From the start-up to the last telemetry (or the failure).
void GroundStation::Impl::runSteps(ProgressLine& line) {
  progress = &line;
  for (;;) {
    pump();
    if (!monitor->running()) monitor->setMatching(matching());
    const RunDecision d = monitor->next(readClocks());
    logNotices();
    if (d.kind == RunDecision::Kind::kDone || d.kind == RunDecision::Kind::kFail) break;
    if (d.kind == RunDecision::Kind::kWait) {
      if (monitor->running() && opt.realtime) line.update(monitor->stepsDone(), steps());
      wakeup.waitUntil(wake_seen, Clock::time_point(std::chrono::nanoseconds(d.until_steady_ns)));
      continue;
    }
    execute(d);
  }
  lockstep_active = false;
  progress = nullptr;
  if (!monitor->running()) return;
  result.steps_s = since(t_steps);
  const std::vector<double>& round_trip_us = monitor->stepLatenciesUs();
  if (!round_trip_us.empty()) {
    result.step_latency_p50_us = percentile(round_trip_us, 50).value_or(0);
    result.step_latency_p99_us = percentile(round_trip_us, 99).value_or(0);
    result.step_latency_max_us = *std::max_element(round_trip_us.begin(), round_trip_us.end());
    spdlog::info("lockstep: tick to the last UAV's telemetry p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us",
                 result.step_latency_p50_us, result.step_latency_p99_us, result.step_latency_max_us);
  }
}

// After the stop tick: the agents' last statuses (DONE) carry their delivery latencies.
void GroundStation::Impl::collectDeliveryLatencies() {
  const auto until = Clock::now() + std::chrono::seconds(2);
  for (;;) {
    pump();
    const auto now = Clock::now();
    if (monitor->finalStatusesIn() || now >= until) break;
    wakeup.waitUntil(wake_seen, std::min(until, now + std::chrono::milliseconds(50)));
  }
  LatencyHistogram h(msg::DELIVERY_BUCKETS);
  for (const UavRecord& u : monitor->uavs()) {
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

void GroundStation::Impl::stopAgents(const std::string& reason) {
  if (!tick_w) return;
  msg::StepTick tick;
  tick.run_id(run.run_id);
  tick.step(steps());
  tick.obstacle_revision(obstacle_revision);
  tick.stop(true);
  tick.reason(reason.substr(0, 128).c_str());
  tick_w->write(&tick);
  // A lost agent never acknowledges: after a failure, do not wait for it long.
  tick_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(failed() ? 0.5 : 2.0));
}

void GroundStation::Impl::spawnAgents() {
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

// Per UAV id: its counters (run_status.json "agents").
void GroundStation::Impl::agentCounters() {
  for (const UavRecord& u : monitor->uavs()) {
    const AgentCounters& c = counters[u.id];
    result.agents[std::to_string(u.id)] = {
        {"telemetry_rows", u.received},
        {"solver_failures", c.solver_failures},
        {"invalid_samples", c.invalid_samples},
        {"dropped_plans", c.dropped_plans},
        {"missing_plans", c.missing_plans},
        {"late_steps", c.late_steps},
        {"local_references", c.local_references}};
    if (!opt.realtime && (c.missing_plans > 0 || c.local_references > 0))
      spdlog::warn("UAV {} flew {} steps without a neighbour's plan and {} with a locally computed "
                   "reference: this lockstep run is not equivalent to skein-sim",
                   u.id, c.missing_plans, c.local_references);
  }
}

GroundResult GroundStation::Impl::runAll() {
  setup();
  if (opt.spawn && children) spawnAgents();
  spdlog::info("waiting up to {} s for UAVs {}", opt.timeout_s, fmt::join(monitorConfig().uav_ids, ", "));
  ProgressLine line("skein-ground", opt.quiet);
  runSteps(line);
  line.finish();
  const auto& failure = monitor->failure();
  result.completed = !failure;
  result.reason = failure ? failure->reason : "mission complete";
  if (failure) {
    result.lost_ids = failure->lost_ids;
    result.missing_ids = failure->missing_ids;
  }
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
  agentCounters();
  result.records = monitor->takeRecords();
  return result;
}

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
  r.invalid_samples = impl_->monitor->invalidSamples();
  r.invalid_by_source = impl_->monitor->invalidBySource();
  r.run_id = std::to_string(impl_->run.run_id);
  r.mission_id = impl_->run.mission_id;
  return r;
}

}  // namespace skein::ground
