#pragma once
// skein-ground's DDS adapter (GroundStation::Impl): the entities of the run, every sample read
// converted into a RunMonitor input, and the monitor's answers carried out (ticks, references,
// obstacle maps, the stop). What is waited for and when the run ends is the monitor's.
// ground_run_io.cpp: the entities, the samples in, the samples out; ground_run.cpp: the run.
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
#include "skein/monitor/run_monitor.hpp"
#include "skein/results/run_files.hpp"
#include "skein/results/run_output.hpp"

namespace skein::ground {

using Clock = std::chrono::steady_clock;

inline Now readClocks() {
  return {std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(),
          std::chrono::duration_cast<std::chrono::nanoseconds>(
              std::chrono::system_clock::now().time_since_epoch())
              .count()};
}

class GroundStation::Impl {
 public:
  Impl(const GroundOptions& o, const Scenario& s, dds::Wakeup& w, dds::SignalWatcher& sig, AgentProcesses* c);
  // The whole run. The main thread holds the work lock but while it sleeps; the telemetry
  // listener may then advance the lockstep itself (inlineWork).
  GroundResult run();

 private:
  // The run's DDS entities; the listeners outlive the participant (declared before it).
  struct Endpoints {
    explicit Endpoints(dds::Wakeup& w);
    void create(int domain, const std::string& dds_file, const std::string& security_dir, std::uint64_t run_id,
                bool held_plans,
                const MonitorConfig& config);
    GroundMatching matching();

    dds::Inbox<msg::UavTelemetry> telemetry_in;
    dds::Inbox<msg::AgentStatus> status_in;
    dds::Inbox<msg::Mission> mission_in;  // other ground stations' missions
    dds::WriterListener obstacles_l, tick_l, reference_l, mission_l, held_state_l, plan_l;
    std::unique_ptr<dds::Participant> participant;
    dds::fdds::DataWriter* mission_w = nullptr;
    dds::fdds::DataWriter* obstacles_w = nullptr;
    dds::fdds::DataWriter* tick_w = nullptr;
    dds::fdds::DataWriter* reference_w = nullptr;
    dds::fdds::DataWriter* held_state_w = nullptr;  // a lost UAV's last telemetry, durable
    dds::fdds::DataWriter* plan_w = nullptr;        // direct plans: a lost UAV's held plan
    dds::fdds::DataReader* telemetry_r = nullptr;
    dds::fdds::DataReader* status_r = nullptr;
    dds::fdds::DataReader* mission_r = nullptr;
  };

  std::int64_t steps() const { return sc_.steps(); }
  bool failed() const { return monitor_ && monitor_->failure().has_value(); }
  bool relayed() const { return run_.plan_exchange == dds::PlanExchange::kRelayed; }

  // Set-up (ground_run_io.cpp): the run's settings, the mission (checked), the monitor, the
  // entities, the first obstacle map and mission out.
  MonitorConfig monitorConfig() const;
  dds::RunSettings runSettings() const;
  void makeMission();
  void setup();
  void logMission() const;

  // Samples in, time passing, notices out.
  void takeStatuses(Now t);
  void takeTelemetry(Now t);
  void takeMissions();
  // With an explicit --run-id: listens for another ground station of that run before flying.
  void listenForOtherGround();
  void reapChildren();
  void sendHeartbeat(Now t);
  void pump();
  void logNotices();

  // Samples out.
  void publishObstacleUpdate(const ObstacleUpdate& up);
  void publishReference(std::int64_t k);
  // Lockstep step k: the tick, which carries the reference and (relayed) the plans of step k - 1.
  void publishTick(const RunDecision& d);
  void publishStop(const std::string& reason);
  void publishHeldState(int id);
  void publishHeldPlan(int id, std::int64_t k);

  // The run (ground_run.cpp).
  // Carries out one of the monitor's answers other than wait / done / fail.
  void execute(const RunDecision& d);
  // In a reader listener, with the work lock. True when the main thread must look.
  bool inlineWork();
  // From the start-up to the last telemetry (or the failure).
  void runSteps(ProgressLine& line);
  void recordStepLatencies();
  // After the stop tick: the agents' last statuses (DONE) carry their delivery latencies.
  void collectDeliveryLatencies();
  // log.csv and run_status.json: opened before any DDS entity (a file that cannot be written
  // ends the run before anything flies), streamed as steps complete; a write error ends the run.
  void openOutputs();
  void recordOutage();
  // --resume of a --spawn run: every UAV's held state (and, relayed, its plan for the first
  // tick) from its last row in log.csv, for the agents started again.
  void heldStatesFromLog();
  void noteResumedAt();
  void streamResults();
  void finishLog();
  void spawnAgents();
  void endAgents();
  // Per UAV id: its counters (run_status.json "agents").
  void agentCounters();
  GroundResult runAll();

  const GroundOptions& opt_;
  const Scenario sc_;
  dds::Wakeup& wakeup_;
  dds::SignalWatcher& signals_;
  AgentProcesses* children_;
  std::uint64_t wake_seen_ = 0;
  const Clock::time_point t0_ = Clock::now();
  const Now t0_clocks_ = readClocks();
  std::int64_t mission_written_ns_ = 0;  // system time of this ground station's first mission

  Endpoints io_;
  dds::RunSettings run_;
  msg::Mission mission_;
  ReferenceTrajectory reference_;
  std::vector<ReferencePoint> window_;
  std::unique_ptr<RunMonitor> monitor_;
  std::map<dds::fdds::InstanceHandle_t, int> status_writers_;  // writer handle -> UAV id
  // The writers each agent dropped samples of, as its newest accepted status reports them.
  std::map<int, nlohmann::json> agent_rejected_writers_;
  std::map<int, dds::AgentCounters> counters_;                 // per UAV id: from its latest telemetry
  // Relayed: per (UAV id, step), the plan of its telemetry, until the tick that carries it.
  std::map<std::pair<int, std::int64_t>, msg::UavPlan> relay_plans_;
  // Per UAV id its last accepted telemetry: what a restarted agent resumes from (kHoldState).
  std::map<int, msg::UavTelemetry> last_telemetry_;
  msg::StepTick last_tick_;  // lockstep: the tick in flight, repeated for a rejoining agent
  std::uint32_t obstacle_revision_ = 1;
  GroundResult result_;
  Clock::time_point reaped_ = Clock::now();
  Clock::time_point t_steps_;
  // Lockstep: while lockstep_active_, the telemetry listener (Wakeup's inline handler) publishes
  // the next tick itself as soon as the last telemetry of the step is in: no hop to the main
  // thread on the hot path.
  bool lockstep_active_ = false;
  bool running_resumed_ = false;  // resumed, and its outage recorded (the steps began)
  bool spawned_ = false;  // --spawn: the agents are started (not when the run was refused first)
  ProgressLine* progress_ = nullptr;
  std::unique_ptr<RunLogWriter> log_;
  std::unique_ptr<RunStatusFile> status_;
  std::size_t rows_logged_ = 0;  // of the monitor's records, those handed to log_
};

}  // namespace skein::ground
