#pragma once
// What an accepted sample must hold, in common types: only finite values, inside the ranges the
// checks name (|coordinate| <= 1e8 m, speeds in (0, 1000) m/s, rolls in (-pi/2, pi/2), ...).
#include <cmath>
#include <vector>

#include "fuzz_support.hpp"
#include "skein/dds/convert.hpp"
#include "skein/controller/params_table.hpp"
#include "skein.h"
#include <nlohmann/json.hpp>

namespace skein::fuzz {

inline void requireCoordinate(double v, const char* what) {
  SKEIN_FUZZ_REQUIRE(std::isfinite(v) && std::abs(v) <= 1e8, what);
}
inline void requireSpeed(double v, const char* what) {
  SKEIN_FUZZ_REQUIRE(std::isfinite(v) && v > 0 && v < 1000, what);
}

inline void requireVehicle(const VehicleState& s) {
  requireCoordinate(s.x_m, "state x_m");
  requireCoordinate(s.y_m, "state y_m");
  requireFinite(s.heading_rad, "state heading_rad");
  requireSpeed(s.speed_mps, "state speed_mps");
  SKEIN_FUZZ_REQUIRE(std::isfinite(s.roll_rad) && std::abs(s.roll_rad) < kPi / 2, "state roll_rad");
}

inline void requireMission(const dds::MissionInfo& m) {
  SKEIN_FUZZ_REQUIRE(m.run.run_id != 0, "mission run_id");
  SKEIN_FUZZ_REQUIRE(m.steps >= 1, "mission steps");
  SKEIN_FUZZ_REQUIRE(std::isfinite(m.run.time_scale) && m.run.time_scale > 0, "mission time_scale");
  SKEIN_FUZZ_REQUIRE(std::isfinite(m.run.plan_timeout_s) && m.run.plan_timeout_s > 0, "mission plan_timeout_s");
  SKEIN_FUZZ_REQUIRE(std::isfinite(m.run.heartbeat_timeout_s) && m.run.heartbeat_timeout_s > 0,
                     "mission heartbeat_timeout_s");
  SKEIN_FUZZ_REQUIRE(std::isfinite(m.formation_tolerance_m) && m.formation_tolerance_m > 0,
                     "mission formation_tolerance_m");
  SKEIN_FUZZ_REQUIRE(m.run.delay.min_steps >= 0 && m.run.delay.min_steps <= m.run.delay.max_steps &&
                         m.run.delay.max_steps <= kMaxDelaySteps,
                     "mission delay steps");
  SKEIN_FUZZ_REQUIRE(m.run.delay.drop_probability >= 0 && m.run.delay.drop_probability <= 1,
                     "mission delay drop_probability");
  for (const ParamSpec& p : kControllerParams) requireFinite(p.get(m.controller), p.key);
  SKEIN_FUZZ_REQUIRE(validate(m.controller).empty(), "mission controller valid");
  requireCoordinate(m.reference.x_m, "mission reference x_m");
  requireCoordinate(m.reference.y_m, "mission reference y_m");
  requireFinite(m.reference.heading_rad, "mission reference heading_rad");
  requireSpeed(m.reference.speed_mps, "mission reference speed_mps");
  for (const TurnSegment& t : m.reference.turns) {
    SKEIN_FUZZ_REQUIRE(std::isfinite(t.from_s) && std::isfinite(t.to_s) && t.to_s > t.from_s, "turn times");
    SKEIN_FUZZ_REQUIRE(std::isfinite(t.rate_radps) && std::abs(t.rate_radps) <= 10, "turn rate");
  }
  SKEIN_FUZZ_REQUIRE(!m.uavs.empty() && m.uavs.size() <= static_cast<std::size_t>(msg::MAX_UAVS), "mission uavs");
  for (const ReferenceDefinition& r : m.group_references) {
    requireCoordinate(r.x_m, "mission group reference x_m");
    requireCoordinate(r.y_m, "mission group reference y_m");
    requireFinite(r.heading_rad, "mission group reference heading_rad");
    requireSpeed(r.speed_mps, "mission group reference speed_mps");
  }
  for (const UavSpec& u : m.uavs) {
    SKEIN_FUZZ_REQUIRE(u.id >= 0, "uav id");
    SKEIN_FUZZ_REQUIRE(u.group >= 0 && u.group <= static_cast<int>(m.group_references.size()), "uav group");
    requireFinite(u.offset.right_m, "uav right_m");
    requireFinite(u.offset.forward_m, "uav forward_m");
    requireVehicle(u.initial);
  }
  // The disturbance every vehicle flies in: within the scenario loader's ranges.
  const DisturbanceParams& d = m.disturbance;
  for (const double v : {d.wind_mps, d.wind_from_deg, d.position_noise_m, d.heading_noise_deg,
                         d.speed_noise_mps, d.tau_v_s, d.tau_gamma_s})
    SKEIN_FUZZ_REQUIRE(std::isfinite(v) && v >= 0 && v <= 360, "mission disturbance value");
  SKEIN_FUZZ_REQUIRE(d.wind_mps <= 50 && d.tau_v_s <= 60 && d.tau_gamma_s <= 10,
                     "mission disturbance range");
  SKEIN_FUZZ_REQUIRE(d.turbulence >= Turbulence::kNone && d.turbulence <= Turbulence::kSevere,
                     "mission disturbance turbulence");
  // The communication model: one the agents can fly at the mission's period.
  SKEIN_FUZZ_REQUIRE(delayModelProblem(m.run.delay, m.controller.dt_s).empty(), "mission delay model");
}

inline void requireWindow(const std::vector<ReferencePoint>& w, int horizon) {
  SKEIN_FUZZ_REQUIRE(w.size() == static_cast<std::size_t>(horizon) + 1, "window length");
  for (const ReferencePoint& p : w) {
    requireCoordinate(p.x_m, "window x_m");
    requireCoordinate(p.y_m, "window y_m");
    requireFinite(p.heading_rad, "window heading_rad");
    requireSpeed(p.speed_mps, "window speed_mps");
    requireFinite(p.turn_rate_radps, "window turn_rate_radps");
  }
}

inline void requireObstacles(const std::vector<Obstacle>& obstacles) {
  SKEIN_FUZZ_REQUIRE(obstacles.size() <= static_cast<std::size_t>(msg::MAX_OBSTACLES), "obstacle count");
  for (const Obstacle& o : obstacles) {
    requireCoordinate(o.x_m, "obstacle x_m");
    requireCoordinate(o.y_m, "obstacle y_m");
    SKEIN_FUZZ_REQUIRE(std::isfinite(o.radius_m) && o.radius_m > 0, "obstacle radius_m");
  }
}

inline void requirePlan(const NeighbourPlan& p, int plan_length) {
  SKEIN_FUZZ_REQUIRE(p.plan_length == plan_length, "plan length");
  for (int s = 0; s <= p.plan_length; ++s) {
    requireCoordinate(p.positions[s].x(), "plan x_m");
    requireCoordinate(p.positions[s].y(), "plan y_m");
  }
  SKEIN_FUZZ_REQUIRE(std::isfinite(p.distance_error_m) && p.distance_error_m >= 0, "plan distance_error_m");
}

inline void requireRecord(const StepRecord& r, std::int64_t steps) {
  SKEIN_FUZZ_REQUIRE(r.step >= 0 && r.step < steps, "record step");
  SKEIN_FUZZ_REQUIRE(std::isfinite(r.t_s) && r.t_s >= 0, "record t_s");
  requireVehicle(r.state);
  requireSpeed(r.command(0), "record cmd_speed_mps");
  SKEIN_FUZZ_REQUIRE(std::isfinite(r.command(1)) && std::abs(r.command(1)) < kPi / 2, "record cmd_roll_rad");
  requireCoordinate(r.desired_position.x(), "record desired_x_m");
  requireCoordinate(r.desired_position.y(), "record desired_y_m");
  requireFinite(r.desired_heading_rad, "record desired_heading_rad");
  SKEIN_FUZZ_REQUIRE(std::isfinite(r.distance_error_m) && r.distance_error_m >= 0, "record distance_error_m");
  SKEIN_FUZZ_REQUIRE(r.priority_rank >= 1, "record priority_rank");
  SKEIN_FUZZ_REQUIRE(std::isfinite(r.solve_us) && r.solve_us >= 0, "record solve_us");
  requireFinite(r.cost, "record cost");
  SKEIN_FUZZ_REQUIRE(std::isfinite(r.safety_violation_m) && r.safety_violation_m >= 0, "record safety_violation_m");
  SKEIN_FUZZ_REQUIRE(r.avoiding_ids.size() <= static_cast<std::size_t>(msg::MAX_UAVS), "record avoiding_ids");
  SKEIN_FUZZ_REQUIRE(r.plan_ages_steps.size() <= static_cast<std::size_t>(msg::MAX_UAVS), "record plan ages");
}

// Text that reaches the summary and run_status.json: the JSON writer refuses what is not UTF-8.
inline bool writesAsJson(const std::string& text) {
  try {
    (void)nlohmann::json(text).dump();
    return true;
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

// What the ground station keeps of an agent's status (run monitor, summary).
inline void requireStatus(const msg::AgentStatus& m) {
  SKEIN_FUZZ_REQUIRE(std::isfinite(m.plan_delivery_max_us()) && m.plan_delivery_max_us() >= 0,
                     "status plan_delivery_max_us");
  SKEIN_FUZZ_REQUIRE(m.plan_delivery_histogram().size() <= static_cast<std::size_t>(msg::DELIVERY_BUCKETS),
                     "status histogram length");
  SKEIN_FUZZ_REQUIRE(writesAsJson(m.host().to_string()), "status host is UTF-8");
  SKEIN_FUZZ_REQUIRE(writesAsJson(m.reason().to_string()), "status reason is UTF-8");
}

}  // namespace skein::fuzz
