#include "skein/params.hpp"

#include <cmath>
#include <sstream>

namespace skein {

namespace {
std::string bad(const char* key, double value, const char* expected) {
  std::ostringstream os;
  os << "key '" << key << "': value '" << value << "': expected " << expected;
  return os.str();
}
bool finitePositive(double v) { return std::isfinite(v) && v > 0; }
bool finiteNonNegative(double v) { return std::isfinite(v) && v >= 0; }
}  // namespace

const char* toString(SolverBackend b) {
  switch (b) {
    case SolverBackend::kSlsqp: return "slsqp";
    case SolverBackend::kIpopt: return "ipopt";
    case SolverBackend::kNlopt: return "nlopt";
  }
  return "unknown";
}

const char* toString(AvoidanceMode m) {
  return m == AvoidanceMode::kSafe ? "safe" : "paper";
}

bool ipoptAvailable() {
#ifdef SKEIN_WITH_IPOPT
  return true;
#else
  return false;
#endif
}

std::string validate(const ControllerParams& p) {
  if (p.solver.backend == SolverBackend::kIpopt && !ipoptAvailable())
    return "key 'controller.solver.backend': value 'ipopt': expected 'slsqp' (this build has no IPOPT)";
  if (p.horizon < 1 || p.horizon > kMaxHorizon)
    return bad("horizon", p.horizon, "an integer in [1, 20]");
  if (!finitePositive(p.dt_s)) return bad("dt_s", p.dt_s, "a positive number");
  if (!finitePositive(p.vehicle.speed_lag_s))
    return bad("controller.vehicle.speed_lag_s", p.vehicle.speed_lag_s, "a positive number");
  if (!finitePositive(p.vehicle.roll_lag_s))
    return bad("controller.vehicle.roll_lag_s", p.vehicle.roll_lag_s, "a positive number");
  if (!finitePositive(p.vehicle.gravity_mps2))
    return bad("controller.vehicle.gravity_mps2", p.vehicle.gravity_mps2, "a positive number");
  const auto& b = p.bounds;
  if (!finitePositive(b.speed_min_mps))
    return bad("controller.bounds.speed_min_mps", b.speed_min_mps, "a positive number");
  if (!(std::isfinite(b.speed_max_mps) && b.speed_max_mps > b.speed_min_mps))
    return bad("controller.bounds.speed_max_mps", b.speed_max_mps,
               "a number above speed_min_mps");
  if (!(finitePositive(b.roll_max_rad) && b.roll_max_rad < degToRad(80)))
    return bad("controller.bounds.roll_max_deg", radToDeg(b.roll_max_rad),
               "a number in (0, 80)");
  if (!finitePositive(b.speed_rate_max_mps2))
    return bad("controller.bounds.speed_rate_max_mps2", b.speed_rate_max_mps2,
               "a positive number");
  if (!finitePositive(b.roll_rate_max_radps))
    return bad("controller.bounds.roll_rate_max_degps", radToDeg(b.roll_rate_max_radps),
               "a positive number");
  const auto& w = p.weights;
  const std::pair<const char*, double> weights[] = {
      {"controller.weights.q_position", w.q_position},   {"controller.weights.q_heading", w.q_heading},
      {"controller.weights.q_speed", w.q_speed},         {"controller.weights.qn_position", w.qn_position},
      {"controller.weights.qn_heading", w.qn_heading},   {"controller.weights.qn_speed", w.qn_speed},
      {"controller.weights.p_speed", w.p_speed},         {"controller.weights.p_roll", w.p_roll},
      {"controller.obstacle_penalty.weight_per_m", p.obstacle.weight_per_m},
      {"controller.inter_uav_penalty.weight_per_m", p.inter_uav.weight_per_m}};
  for (const auto& [key, value] : weights)
    if (!finiteNonNegative(value)) return bad(key, value, "a non-negative number");
  if (!finitePositive(p.obstacle.danger_distance_m))
    return bad("controller.obstacle_penalty.danger_distance_m", p.obstacle.danger_distance_m,
               "a positive number");
  if (!finiteNonNegative(p.obstacle.min_clearance_m))
    return bad("controller.obstacle_penalty.min_clearance_m", p.obstacle.min_clearance_m,
               "a non-negative number");
  if (!finitePositive(p.inter_uav.collision_radius_m))
    return bad("controller.inter_uav_penalty.collision_radius_m", p.inter_uav.collision_radius_m,
               "a positive number");
  if (!(std::isfinite(p.inter_uav.protection_radius_m) &&
        p.inter_uav.protection_radius_m > p.inter_uav.collision_radius_m))
    return bad("controller.inter_uav_penalty.protection_radius_m",
               p.inter_uav.protection_radius_m, "a number above collision_radius_m");
  const auto& s = p.solver;
  if (s.max_iterations < 1) return bad("controller.solver.max_iterations", s.max_iterations, "an integer >= 1");
  if (!finitePositive(s.max_time_s)) return bad("controller.solver.max_time_s", s.max_time_s, "a positive number");
  if (!finiteNonNegative(s.ftol_rel)) return bad("controller.solver.ftol_rel", s.ftol_rel, "a non-negative number");
  if (!finiteNonNegative(s.xtol_rel)) return bad("controller.solver.xtol_rel", s.xtol_rel, "a non-negative number");
  if (s.model_substeps < 1 || s.model_substeps > 50)
    return bad("controller.solver.model_substeps", s.model_substeps, "an integer in [1, 50]");
  if (s.plant_substeps < s.model_substeps || s.plant_substeps > 200)
    return bad("controller.solver.plant_substeps", s.plant_substeps,
               "an integer in [model_substeps, 200] (the plant at least as fine as the model)");
  if (p.safe() && p.solver.backend != SolverBackend::kSlsqp)
    return std::string("key 'controller.solver.backend': value '") + toString(p.solver.backend) +
           "': expected 'slsqp' with controller.avoidance 'safe' (its hard constraints are "
           "SLSQP rows; use avoidance 'paper' to compare backends)";
  const auto& sf = p.safety;
  if (sf.lookahead_steps < p.horizon || sf.lookahead_steps > kMaxLookahead)
    return bad("controller.safety.lookahead_steps", sf.lookahead_steps,
               "an integer in [horizon, 31]");
  if (sf.obstacle_lookahead_steps < sf.lookahead_steps ||
      sf.obstacle_lookahead_steps > kMaxObstacleLookahead)
    return bad("controller.safety.obstacle_lookahead_steps", sf.obstacle_lookahead_steps,
               "an integer in [lookahead_steps, 120]");
  if (!(std::isfinite(sf.separation_m) && sf.separation_m > 2 * p.inter_uav.collision_radius_m &&
        sf.separation_m < 2 * p.inter_uav.protection_radius_m))
    return bad("controller.safety.separation_m", sf.separation_m,
               "a number above 2 collision_radius_m and below 2 protection_radius_m");
  if (!finiteNonNegative(sf.obstacle_margin_m) || sf.obstacle_margin_m > 1e4)
    return bad("controller.safety.obstacle_margin_m", sf.obstacle_margin_m,
               "a number in [0, 10000]");
  if (p.max_plan_age_steps < 1 || p.max_plan_age_steps > 100)
    return bad("controller.max_plan_age_steps", p.max_plan_age_steps, "an integer in [1, 100]");
  return {};
}

}  // namespace skein
