#pragma once
// skein-ground's DDS adapter (GroundStation::Impl): the entities of the run, every sample read
// converted into a RunMonitor input, and the monitor's answers carried out (ticks, references,
// obstacle maps, the stop). What is waited for and when the run ends is the monitor's.
// ground_station_io.cpp: the entities, the samples in, the samples out; ground_station.cpp: the run.
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ground_spawn.hpp"
#include "ground_station.hpp"
#include "skein/dds/inbox.hpp"
#include "skein/dds/participant.hpp"
#include "skein/dds/signals.hpp"
#include "skein/dds/convert.hpp"
#include "skein/ground/run_monitor.hpp"
#include "skein/run_output.hpp"

namespace skein::ground {

using dds::AgentCounters;
using dds::Inbox;
using dds::Participant;
using dds::RunSettings;
using dds::SignalWatcher;
using dds::Wakeup;
using dds::WriterListener;
namespace fdds = dds::fdds;
using Clock = std::chrono::steady_clock;
using SysClock = std::chrono::system_clock;

inline Now readClocks() {
  return {std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(),
          std::chrono::duration_cast<std::chrono::nanoseconds>(SysClock::now().time_since_epoch()).count()};
}

struct GroundStation::Impl {
  const GroundOptions& opt;
  Scenario sc;
  Wakeup& wakeup;
  SignalWatcher& signals;
  AgentProcesses* children;
  std::uint64_t wake_seen = 0;
  Clock::time_point t0 = Clock::now();
  const Now t0_clocks = readClocks();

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
  std::unique_ptr<RunMonitor> monitor;
  std::map<fdds::InstanceHandle_t, int> status_writers;  // writer handle -> UAV id
  std::map<int, AgentCounters> counters;                 // per UAV id: from its latest telemetry
  std::map<int, msg::UavPlan> relay_plans;               // relayed: per UAV id, the plan of its accepted telemetry
  std::uint32_t obstacle_revision = 1;
  GroundResult result;
  Clock::time_point reaped = Clock::now();
  Clock::time_point t_steps;
  // Lockstep: while lockstep_active, the telemetry listener (Wakeup's inline handler) publishes
  // the next tick itself as soon as the last telemetry of the step is in: no hop to the main
  // thread on the hot path.
  bool lockstep_active = false;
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
        reference(s.reference) {}

  std::int64_t steps() const { return sc.steps(); }
  bool failed() const { return monitor && monitor->failure().has_value(); }

  MonitorConfig monitorConfig() const;
  void setup();
  void takeStatuses(Now t);
  void takeTelemetry(Now t);
  void pump();
  void logNotices();
  GroundMatching matching();
  void publishObstacleUpdate(const ObstacleUpdate& up);
  void publishReference(std::int64_t k);
  // Lockstep step k: the tick, which carries the reference and (relayed) the plans of step k - 1.
  void publishTick(const RunDecision& d);
  // Carries out one of the monitor's answers other than wait / done / fail.
  void execute(const RunDecision& d);
  // In a reader listener, with the work lock. True when the main thread must look.
  bool inlineWork();
  // From the start-up to the last telemetry (or the failure).
  void runSteps(ProgressLine& line);
  // After the stop tick: the agents' last statuses (DONE) carry their delivery latencies.
  void collectDeliveryLatencies();
  void stopAgents(const std::string& reason);
  void spawnAgents();
  // Per UAV id: its counters (run_status.json "agents").
  void agentCounters();
  GroundResult runAll();
};

}  // namespace skein::ground
