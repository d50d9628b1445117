// validate() and the names of params.hpp's choices, both driven by the parameter table.
#include "skein/controller/params.hpp"

#include <cmath>

#include "skein/controller/params_table.hpp"

namespace skein {

namespace {

std::string bad(const ParamSpec& s, double file_value, const std::string& expected) {
  return std::string("key '") + s.key + "': value '" + formatNumber(file_value) + "': " + expected;
}

const char* what(const ParamSpec& s) {
  return s.kind == ParamKind::kInteger ? "an integer" : "a number";
}

// Range of one parameter on its own: the file's range, compared in the member's unit.
std::string checkRange(const ParamSpec& s, const ControllerParams& p) {
  const double v = s.get(p);
  switch (s.kind) {
    case ParamKind::kBoolean: return {};
    case ParamKind::kChoice:
      if (v >= 0 && v < static_cast<double>(s.choice_count)) return {};
      return bad(s, v, "expected one of the " + std::to_string(s.choice_count) + " choices");
    default: break;
  }
  if (!std::isfinite(v)) return bad(s, s.fileValue(p), "expected a finite number");
  Range r = s.range;
  if (s.kind == ParamKind::kDegrees) {
    r.lo = degToRad(r.lo);
    r.hi = degToRad(r.hi);
  }
  return r.contains(v) ? std::string() : bad(s, s.fileValue(p), s.range.describe(what(s)));
}

// The parameter against the one it may not be below.
std::string checkFloor(const ParamSpec& s, const ControllerParams& p) {
  if (s.floor.key == nullptr) return {};
  const ParamSpec* f = findParam(s.floor.key);
  const double v = s.get(p), lo = f->get(p);
  if (s.floor.strict ? v > lo : v >= lo) return {};
  Range r = s.range;
  r.lo = lo;
  r.lo_open = s.floor.strict;
  r.lo_name = shortKey(f->key);
  return bad(s, s.fileValue(p), r.describe(what(s)));
}

// The prediction model's RK4 step against the vehicle's lags: beyond kMaxStepPerLag the step
// amplifies instead of damping (the plant's step is finer: plant_substeps >= model_substeps).
std::string checkLagStability(const ControllerParams& p) {
  const double step_s = p.dt_s / p.solver.model_substeps;
  const double min_lag_s = step_s / kMaxStepPerLag;
  for (const char* key : {"controller.vehicle.speed_lag_s", "controller.vehicle.roll_lag_s"}) {
    const ParamSpec& s = *findParam(key);
    if (s.get(p) >= min_lag_s) continue;
    return bad(s, s.get(p),
               "expected a number >= dt_s / model_substeps / " + formatNumber(kMaxStepPerLag) +
                   " (" + formatNumber(min_lag_s) + "): RK4's step of " + formatNumber(step_s) +
                   " s is unstable on a shorter lag");
  }
  return {};
}

}  // namespace

const char* toString(SolverBackend b) {
  const auto i = static_cast<std::size_t>(b);
  return i < std::size(kBackendNames) ? kBackendNames[i] : "unknown";
}

const char* toString(AvoidanceMode m) {
  const auto i = static_cast<std::size_t>(m);
  return i < std::size(kAvoidanceNames) ? kAvoidanceNames[i] : "unknown";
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
  for (const ParamSpec& s : kControllerParams) {
    const std::string e = checkRange(s, p);
    if (!e.empty()) return e;
  }
  for (const ParamSpec& s : kControllerParams) {
    const std::string e = checkFloor(s, p);
    if (!e.empty()) return e;
  }
  if (p.safe() && p.solver.backend != SolverBackend::kSlsqp)
    return std::string("key 'controller.solver.backend': value '") + toString(p.solver.backend) +
           "': expected 'slsqp' with controller.avoidance 'safe' (its hard constraints are "
           "SLSQP rows; use avoidance 'paper' to compare backends)";
  const std::string lag = checkLagStability(p);
  if (!lag.empty()) return lag;
  const double sep = p.safety.separation_m;
  if (!(sep > 2 * p.inter_uav.collision_radius_m && sep < 2 * p.inter_uav.protection_radius_m))
    return "key 'controller.safety.separation_m': value '" + formatNumber(sep) +
           "': expected a number above 2 collision_radius_m and below 2 protection_radius_m";
  return {};
}

}  // namespace skein
