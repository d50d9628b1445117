#include "skein/dds/convert.hpp"

#include <cmath>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "skein/dds/topics.hpp"
#include "skein/controller/params_table.hpp"
#include "skein/safety/safety_rows.hpp"
#include "skein/scenario/scenario_ranges.hpp"
#include "convert_checks.hpp"

namespace skein::dds {

using namespace detail;

msg::ReferenceWindow toReferenceWindow(std::uint64_t run_id, std::int64_t step,
                                       const std::vector<ReferencePoint>& window) {
  if (window.size() > static_cast<std::size_t>(msg::MAX_TRAJECTORY_POINTS))
    throw std::invalid_argument("reference window of " + std::to_string(window.size()) +
                                " points (at most " + std::to_string(msg::MAX_TRAJECTORY_POINTS) + ")");
  msg::ReferenceWindow m;
  m.run_id(run_id);
  m.step(step);
  for (const ReferencePoint& r : window) {
    msg::ReferencePoint p;
    p.x_m(r.x_m);
    p.y_m(r.y_m);
    p.heading_rad(r.heading_rad);
    p.speed_mps(r.speed_mps);
    p.turn_rate_radps(r.turn_rate_radps);
    m.points().push_back(p);
  }
  return m;
}

std::string fromReferenceWindow(const msg::ReferenceWindow& m, int horizon,
                                std::vector<ReferencePoint>& out) {
  Check c("reference window: ");
  c.that(m.step() >= 0, "step", m.step(), ">= 0");
  c.that(m.points().size() == static_cast<std::size_t>(horizon) + 1, "points length",
         m.points().size(), ("horizon + 1 = " + std::to_string(horizon + 1)).c_str());
  for (std::size_t i = 0; c.ok() && i < m.points().size(); ++i) {
    const auto& p = m.points()[i];
    const std::string key = "points[" + std::to_string(i) + "]";
    c.coordinate(key + ".x_m", p.x_m());
    c.coordinate(key + ".y_m", p.y_m());
    c.that(std::isfinite(p.heading_rad()) && std::abs(p.heading_rad()) <= 1e6, key + ".heading_rad",
           p.heading_rad(), "finite");
    c.speed(key + ".speed_mps", p.speed_mps());
    c.that(std::isfinite(p.turn_rate_radps()) && std::abs(p.turn_rate_radps()) <= 10,
           key + ".turn_rate_radps", p.turn_rate_radps(), "finite, |.| <= 10 rad/s");
  }
  if (!c.ok()) return c.error();
  out.clear();
  for (const auto& p : m.points())
    out.push_back({p.x_m(), p.y_m(), p.heading_rad(), p.speed_mps(), p.turn_rate_radps()});
  return {};
}

msg::ObstacleMap toObstacleMap(std::uint64_t run_id, std::uint32_t revision,
                               const std::vector<Obstacle>& obstacles) {
  if (obstacles.size() > static_cast<std::size_t>(msg::MAX_OBSTACLES))
    throw std::invalid_argument("obstacle map of " + std::to_string(obstacles.size()) +
                                " obstacles (at most " + std::to_string(msg::MAX_OBSTACLES) + ")");
  msg::ObstacleMap m;
  m.run_id(run_id);
  m.revision(revision);
  for (const Obstacle& o : obstacles) {
    msg::Obstacle mo;
    mo.x_m(o.x_m);
    mo.y_m(o.y_m);
    mo.radius_m(o.radius_m);
    mo.vx_mps(o.vx_mps);
    mo.vy_mps(o.vy_mps);
    m.obstacles().push_back(mo);
  }
  return m;
}

std::string fromObstacleMap(const msg::ObstacleMap& m, std::vector<Obstacle>& out) {
  Check c("obstacle map: ");
  c.size("obstacles", m.obstacles().size(), msg::MAX_OBSTACLES);
  for (std::size_t i = 0; c.ok() && i < m.obstacles().size(); ++i) {
    const auto& o = m.obstacles()[i];
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    c.coordinate(key + ".x_m", o.x_m());
    c.coordinate(key + ".y_m", o.y_m());
    c.that(std::isfinite(o.radius_m()) && o.radius_m() > 0 && o.radius_m() <= 1e7, key + ".radius_m",
           o.radius_m(), "in (0, 1e7] m");
    // The scenario file's bound (kMaxObstacleSpeedMps), so a map read back obeys its rules.
    c.that(std::isfinite(o.vx_mps()) && std::abs(o.vx_mps()) <= kMaxObstacleSpeedMps,
           key + ".vx_mps", o.vx_mps(), "finite, |.| <= 300 m/s");
    c.that(std::isfinite(o.vy_mps()) && std::abs(o.vy_mps()) <= kMaxObstacleSpeedMps,
           key + ".vy_mps", o.vy_mps(), "finite, |.| <= 300 m/s");
    c.that(std::hypot(o.vx_mps(), o.vy_mps()) <= kMaxObstacleSpeedMps, key + ".speed",
           std::hypot(o.vx_mps(), o.vy_mps()), "hypot(vx_mps, vy_mps) <= 300 m/s");
  }
  if (!c.ok()) return c.error();
  out.clear();
  for (const auto& o : m.obstacles())
    out.push_back({o.x_m(), o.y_m(), o.radius_m(), o.vx_mps(), o.vy_mps()});
  return {};
}

const char* planExchangeName(PlanExchange e) { return e == PlanExchange::kRelayed ? "relayed" : "direct"; }

AgentState agentStateOf(msg::AgentState s) {
  switch (s) {
    case msg::AGENT_WAITING_MISSION: return AgentState::kWaitingMission;
    case msg::AGENT_PREPARING: return AgentState::kPreparing;
    case msg::AGENT_READY: return AgentState::kReady;
    case msg::AGENT_RUNNING: return AgentState::kRunning;
    case msg::AGENT_DONE: return AgentState::kDone;
    case msg::AGENT_FAILED: break;
  }
  return AgentState::kFailed;
}

msg::AgentState toWire(AgentState s) {
  switch (s) {
    case AgentState::kWaitingMission: return msg::AGENT_WAITING_MISSION;
    case AgentState::kPreparing: return msg::AGENT_PREPARING;
    case AgentState::kReady: return msg::AGENT_READY;
    case AgentState::kRunning: return msg::AGENT_RUNNING;
    case AgentState::kDone: return msg::AGENT_DONE;
    case AgentState::kFailed: break;
  }
  return msg::AGENT_FAILED;
}

msg::UavPlan toPlan(std::uint64_t run_id, const NeighbourPlan& plan, std::int64_t sent_ns) {
  if (plan.plan_length < 1 || plan.plan_length > kMaxLookahead)
    throw std::invalid_argument("plan length " + std::to_string(plan.plan_length));
  msg::UavPlan m;
  m.id(plan.id);
  m.run_id(run_id);
  m.step(plan.step);
  for (int s = 0; s <= plan.plan_length; ++s) {
    msg::Position2 p;
    p.x_m(plan.positions[s].x());
    p.y_m(plan.positions[s].y());
    m.positions().push_back(p);
  }
  m.distance_error_m(plan.distance_error_m);
  m.obstacle_active(plan.obstacle_active);
  m.sent_ns(sent_ns);
  return m;
}

std::string fromPlan(const msg::UavPlan& m, int plan_length, NeighbourPlan& out) {
  if (m.positions().size() != static_cast<std::size_t>(plan_length) + 1)
    return "plan of UAV " + std::to_string(m.id()) + ": positions length " +
           std::to_string(m.positions().size()) + " (expected plan length + 1 = " +
           std::to_string(plan_length + 1) + ")";
  NeighbourPlan p;
  p.id = m.id();
  p.step = m.step();
  p.plan_length = plan_length;
  for (int s = 0; s <= plan_length; ++s)
    p.positions[s] = Position(m.positions()[s].x_m(), m.positions()[s].y_m());
  p.distance_error_m = m.distance_error_m();
  p.obstacle_active = m.obstacle_active();
  const std::string bad = checkPlan(p, plan_length);
  if (!bad.empty()) return "plan of UAV " + std::to_string(m.id()) + " step " + std::to_string(m.step()) + ": " + bad;
  out = p;
  return {};
}

msg::UavTelemetry toTelemetry(std::uint64_t run_id, const StepRecord& r, const AgentCounters& c,
                              const NeighbourPlan& plan) {
  // The relayed plan takes id, step and distance error from the record: they must be the plan's,
  // or a relayed plan would differ from the direct one. Its obstacle mode travels on its own
  // (plan_obstacle_active): in safe mode it is the plan's "hemmed in" flag, not the record's.
  if (plan.id != r.id || plan.step != r.step || !sameBits(plan.distance_error_m, r.distance_error_m))
    throw std::invalid_argument("telemetry of UAV " + std::to_string(r.id) + " step " + std::to_string(r.step) +
                                ": the plan (UAV " + std::to_string(plan.id) + " step " +
                                std::to_string(plan.step) + ") is not the one made at this step");
  msg::UavTelemetry m;
  m.id(r.id);
  m.run_id(run_id);
  m.step(r.step);
  m.t_s(r.t_s);
  m.state(toState(r.state));
  m.cmd_speed_mps(r.command(kCmdSpeed));
  m.cmd_roll_rad(r.command(kCmdRoll));
  m.desired_x_m(r.desired_position.x());
  m.desired_y_m(r.desired_position.y());
  m.desired_heading_rad(r.desired_heading_rad);
  m.distance_error_m(r.distance_error_m);
  m.priority_rank(r.priority_rank);
  m.obstacle_active(r.obstacle_active);
  // The IDL bound is MAX_UAVS; the core never produces more (kMaxNeighbours = 128).
  for (std::size_t i = 0; i < r.avoiding_ids.size() && i < static_cast<std::size_t>(msg::MAX_UAVS); ++i)
    m.avoiding_ids().push_back(r.avoiding_ids[i]);
  for (std::size_t i = 0; i < r.plan_ages_steps.size() && i < static_cast<std::size_t>(msg::MAX_UAVS); ++i)
    m.plan_ages_steps().push_back(r.plan_ages_steps[i]);
  for (std::size_t i = 0; i < r.predictions.size() && i < static_cast<std::size_t>(msg::MAX_UAVS); ++i) {
    msg::NeighbourPrediction p;
    p.id(r.predictions[i].id);
    p.x_m(r.predictions[i].position.x());
    p.y_m(r.predictions[i].position.y());
    m.predictions().push_back(p);
  }
  m.solve_us(r.solve_us);
  m.iterations(r.iterations);
  m.solver_status(static_cast<std::int32_t>(r.solver_status));
  m.fallback_used(r.fallback_used);
  m.cost(r.cost);
  m.safety_rows(r.safety_rows);
  m.safety_violation_m(r.safety_violation_m);
  m.safety_fallback(r.safety_fallback);
  m.plan_obstacle_active(plan.obstacle_active);
  m.plan_positions(toPlan(run_id, plan).positions());  // checks the plan length too
  m.solver_failures(c.solver_failures);
  m.invalid_samples(c.invalid_samples);
  m.dropped_plans(c.dropped_plans);
  m.missing_plans(c.missing_plans);
  m.late_steps(c.late_steps);
  m.local_references(c.local_references);
  m.rejected_samples(c.rejected_samples);
  return m;
}

namespace {

// The first bad field of a telemetry sample (empty: none).
std::string checkTelemetry(const msg::UavTelemetry& m, std::int64_t steps) {
  Check c("telemetry of UAV " + std::to_string(m.id()) + ": ");
  c.that(m.step() >= 0 && m.step() < steps, "step", m.step(),
         ("in [0, " + std::to_string(steps) + ")").c_str());
  c.that(std::isfinite(m.t_s()) && m.t_s() >= 0, "t_s", m.t_s(), "finite, >= 0");
  checkState(c, "state", m.state());
  c.speed("cmd_speed_mps", m.cmd_speed_mps());
  c.roll("cmd_roll_rad", m.cmd_roll_rad());
  c.coordinate("desired_x_m", m.desired_x_m());
  c.coordinate("desired_y_m", m.desired_y_m());
  c.finite("desired_heading_rad", m.desired_heading_rad());
  c.that(std::isfinite(m.distance_error_m()) && m.distance_error_m() >= 0, "distance_error_m",
         m.distance_error_m(), "finite, >= 0");
  c.that(m.priority_rank() >= 1 && m.priority_rank() <= msg::MAX_UAVS + 1, "priority_rank",
         m.priority_rank(), "in [1, 65]");
  c.size("avoiding_ids", m.avoiding_ids().size(), msg::MAX_UAVS);
  c.size("plan_ages_steps", m.plan_ages_steps().size(), msg::MAX_UAVS);
  for (std::size_t i = 0; c.ok() && i < m.plan_ages_steps().size(); ++i)
    c.that(m.plan_ages_steps()[i] >= 1 && m.plan_ages_steps()[i] <= 1000,
           "plan_ages_steps[" + std::to_string(i) + "]", m.plan_ages_steps()[i], "in [1, 1000]");
  c.size("predictions", m.predictions().size(), msg::MAX_UAVS);
  for (std::size_t i = 0; c.ok() && i < m.predictions().size(); ++i) {
    const std::string key = "predictions[" + std::to_string(i) + "]";
    c.coordinate((key + ".x_m").c_str(), m.predictions()[i].x_m());
    c.coordinate((key + ".y_m").c_str(), m.predictions()[i].y_m());
  }
  c.that(std::isfinite(m.solve_us()) && m.solve_us() >= 0, "solve_us", m.solve_us(), "finite, >= 0");
  c.that(m.iterations() >= 0, "iterations", m.iterations(), ">= 0");
  c.that(m.solver_status() >= 0 && m.solver_status() <= static_cast<int>(SolverStatus::kForcedFallback),
         "solver_status", m.solver_status(), "a skein::SolverStatus (0 .. 7)");
  c.finite("cost", m.cost());
  c.that(m.safety_rows() >= 0 && m.safety_rows() <= kMaxSafetyRows, "safety_rows", m.safety_rows(),
         ("in [0, " + std::to_string(kMaxSafetyRows) + "]").c_str());
  c.that(std::isfinite(m.safety_violation_m()) && m.safety_violation_m() >= 0, "safety_violation_m",
         m.safety_violation_m(), "finite, >= 0");
  return c.error();
}

StepRecord recordOf(const msg::UavTelemetry& m) {
  StepRecord r;
  r.step = m.step();
  r.t_s = m.t_s();
  r.id = m.id();
  r.state = fromState(m.state());
  r.command << m.cmd_speed_mps(), m.cmd_roll_rad();
  r.desired_position = Position(m.desired_x_m(), m.desired_y_m());
  r.desired_heading_rad = m.desired_heading_rad();
  r.distance_error_m = m.distance_error_m();
  r.priority_rank = m.priority_rank();
  r.obstacle_active = m.obstacle_active();
  r.avoiding_ids.assign(m.avoiding_ids().begin(), m.avoiding_ids().end());
  r.plan_ages_steps.assign(m.plan_ages_steps().begin(), m.plan_ages_steps().end());
  for (const auto& p : m.predictions()) r.predictions.push_back({p.id(), Position(p.x_m(), p.y_m())});
  r.neighbours_considered = static_cast<int>(r.predictions.size());
  r.solve_us = m.solve_us();
  r.iterations = m.iterations();
  r.solver_status = static_cast<SolverStatus>(m.solver_status());
  r.fallback_used = m.fallback_used();
  r.cost = m.cost();
  r.safety_rows = m.safety_rows();
  r.safety_violation_m = m.safety_violation_m();
  r.safety_fallback = m.safety_fallback();
  return r;
}

}  // namespace

std::string fromTelemetry(const msg::UavTelemetry& m, std::int64_t steps, StepRecord& out,
                          AgentCounters& counters) {
  if (std::string bad = checkTelemetry(m, steps); !bad.empty()) return bad;
  out = recordOf(m);
  counters.solver_failures = m.solver_failures();
  counters.invalid_samples = m.invalid_samples();
  counters.dropped_plans = m.dropped_plans();
  counters.missing_plans = m.missing_plans();
  counters.late_steps = m.late_steps();
  counters.local_references = m.local_references();
  counters.rejected_samples = m.rejected_samples();
  return {};
}

std::string planOfTelemetry(const msg::UavTelemetry& m, int plan_length, std::int64_t sent_ns, msg::UavPlan& out) {
  msg::UavPlan p;
  p.id(m.id());
  p.run_id(m.run_id());
  p.step(m.step());
  p.positions(m.plan_positions());
  p.distance_error_m(m.distance_error_m());
  p.obstacle_active(m.plan_obstacle_active());
  p.sent_ns(sent_ns);
  NeighbourPlan checked;
  const std::string bad = fromPlan(p, plan_length, checked);
  if (!bad.empty()) return "telemetry of UAV " + std::to_string(m.id()) + ": " + bad;
  out = std::move(p);
  return {};
}

std::string checkStatus(const msg::AgentStatus& m) {
  Check c("status of UAV " + std::to_string(m.id()) + ": ");
  c.that(m.id() >= 0, "id", m.id(), ">= 0");
  const auto state = static_cast<std::uint32_t>(m.state());
  c.that(state <= static_cast<std::uint32_t>(msg::AGENT_FAILED), "state", state, "an AgentState (0 .. 5)");
  c.that(m.step() >= -1, "step", m.step(), ">= -1");
  // Counts of matched endpoints: other runs' on the same domain count too, so no upper bound.
  c.that(m.plan_writers_matched() >= 0, "plan_writers_matched", m.plan_writers_matched(), ">= 0");
  c.that(m.plan_readers_matched() >= 0, "plan_readers_matched", m.plan_readers_matched(), ">= 0");
  c.utf8("host", m.host().to_string());
  c.utf8("reason", m.reason().to_string());
  const auto& h = m.plan_delivery_histogram();
  c.that(h.empty() || h.size() == static_cast<std::size_t>(msg::DELIVERY_BUCKETS), "plan_delivery_histogram length",
         h.size(), "0 or 160");
  std::uint64_t total = 0;
  for (const std::uint32_t n : h) total += n;
  c.that(total == m.plan_delivery_count(), "plan_delivery_count", m.plan_delivery_count(),
         "the sum of the histogram's counts");
  c.that(std::isfinite(m.plan_delivery_max_us()) && m.plan_delivery_max_us() >= 0 &&
             (m.plan_delivery_count() > 0 || m.plan_delivery_max_us() == 0),
         "plan_delivery_max_us", m.plan_delivery_max_us(), "finite, >= 0, 0 without samples");
  for (const msg::RejectedWriterReport& r : m.rejected_writers()) {
    c.utf8("rejected_writers participant", r.participant().to_string());
    c.utf8("rejected_writers topic", r.topic().to_string());
    c.utf8("rejected_writers reason", r.reason().to_string());
  }
  return c.error();
}

}  // namespace skein::dds
