#pragma once
// Conversions between the IDL types (skein::msg, generated from idl/skein.idl) and the common
// types, with validation of everything received: a sample with a non-finite or out-of-range
// field, or a sequence longer than the IDL bound, is rejected with a message naming the field.
// Writers clamp nothing silently: a value that does not fit the IDL's bounds throws.
#include <cstdint>
#include <string>
#include <vector>

#include "skein.h"
#include "skein/eval/metrics.hpp"
#include "skein/controller/neighbour.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/model/reference.hpp"
#include "skein/protocol/agent_state.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/uav/uav.hpp"
#include "skein/dds/text.hpp"  // utf8Prefix, for the writers of bounded strings

namespace skein::dds {

// How plans travel (msg::PlanExchange): peer to peer, or relayed by the ground station in the
// lockstep ticks.
enum class PlanExchange { kDirect = 0, kRelayed = 1 };
const char* planExchangeName(PlanExchange e);  // "direct" / "relayed"

// What the ground station adds to a scenario for one run.
struct RunSettings {
  std::uint64_t run_id = 1;       // never 0
  std::string mission_id;         // for people
  bool realtime = false;
  double time_scale = 1;          // realtime: simulated seconds per wall second
  std::int64_t start_time_ns = 0; // realtime: system_clock time of step 0; 0 = not yet
  double plan_timeout_s = 2;      // lockstep: longest wait for a neighbour's plan
  double heartbeat_timeout_s = 3; // a process not heard from for this long is lost
  std::uint32_t obstacle_revision = 1;
  DelayModelParams delay;         // the ground station's profile (with its seed)
  bool delay_seed_override = false;
  std::string qos_profile;
  PlanExchange plan_exchange = PlanExchange::kDirect;  // kRelayed needs !realtime
};

// A received mission in common types.
struct MissionInfo {
  RunSettings run;
  std::string scenario;
  std::int64_t steps = 0;
  double formation_tolerance_m = 0;
  ControllerParams controller;
  ReferenceDefinition reference;                      // group 0's
  std::vector<ReferenceDefinition> group_references;  // groups 1..
  std::vector<UavSpec> uavs;
  DisturbanceParams disturbance;  // what every UAV's simulated vehicle flies in
  const UavSpec* find(int id) const;
  const ReferenceDefinition& referenceOf(int group) const {
    return group == 0 ? reference : group_references.at(static_cast<std::size_t>(group - 1));
  }
  std::string rosterText() const;  // "1, 2, 3"
};

// The agent's counters carried in its telemetry.
struct AgentCounters {
  std::uint64_t solver_failures = 0;
  std::uint64_t invalid_samples = 0;
  std::uint64_t dropped_plans = 0;
  std::uint64_t missing_plans = 0;
  std::uint64_t late_steps = 0;
  std::uint64_t local_references = 0;
  std::uint64_t rejected_samples = 0;  // dropped for their writer or step stamp
};

// Throws std::invalid_argument when the scenario does not fit the IDL (e.g. more than 64 UAVs).
msg::Mission toMission(const Scenario& scenario, const RunSettings& run);
// Each from* returns an empty string when the sample is valid, otherwise what is wrong with it.
std::string fromMission(const msg::Mission& m, MissionInfo& out);
// The Mission's disturbance; fromDisturbance checks every value (an error names it, "" if good).
msg::DisturbanceModel toDisturbance(const DisturbanceParams& d);
// The Mission's communication model; fromDelayModel checks it against the loader's ranges and
// delayModelProblem at the mission's dt_s.
msg::DelayModel toDelayModel(const DelayModelParams& d);
std::string fromDelayModel(const msg::DelayModel& m, double dt_s, DelayModelParams& out);
std::string fromDisturbance(const msg::DisturbanceModel& m, DisturbanceParams& out);

msg::ReferenceWindow toReferenceWindow(std::uint64_t run_id, std::int64_t step,
                                       const std::vector<ReferencePoint>& window);
std::string fromReferenceWindow(const msg::ReferenceWindow& m, int horizon,
                                std::vector<ReferencePoint>& out);

msg::ObstacleMap toObstacleMap(std::uint64_t run_id, std::uint32_t revision,
                               const std::vector<Obstacle>& obstacles);
std::string fromObstacleMap(const msg::ObstacleMap& m, std::vector<Obstacle>& out);

// An agent's state on the wire (AgentStatus.state) and back; a value of no state reads as failed.
AgentState agentStateOf(msg::AgentState s);
msg::AgentState toWire(AgentState s);

// sent_ns: the system-clock time the plan is published (UavPlan.sent_ns).
msg::UavPlan toPlan(std::uint64_t run_id, const NeighbourPlan& plan, std::int64_t sent_ns = 0);
// Checks the structure and, with checkPlan, every value.
std::string fromPlan(const msg::UavPlan& m, int plan_length, NeighbourPlan& out);

// `plan` is the plan made at the record's step (UavAgentCore::plan()).
msg::UavTelemetry toTelemetry(std::uint64_t run_id, const StepRecord& r, const AgentCounters& c,
                              const NeighbourPlan& plan);
std::string fromTelemetry(const msg::UavTelemetry& m, std::int64_t steps, StepRecord& out,
                          AgentCounters& counters);
// The plan a telemetry sample carries, as the UavPlan the ground station relays (sent_ns: the
// telemetry's source timestamp); checked as fromPlan checks a received plan.
std::string planOfTelemetry(const msg::UavTelemetry& m, int plan_length, std::int64_t sent_ns,
                            msg::UavPlan& out);

// An agent's status (AgentStatus) as the ground station takes it: empty when it is valid,
// otherwise its first bad field. Its text reaches run_status.json (so must be UTF-8) and its
// latency histogram the summary (so must be the one layout, its counts adding up, its largest
// latency finite).
std::string checkStatus(const msg::AgentStatus& m);

// Every parameter of the table (params_table.hpp), exactly.
msg::ControllerParams toController(const ControllerParams& p);
ControllerParams fromController(const msg::ControllerParams& m);

// The mission's ControllerParams and the scenario's must be bitwise equal; empty when they are,
// otherwise the first key that differs (used by tests and by skein-ground as a self-check).
std::string compareBitwise(const ControllerParams& a, const ControllerParams& b);
// The first of the mission's references (every group's) and UAV slots (id, group, offset,
// initial state) that is not bitwise the scenario's, named ("group_references[0].x_m"), or "".
std::string compareGeometry(const MissionInfo& m, const Scenario& sc);

}  // namespace skein::dds
