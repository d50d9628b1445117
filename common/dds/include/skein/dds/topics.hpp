#pragma once
// Topic and QoS-profile names shared by skein-agent and skein-ground (deploy/qos/).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace skein::dds {

inline constexpr const char* kParticipantProfile = "skein_participant";  // deploy/dds/*.xml

inline constexpr const char* kMissionTopic = "skein_mission";
inline constexpr const char* kReferenceTopic = "skein_reference";
inline constexpr const char* kObstaclesTopic = "skein_obstacles";
inline constexpr const char* kTickTopic = "skein_tick";
inline constexpr const char* kPlanTopic = "skein_plan";
inline constexpr const char* kTelemetryTopic = "skein_telemetry";
inline constexpr const char* kStatusTopic = "skein_status";
// UavTelemetry: a lost UAV's last telemetry, republished by the ground station (status QoS:
// durable, one per UAV id) for the restarted agent of that id to resume from.
inline constexpr const char* kHeldStateTopic = "skein_held_state";
// AgentStatus again, on a topic of each UAV id's own: what an agent watches for another one
// claiming its id. A discovery server relates participants by topic name (not partition), so
// agents reading skein_status would each be told of every other agent and exchange liveliness
// with all of them (N^2 datagrams); on this topic only agents of the same id meet.
inline std::string claimTopic(int uav_id) { return "skein_claim_uav" + std::to_string(uav_id); }

// Every topic but the mission and the agents' status lives in its run's own DDS partition: two
// runs on one domain never match each other's run endpoints (readiness, liveliness and traffic
// stay per run). The mission and the status are domain-wide: agents find the run there.
inline std::string runPartition(std::uint64_t run_id) { return "skein-run-" + std::to_string(run_id); }

// Profile prefixes: "<prefix>_writer" / "<prefix>_reader" in the QoS file.
inline constexpr const char* kMissionProfile = "mission";
inline constexpr const char* kReferenceProfile = "reference";
inline constexpr const char* kObstaclesProfile = "obstacles";
inline constexpr const char* kTickProfile = "tick";
inline constexpr const char* kPlanProfile = "plan";
inline constexpr const char* kTelemetryProfile = "telemetry";
// KEEP_LAST depth of the telemetry endpoints (writer and reader) for a run: the profile's (32) in
// lockstep; in realtime at least the steps of one heartbeat timeout plus 8, so that the rows an
// agent flew while its link was down come back when it returns before the ground station loses
// the UAV (a longer silence loses it, and its rejoin names the rows missed). Capped at 4096.
inline int telemetryHistoryDepth(int profile_depth, bool realtime, double heartbeat_timeout_s, double time_scale,
                                 double dt_s) {
  if (!realtime || !(dt_s > 0) || !(time_scale > 0) || !(heartbeat_timeout_s > 0)) return profile_depth;
  const double steps = std::ceil(heartbeat_timeout_s * time_scale / dt_s);
  const int needed = steps >= 4088 ? 4096 : static_cast<int>(steps) + 8;
  return std::max(needed, profile_depth);
}
inline constexpr const char* kStatusProfile = "status";

// The endpoint profiles above are in this file (endpointsFileFor), shared by every communication
// model; the run's --qos file holds only the model: the properties below in profile "delay_model".
inline constexpr const char* kEndpointsFile = "endpoints.xml";
inline constexpr const char* kDelayModelProfile = "delay_model";

// Properties of the delay_model profile that carry the emulated communication model.
inline constexpr const char* kDelayMinProperty = "skein.delay.min_steps";
inline constexpr const char* kDelayMaxProperty = "skein.delay.max_steps";
inline constexpr const char* kDropProperty = "skein.delay.drop_probability";
inline constexpr const char* kSeedProperty = "skein.delay.seed";
// The link beyond whole steps: skein.delay.<key> for each of delay_model.hpp's kLinkKeys.

}  // namespace skein::dds
