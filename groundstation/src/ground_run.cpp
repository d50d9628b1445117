// skein-ground's run (ground_run.hpp): the RunMonitor asked what to do next and its
// answers carried out, on the main thread or (lockstep) in the telemetry listener; then the stop,
// the agents' final statuses and the result.
#include "ground_station.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>

#include "ground_run.hpp"
#include "skein/dds/latency.hpp"
#include "skein/dds/paths.hpp"
#include "skein/dds/security.hpp"
#include "skein/uav/held_plan.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/model/percentile.hpp"
#include "skeinPubSubTypes.h"

namespace skein::ground {

using namespace skein::dds;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

GroundStation::Impl::Impl(const GroundOptions& o, const Scenario& s, Wakeup& w, SignalWatcher& sig,
                          AgentProcesses* c)
    : opt_(o), sc_(s), wakeup_(w), signals_(sig), children_(c), io_(w), reference_(s.reference) {}

// Carries out one of the monitor's answers other than wait / done / fail.
void GroundStation::Impl::execute(const RunDecision& d) {
  switch (d.kind) {
    case RunDecision::Kind::kReady:
      result_.startup_s = since(t0_);
      spdlog::info("all {} UAVs ready in {:.2f} s", sc_.uavs.size(), result_.startup_s);
      t_steps_ = Clock::now();
      if (opt_.resume) recordOutage();
      running_resumed_ = opt_.resume.has_value();
      lockstep_active_ = !opt_.realtime;
      break;
    case RunDecision::Kind::kStartClock:
      run_.start_time_ns = d.start_system_ns;
      mission_.start_time_ns(run_.start_time_ns);
      io_.mission_w->write(&mission_);
      status_->set("start_time_ns", run_.start_time_ns);  // a realtime --resume flies on this clock
      break;
    case RunDecision::Kind::kObstacles: publishObstacleUpdate(opt_.obstacle_updates[d.update]); break;
    case RunDecision::Kind::kTick: publishTick(d); break;
    case RunDecision::Kind::kReference: publishReference(d.step); break;
    case RunDecision::Kind::kHoldState: publishHeldState(d.uav); break;
    case RunDecision::Kind::kRetick: io_.tick_w->write(&last_tick_); break;
    case RunDecision::Kind::kHeldPlan: publishHeldPlan(d.uav, d.step); break;
    case RunDecision::Kind::kWait:
    case RunDecision::Kind::kDone:
    case RunDecision::Kind::kFail: break;
  }
  logNotices();
  if (progress_ && monitor_->running()) progress_->update(monitor_->stepsDone(), steps());
}

// In a reader listener, with the work lock. True when the main thread must look.
bool GroundStation::Impl::inlineWork() {
  if (!lockstep_active_) return true;
  try {
    pump();
    for (;;) {
      const RunDecision d = monitor_->next(readClocks());
      if (d.kind == RunDecision::Kind::kWait) {
        streamResults();  // after the tick: the agents fly the next step meanwhile
        return failed();
      }
      if (d.kind == RunDecision::Kind::kDone || d.kind == RunDecision::Kind::kFail) return true;
      execute(d);
    }
  } catch (const std::exception& e) {
    monitor_->abort(std::string("lockstep: ") + e.what());
    logNotices();
  }
  return true;
}

void GroundStation::Impl::openOutputs() {
  std::vector<int> roster;
  for (const UavSpec& u : sc_.uavs) roster.push_back(u.id);
  const auto& resume = opt_.resume;
  log_ = resume ? std::make_unique<RunLogWriter>(opt_.out_dir, roster, resume->steps_logged, resume->log_bytes)
                : std::make_unique<RunLogWriter>(opt_.out_dir, roster);
  if (resume) result_.ground_outages = resume->outages;
  nlohmann::json base = {{"mode", "dds"},
                               {"clock", opt_.realtime ? "realtime" : "lockstep"},
                               {"plan_exchange", planExchangeName(run_.plan_exchange)},
                               {"run_id", std::to_string(run_.run_id)},
                               {"mission_id", run_.mission_id},
                               {"resume", opt_.resume_settings},
                               {"ground_outages", result_.ground_outages}};
  if (resume && resume->start_time_ns) base["start_time_ns"] = *resume->start_time_ns;
  status_ = std::make_unique<RunStatusFile>(opt_.out_dir, base, steps());
  status_->progress("starting", log_->stepsWritten());
}

// Resumed: the outage ends as the steps begin again (its resumed_at_step once a tick finds it).
void GroundStation::Impl::recordOutage() {
  const double now_s = static_cast<double>(readClocks().system_ns) * 1e-9;
  result_.ground_outages.push_back({{"from_step", opt_.resume->steps_logged},
                                    {"resumed_at_step", nullptr},
                                    {"wall_s", std::max(0.0, now_s - opt_.resume->lost_unix_s)},
                                    {"rows_recovered", 0},
                                    {"rows_lost", 0},
                                    {"steps_lost", nlohmann::json::array()}});
  if (opt_.resume->respawn) {  // rejoined from log.csv: what the agents' controllers held is gone
    nlohmann::json ids = nlohmann::json::array();
    for (const UavSpec& u : sc_.uavs) ids.push_back(u.id);
    result_.ground_outages.back()["respawned_ids"] = ids;
    result_.ground_outages.back()["bitwise"] = false;
  }
  status_->set("ground_outages", result_.ground_outages);
  spdlog::info("resumed run {} at step {} ({:.1f} s after log.csv's last write)", run_.run_id,
               opt_.resume->steps_logged, result_.ground_outages.back()["wall_s"].get<double>());
}

void GroundStation::Impl::heldStatesFromLog() {
  std::map<int, const StepRecord*> last;  // per UAV id its last row (rows ascend by step)
  for (const StepRecord& r : opt_.resume->records) last[r.id] = &r;
  const ControllerParams& c = sc_.controller;
  const VehicleModel model(c.vehicle);
  const std::int64_t sent_ns = readClocks().system_ns;
  for (const auto& [id, r] : last) {
    NeighbourPlan plan =
        planFromState(id, r->step, r->state, r->command, model, sc_.dt_s, c.solver.plant_substeps, c.planLength());
    plan.distance_error_m = r->distance_error_m;  // the telemetry's plan is the row's
    plan.obstacle_active = r->obstacle_active;
    last_telemetry_[id] = toTelemetry(run_.run_id, *r, AgentCounters{}, plan);
    if (relayed()) relay_plans_[{id, r->step}] = toPlan(run_.run_id, plan, sent_ns);
  }
}

// The outage's resumed_at_step, the rows read back from the agents' telemetry history and those
// lost (realtime), into run_status.json as soon as the monitor knows them (this ground station
// may be lost in its turn).
void GroundStation::Impl::noteResumedAt() {
  if (result_.ground_outages.empty() || !running_resumed_) return;
  nlohmann::json& outage = result_.ground_outages.back();
  nlohmann::json now = outage;
  if (monitor_->resumedAtStep()) now["resumed_at_step"] = *monitor_->resumedAtStep();
  now["rows_recovered"] = monitor_->rowsRecovered();
  std::int64_t rows_lost = 0;
  nlohmann::json lost = nlohmann::json::array();
  for (const GroundGap& g : monitor_->groundGaps()) {
    lost.push_back({{"id", g.id}, {"from_step", g.from_step}, {"to_step", g.to_step}});
    rows_lost += g.to_step - g.from_step + 1;
  }
  now["rows_lost"] = rows_lost;
  now["steps_lost"] = std::move(lost);
  if (now == outage) return;
  outage = std::move(now);
  status_->set("ground_outages", result_.ground_outages);
}

// The rows of the steps every UAV has flown to log.csv, run_status.json brought up to date. A
// write that fails ends the run (the agents are stopped as on any failure).
void GroundStation::Impl::streamResults() {
  if (!log_ || !result_.output_error.empty()) return;
  if (opt_.resume) noteResumedAt();
  try {
    const std::vector<StepRecord>& records = monitor_->records();
    for (; rows_logged_ < records.size(); ++rows_logged_) log_->add(records[rows_logged_]);
    log_->writeSteps(monitor_->completeSteps());
    if (!monitor_->ended()) status_->progress(monitor_->running() ? "running" : "starting", log_->stepsWritten());
  } catch (const OutputError& e) {
    result_.output_error = e.what();
    monitor_->abort(e.what());
    logNotices();
  }
}

// The run is over: the rows of incomplete steps too (a failed run's log holds all it received).
void GroundStation::Impl::finishLog() {
  streamResults();
  if (log_ && result_.output_error.empty()) {
    try {
      log_->writeAll();
    } catch (const OutputError& e) {
      result_.output_error = e.what();
      spdlog::error("{}", e.what());
    }
  }
  if (log_) result_.steps_logged = log_->stepsWritten();
}

// From the start-up to the last telemetry (or the failure).
void GroundStation::Impl::runSteps(ProgressLine& line) {
  progress_ = &line;
  for (;;) {
    pump();
    if (!monitor_->running()) monitor_->setMatching(io_.matching());
    const RunDecision d = monitor_->next(readClocks());
    logNotices();
    if (d.kind == RunDecision::Kind::kDone || d.kind == RunDecision::Kind::kFail) break;
    if (d.kind == RunDecision::Kind::kWait) {
      streamResults();
      if (failed()) continue;  // a write failed: the monitor ends the run
      if (monitor_->running() && opt_.realtime) line.update(monitor_->stepsDone(), steps());
      wakeup_.waitUntil(wake_seen_, Clock::time_point(std::chrono::nanoseconds(d.until_steady_ns)));
      continue;
    }
    execute(d);
  }
  lockstep_active_ = false;
  progress_ = nullptr;
  if (!monitor_->running()) return;
  result_.steps_s = since(t_steps_);
  recordStepLatencies();
}

void GroundStation::Impl::recordStepLatencies() {
  const std::vector<double>& round_trip_us = monitor_->stepLatenciesUs();
  if (round_trip_us.empty()) return;
  result_.step_latency_p50_us = percentile(round_trip_us, 50).value_or(0);
  result_.step_latency_p99_us = percentile(round_trip_us, 99).value_or(0);
  result_.step_latency_max_us = *std::max_element(round_trip_us.begin(), round_trip_us.end());
  spdlog::info("lockstep: tick to the last UAV's telemetry p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us",
               result_.step_latency_p50_us, result_.step_latency_p99_us, result_.step_latency_max_us);
}

// After the stop tick: the agents' last statuses (DONE) carry their delivery latencies.
void GroundStation::Impl::collectDeliveryLatencies() {
  const auto until = Clock::now() + std::chrono::seconds(2);
  for (;;) {
    pump();
    const auto now = Clock::now();
    if (monitor_->finalStatusesIn() || now >= until) break;
    wakeup_.waitUntil(wake_seen_, std::min(until, now + std::chrono::milliseconds(50)));
  }
  LatencyHistogram h(msg::DELIVERY_BUCKETS);
  for (const UavRecord& u : monitor_->uavs()) {
    if (u.delivery_count == 0) continue;
    h.merge(u.delivery_counts, u.delivery_count, u.delivery_max_us);
    ++result_.delivery_agents;
  }
  result_.delivery_samples = h.count();
  result_.delivery_p50_us = h.percentile(50);
  result_.delivery_p99_us = h.percentile(99);
  result_.delivery_max_us = h.maxUs();
  if (h.count() > 0)
    spdlog::info("plan delivery (source timestamp to reception at a neighbour, measured by {} agents; relayed: from the telemetry that carried it): p50 {:.0f} us, "
                 "p99 {:.0f} us, max {:.0f} us over {} plans",
                 result_.delivery_agents, result_.delivery_p50_us, result_.delivery_p99_us,
                 result_.delivery_max_us, result_.delivery_samples);
}

void GroundStation::Impl::spawnAgents() {
  const std::string exe = (executableDir() / "skein-agent").string();
  if (access(exe.c_str(), X_OK) != 0)
    throw DdsError("--spawn: cannot execute " + exe + " (skein-agent is expected next to skein-ground)");
  for (const UavSpec& u : sc_.uavs) {
    // --run-id: they join this run only, whatever else flies on the domain; --ground: they take
    // its control plane from this participant only.
    std::vector<std::string> args = {"--id",  std::to_string(u.id), "--domain", std::to_string(opt_.domain),
                                     "--dds", opt_.dds_file,
                                     "--run-id", std::to_string(run_.run_id),
                                     "--ground", result_.ground_participant};
    if (!opt_.qos_file.empty()) args.insert(args.end(), {"--qos", opt_.qos_file});  // else the mission's
    if (opt_.quiet) args.push_back("--quiet");
    if (!opt_.security_dir.empty())  // each agent its own files, beside the ground station's
      args.insert(args.end(), {"--security", uavSecurityDir(opt_.security_dir, u.id)});
    children_->spawn(u.id, exe, args);
  }
  children_->startForwarding();
  spawned_ = true;
  spdlog::info("spawned {} agents", sc_.uavs.size());
}

// Agents leave by themselves at the end of the mission or on the stop tick.
void GroundStation::Impl::endAgents() {
  if (!children_ || !spawned_) return;
  if (!children_->waitAll(std::chrono::milliseconds(5000)))
    spdlog::warn("some agents did not exit within 5 s of the end: stopping them");
  children_->stopAll(std::chrono::milliseconds(2000));
  pump();
}

// Per UAV id: its counters (run_status.json "agents").
void GroundStation::Impl::agentCounters() {
  for (const UavRecord& u : monitor_->uavs()) {
    const AgentCounters& c = counters_[u.id];
    result_.agents[std::to_string(u.id)] = {
        {"telemetry_rows", u.received},
        {"solver_failures", c.solver_failures},
        {"invalid_samples", c.invalid_samples},
        {"dropped_plans", c.dropped_plans},
        {"missing_plans", c.missing_plans},
        {"late_steps", c.late_steps},
        {"local_references", c.local_references},
        {"rejected_samples", c.rejected_samples}};
    if (!opt_.realtime && (c.missing_plans > 0 || c.local_references > 0))
      spdlog::warn("UAV {} flew {} steps without a neighbour's plan and {} with a locally computed "
                   "reference: this lockstep run is not equivalent to skein-sim",
                   u.id, c.missing_plans, c.local_references);
  }
}

GroundResult GroundStation::Impl::runAll() {
  setup();
  if (!failed()) {
    if (opt_.spawn && children_) spawnAgents();
    spdlog::info("waiting up to {} s for UAVs {}", opt_.timeout_s, fmt::join(monitorConfig().uav_ids, ", "));
    ProgressLine line("skein-ground", opt_.quiet);
    runSteps(line);
    line.finish();
  }
  finishLog();
  const auto& failure = monitor_->failure();
  result_.completed = !failure && result_.output_error.empty();
  result_.reason = failure ? failure->reason : "mission complete";
  if (failure) {
    result_.lost_ids = failure->lost_ids;
    result_.missing_ids = failure->missing_ids;
  }
  const bool refused = failure && failure->refused;
  if (!refused) publishStop(result_.reason);  // a refused run is the other ground station's to stop
  if (result_.completed) collectDeliveryLatencies();
  endAgents();
  result_.exit_code = !result_.output_error.empty() ? kExitOutputFailed
                      : result_.completed                ? kExitOk
                      : refused                          ? kExitIdentityTaken
                                                         : kExitRunFailed;
  agentCounters();
  result_.records = monitor_->takeRecords();
  if (opt_.resume)  // the summary covers the whole run: the rows of log.csv before the resume first
    result_.records.insert(result_.records.begin(), opt_.resume->records.begin(), opt_.resume->records.end());
  return result_;
}

GroundResult GroundStation::Impl::run() {
  // Given up on every way out, before the Impl goes.
  wakeup_.holdWork();
  wakeup_.setInlineHandler([this] { return inlineWork(); });
  struct Release {
    Wakeup& wakeup;
    ~Release() {
      wakeup.setInlineHandler(nullptr);
      wakeup.releaseWork();
    }
  } release{wakeup_};
  GroundResult r = runAll();
  r.invalid_samples = monitor_->invalidSamples();
  r.invalid_by_source = monitor_->invalidBySource();
  for (const RefusedClaim& c : monitor_->refusedClaims())
    r.refused_claims.push_back({{"uav_id", c.id}, {"participant", c.who.text()}, {"pid", c.pid}, {"host", c.host},
                                {"samples_dropped", c.samples}, {"flown_by", c.holder.text()}});
  for (const RejectedWriter& w : monitor_->rejectedWriters())
    r.rejected_writers.push_back(
        {{"participant", w.from.text()}, {"topic", w.topic}, {"count", w.count}, {"reason", w.reason},
         {"seen_by", "ground"}});
  for (const auto& [id, seen] : agent_rejected_writers_)
    for (const nlohmann::json& w : seen) r.rejected_writers.push_back(w);
  for (const Outage& o : monitor_->outages())
    r.outages.push_back({{"id", o.id}, {"lost_at_step", o.lost_at_step},
                         {"rejoined_at_step", o.rejoined_at_step < 0 ? nlohmann::json(nullptr)
                                                                     : nlohmann::json(o.rejoined_at_step)},
                         {"steps_missing", o.steps_missing}, {"outage_s", o.outage_s}, {"cause", o.cause}});
  for (const HeldSlot& h : monitor_->heldSlots())
    r.held_slots.push_back({{"id", h.id}, {"from_step", h.from_step}, {"to_step", h.to_step},
                            {"back_at_step", h.back_at_step < 0 ? nlohmann::json(nullptr)
                                                                : nlohmann::json(h.back_at_step)}});
  r.run_id = std::to_string(run_.run_id);
  r.mission_id = run_.mission_id;
  r.start_time_ns = run_.start_time_ns;
  return r;
}

GroundStation::GroundStation(const GroundOptions& options, const Scenario& scenario, dds::Wakeup& wakeup,
                             dds::SignalWatcher& signals, AgentProcesses* children)
    : impl_(std::make_unique<Impl>(options, scenario, wakeup, signals, children)) {}

GroundStation::~GroundStation() = default;

GroundResult GroundStation::run() { return impl_->run(); }

}  // namespace skein::ground
