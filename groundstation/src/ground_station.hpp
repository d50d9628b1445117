#pragma once
// skein-ground's run: publishes the mission, the obstacle map, the reference every step and (in
// lockstep) the tick; collects every UAV's telemetry; notices agents that never appear or are
// lost. What it waits for and when the run ends is RunMonitor's (skein/monitor/run_monitor.hpp);
// the math stays in common/ (ReferenceTrajectory, buildSummary, writeRunOutputs).
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/dds/convert.hpp"
#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/uav/uav.hpp"

namespace skein::dds {
class Wakeup;
class SignalWatcher;
}  // namespace skein::dds

namespace skein::ground {

class AgentProcesses;

struct GroundOptions {
  std::string scenario_path;
  std::string out_dir;
  bool realtime = false;
  double time_scale = 1;
  std::string qos_file;
  std::string dds_file;
  std::string security_dir;  // --security: DDS Security from this directory ("": none)
  int domain = 0;
  bool spawn = false;
  double timeout_s = 30;       // for the agents to appear and be ready
  double step_timeout_s = 10;  // for one step's telemetry
  double plan_timeout_s = 2;   // agents' wait for a neighbour's plan (lockstep)
  double heartbeat_timeout_s = 3;  // a process not heard from for this long is lost
  double rejoin_timeout_s = 10;    // a lost UAV is waited for this long to rejoin (0: the run fails)
  std::optional<std::uint64_t> delay_seed;
  // The run's id (--run-id): agents started by hand with the same --run-id join only this run.
  // Without one, a random id (agents without --run-id take the first mission they hear).
  std::optional<std::uint64_t> run_id;
  // How plans travel; kRelayed (the ticks carry them) only with the lockstep clock (skein-ground
  // makes it the lockstep default).
  dds::PlanExchange plan_exchange = dds::PlanExchange::kDirect;
  bool quiet = false;
  std::vector<ObstacleUpdate> obstacle_updates;  // ascending step (skein/obstacle_schedule.hpp)
  // run_status.json "resume": the options above as given (ground_resume.hpp), for a restart.
  nlohmann::json resume_settings;
  // --resume DIR: the run goes on from what the lost ground station left in DIR (out_dir).
  struct Resume {
    std::string mission_id;
    std::int64_t steps_logged = 0;  // whole steps in log.csv
    std::uint64_t log_bytes = 0;    // where they end
    std::vector<StepRecord> records;  // their rows (the summary covers the whole run)
    nlohmann::json outages = nlohmann::json::array();  // earlier ones (run_status "ground_outages")
    double lost_unix_s = 0;  // log.csv's last write
    // Realtime: step 0's system time (run_status.json "start_time_ns"): the agents' clock.
    std::optional<std::int64_t> start_time_ns;
    // A --spawn run: its agents died with the lost ground station; this one starts them again and
    // they rejoin from their UAVs' last rows in log.csv (not bitwise the uninterrupted run).
    bool respawn = false;
  };
  std::optional<Resume> resume;
};

// The outcome, also written to DIR/run_status.json (kept current during the run: the state and
// the steps in log.csv, which is streamed a whole step at a time).
struct GroundResult {
  bool completed = false;
  int exit_code = 1;
  std::string reason;
  std::vector<int> lost_ids;
  std::vector<int> missing_ids;
  double startup_s = 0;  // from start to every agent ready
  double steps_s = 0;    // from step 0 to the last telemetry
  // Lockstep: tick published -> the last UAV's telemetry of that step received (microseconds).
  double step_latency_p50_us = 0, step_latency_p99_us = 0, step_latency_max_us = 0;
  // Delivery latency of the plans, as the agents measured it (their final AgentStatus):
  // reception minus source timestamp, every neighbour's plan of every step (microseconds).
  // Relayed plans: from the source timestamp of the telemetry that carried the plan to the
  // ground station, so it includes the wait for the step's slowest UAV.
  double delivery_p50_us = 0, delivery_p99_us = 0, delivery_max_us = 0;
  std::uint64_t delivery_samples = 0;
  int delivery_agents = 0;  // agents whose histogram arrived
  std::vector<StepRecord> records;
  nlohmann::json agents = nlohmann::json::object();  // per UAV id: its counters
  std::uint64_t invalid_samples = 0;  // received by the ground station, dropped
  std::map<std::string, std::uint64_t> invalid_by_source;  // of those: per "topic:sender id"
  // Participants refused because another one flies the UAV id they claimed (run_status.json).
  nlohmann::json refused_claims = nlohmann::json::array();
  // Samples dropped for their writer or step stamp, per participant and topic (RejectedWriter).
  nlohmann::json rejected_writers = nlohmann::json::array();
  std::string ground_participant;  // this ground station's GUID prefix (skein-agent --ground)
  // UAVs lost and taken up again by a restarted agent (RunMonitor::outages), in order.
  nlohmann::json outages = nlohmann::json::array();
  // Realtime: UAVs whose slot was held for their neighbours while their telemetry lagged, and
  // when they were heard again (RunMonitor::heldSlots): [{id, from_step, to_step, back_at_step}].
  nlohmann::json held_slots = nlohmann::json::array();
  std::string run_id;
  std::string mission_id;
  std::int64_t start_time_ns = 0;  // realtime: step 0's system time (0: the clock never started)
  std::string plan_exchange;  // "direct" / "relayed"
  // A result file could not be written ("FILE: REASON"; the run was ended there); empty if none.
  std::string output_error;
  std::int64_t steps_logged = 0;  // the steps whose rows log.csv holds in full
  // Ground stations lost and resumed (--resume): [{from_step, resumed_at_step, wall_s,
  // rows_recovered, rows_lost, steps_lost: [{id, from_step, to_step}]}].
  nlohmann::json ground_outages = nlohmann::json::array();
};

class GroundStation {
 public:
  GroundStation(const GroundOptions& options, const Scenario& scenario, dds::Wakeup& wakeup,
                dds::SignalWatcher& signals, AgentProcesses* children);
  ~GroundStation();
  GroundResult run();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skein::ground
