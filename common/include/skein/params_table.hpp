#pragma once
// Every controller parameter once: its scenario key, its member of ControllerParams, its unit,
// its range and what it means. The scenario loader, validate(), the DDS conversion and its
// bitwise comparison, and the README's parameter table are all driven by this list, so a new
// parameter is one line here, beside its member in params.hpp (whose initialiser is the default)
// and its field in idl/skein.idl (the IDL mirrors the groups and members by name).
#include <cstddef>
#include <iterator>
#include <string>
#include <type_traits>

#include "skein/params.hpp"
#include "skein/range.hpp"

// SKEIN_CONTROLLER_PARAMETERS(G, T) calls, in the order of the README's table,
//   G(group, member, key, unit, range, floor, meaning)  for p.group.member, and
//   T(member, key, unit, range, floor, meaning)         for a member of ControllerParams itself.
// `range` is in the file's unit: a unit starting with "deg" is degrees in the file and radians in
// the member. `floor` is another parameter this one may not be below (ParamFloor). A key outside
// "controller." is a required top-level scenario key (horizon, dt_s).
//
// Why some bounds are what they are:
// - roll_max_deg < 80: tan(roll), in the turn rate of (2.1), grows without bound towards 90 deg;
//   80 deg is a 5.8 g turn, past any fixed-wing UAV this controller is for.
// - model_substeps <= kMaxModelSubsteps: the adjoint's RK4 stage tape is sized for it.
// - plant_substeps <= kMaxPlantSubsteps: see vehicle.hpp.
// - lookahead_steps, obstacle_lookahead_steps: the plan's and the look-ahead's fixed capacities.
#define SKEIN_CONTROLLER_PARAMETERS(G, T)                                                         \
  T(horizon, "horizon", "steps", Range::closed(1, kMaxHorizon), kNoFloor, "N, the prediction horizon") \
  T(dt_s, "dt_s", "s", Range::positive(), kNoFloor, "Ts, the control period")                     \
  T(avoidance, "controller.avoidance", "", Range::any(), kNoFloor,                                \
    "`safe`: hard separation and clearance over a look-ahead; `paper`: the paper's penalties only") \
  G(safety, lookahead_steps, "controller.safety.lookahead_steps", "steps",                        \
    Range::closed(1, kMaxLookahead), ParamFloor{"horizon"}, "L, the published plan's steps (safe mode)") \
  G(safety, obstacle_lookahead_steps, "controller.safety.obstacle_lookahead_steps", "steps",      \
    Range::closed(1, kMaxObstacleLookahead), ParamFloor{"controller.safety.lookahead_steps"},     \
    "steps of the escape turns checked against obstacles (safe mode)")                            \
  G(safety, separation_m, "controller.safety.separation_m", "m", Range::positive(), kNoFloor,     \
    "hard separation of any pair, between 2 d_M and 2 d_D (safe mode)")                           \
  G(safety, obstacle_margin_m, "controller.safety.obstacle_margin_m", "m", Range::closed(0, 1e4), \
    kNoFloor, "hard clearance from every obstacle's edge (safe mode)")                            \
  G(vehicle, speed_lag_s, "controller.vehicle.speed_lag_s", "s", Range::positive(), kNoFloor,     \
    "alpha_v of (2.1), Table 1")                                                                  \
  G(vehicle, roll_lag_s, "controller.vehicle.roll_lag_s", "s", Range::positive(), kNoFloor,       \
    "alpha_gamma of (2.1), Table 1")                                                              \
  G(vehicle, gravity_mps2, "controller.vehicle.gravity_mps2", "m/s²", Range::positive(), kNoFloor, \
    "g of (2.1)")                                                                                 \
  G(bounds, speed_min_mps, "controller.bounds.speed_min_mps", "m/s", Range::positive(), kNoFloor, \
    "commanded speed bound, Table 1")                                                             \
  G(bounds, speed_max_mps, "controller.bounds.speed_max_mps", "m/s", Range::any(),                \
    (ParamFloor{"controller.bounds.speed_min_mps", true}), "commanded speed bound, Table 1")      \
  G(bounds, roll_max_rad, "controller.bounds.roll_max_deg", "deg", Range::open(0, 80), kNoFloor,  \
    "commanded roll bound, Table 1")                                                              \
  G(bounds, speed_rate_max_mps2, "controller.bounds.speed_rate_max_mps2", "m/s²",                 \
    Range::positive(), kNoFloor, "commanded speed rate bound, Table 1")                           \
  G(bounds, roll_rate_max_radps, "controller.bounds.roll_rate_max_degps", "deg/s",                \
    Range::positive(), kNoFloor, "commanded roll rate bound, Table 1")                            \
  G(weights, q_position, "controller.weights.q_position", "per m²", Range::nonNegative(),         \
    kNoFloor, "Q of (3.2), position")                                                             \
  G(weights, q_heading, "controller.weights.q_heading", "per rad²", Range::nonNegative(),         \
    kNoFloor, "Q of (3.2), heading")                                                              \
  G(weights, q_speed, "controller.weights.q_speed", "per (m/s)²", Range::nonNegative(), kNoFloor, \
    "Q of (3.2), speed")                                                                          \
  G(weights, qn_position, "controller.weights.qn_position", "per m²", Range::nonNegative(),       \
    kNoFloor, "Q_N of (3.2), position (s = N)")                                                   \
  G(weights, qn_heading, "controller.weights.qn_heading", "per rad²", Range::nonNegative(),       \
    kNoFloor, "Q_N of (3.2), heading")                                                            \
  G(weights, qn_speed, "controller.weights.qn_speed", "per (m/s)²", Range::nonNegative(),         \
    kNoFloor, "Q_N of (3.2), speed")                                                              \
  G(weights, p_speed, "controller.weights.p_speed", "per (m/s)²", Range::nonNegative(), kNoFloor, \
    "P of (3.2), commanded minus reference speed")                                                \
  G(weights, p_roll, "controller.weights.p_roll", "per rad²", Range::nonNegative(), kNoFloor,     \
    "P of (3.2), commanded minus reference roll")                                                 \
  G(obstacle, danger_distance_m, "controller.obstacle_penalty.danger_distance_m", "m",            \
    Range::positive(), kNoFloor, "l_D of (3.3)")                                                  \
  G(obstacle, min_clearance_m, "controller.obstacle_penalty.min_clearance_m", "m",                \
    Range::nonNegative(), kNoFloor, "l_M of (3.3)")                                               \
  G(obstacle, weight_per_m, "controller.obstacle_penalty.weight_per_m", "per m",                  \
    Range::nonNegative(), kNoFloor, "a of (3.4), cost per metre of clearance per step")           \
  G(inter_uav, protection_radius_m, "controller.inter_uav_penalty.protection_radius_m", "m",      \
    Range::positive(), (ParamFloor{"controller.inter_uav_penalty.collision_radius_m", true}),     \
    "d_D of (3.6)")                                                                               \
  G(inter_uav, collision_radius_m, "controller.inter_uav_penalty.collision_radius_m", "m",        \
    Range::positive(), kNoFloor, "d_M of (3.6)")                                                  \
  G(inter_uav, weight_per_m, "controller.inter_uav_penalty.weight_per_m", "per m",                \
    Range::nonNegative(), kNoFloor, "b of (3.7), cost per metre of separation per step")          \
  G(solver, backend, "controller.solver.backend", "", Range::any(), kNoFloor,                     \
    "`slsqp` (no allocation), `nlopt` (the same SLSQP through Debian's libnlopt) or `ipopt`")     \
  G(solver, max_iterations, "controller.solver.max_iterations", "", Range::atLeast(1), kNoFloor,  \
    "bound on objective evaluations per solve")                                                   \
  G(solver, max_time_s, "controller.solver.max_time_s", "s", Range::positive(), kNoFloor,         \
    "bound on one solve in thread CPU time (a paused run stays deterministic)")                   \
  G(solver, ftol_rel, "controller.solver.ftol_rel", "", Range::nonNegative(), kNoFloor,           \
    "relative cost tolerance")                                                                    \
  G(solver, xtol_rel, "controller.solver.xtol_rel", "", Range::nonNegative(), kNoFloor,           \
    "relative input tolerance")                                                                   \
  G(solver, model_substeps, "controller.solver.model_substeps", "",                               \
    Range::closed(1, kMaxModelSubsteps), kNoFloor, "RK4 sub-steps of the prediction model")       \
  G(solver, plant_substeps, "controller.solver.plant_substeps", "",                               \
    Range::closed(1, kMaxPlantSubsteps), ParamFloor{"controller.solver.model_substeps"},          \
    "RK4 sub-steps of the simulated vehicle, at least as fine as the model")                      \
  G(solver, analytic_gradients, "controller.solver.analytic_gradients", "", Range::any(),         \
    kNoFloor, "false: central finite differences (benchmark baseline)")                           \
  G(solver, warm_start, "controller.solver.warm_start", "", Range::any(), kNoFloor,               \
    "the shifted previous plan as the initial guess")                                             \
  T(max_plan_age_steps, "controller.max_plan_age_steps", "steps", Range::closed(1, 100),          \
    kNoFloor, "older neighbour plans are not used")

namespace skein {

enum class ParamKind { kNumber, kDegrees, kInteger, kBoolean, kChoice };

// Another parameter that bounds this one from below (strictly when `strict`).
struct ParamFloor {
  const char* key = nullptr;
  bool strict = false;
};
inline constexpr ParamFloor kNoFloor{};

// The names of a choice, in the enumerators' order (toString(), the scenario file).
inline constexpr const char* kAvoidanceNames[] = {"safe", "paper"};
inline constexpr const char* kBackendNames[] = {"slsqp", "ipopt", "nlopt"};

struct ParamSpec {
  const char* key;      // scenario path: "controller.bounds.roll_max_deg"
  const char* member;   // of ControllerParams: "bounds.roll_max_rad"
  const char* unit;     // in the file
  ParamKind kind;
  Range range;          // in the file's unit
  ParamFloor floor;
  const char* meaning;
  double (*get)(const ControllerParams&);  // in the member's unit; booleans, choices as 0, 1, ...
  void (*set)(ControllerParams&, double);
  const char* const* choices;  // kChoice: choice_count names
  std::size_t choice_count;

  bool required() const;  // a top-level scenario key without default
  // The value as the file writes it (degrees for kDegrees).
  double fileValue(const ControllerParams& p) const;
};

namespace param_detail {

constexpr bool inDegrees(const char* unit) { return unit[0] == 'd' && unit[1] == 'e' && unit[2] == 'g'; }

template <typename T>
constexpr ParamKind kindOf(const char* unit) {
  if constexpr (std::is_enum_v<T>) return ParamKind::kChoice;
  else if constexpr (std::is_same_v<T, bool>) return ParamKind::kBoolean;
  else if constexpr (std::is_same_v<T, int>) return ParamKind::kInteger;
  else {
    static_assert(std::is_same_v<T, double>, "a controller parameter is a double, int, bool or enum");
    return inDegrees(unit) ? ParamKind::kDegrees : ParamKind::kNumber;
  }
}

template <typename T>
constexpr const char* const* choicesOf() {
  if constexpr (std::is_same_v<T, AvoidanceMode>) return kAvoidanceNames;
  else if constexpr (std::is_same_v<T, SolverBackend>) return kBackendNames;
  else return nullptr;
}
template <typename T>
constexpr std::size_t choiceCountOf() {
  if constexpr (std::is_same_v<T, AvoidanceMode>) return std::size(kAvoidanceNames);
  else if constexpr (std::is_same_v<T, SolverBackend>) return std::size(kBackendNames);
  else return 0;
}

template <typename>
struct MemberOf;
template <class C, class T>
struct MemberOf<T C::*> {
  using type = T;
};

template <auto Group, auto Member>
double getIn(const ControllerParams& p) { return static_cast<double>((p.*Group).*Member); }
template <auto Group, auto Member>
void setIn(ControllerParams& p, double v) {
  using T = typename MemberOf<decltype(Member)>::type;
  (p.*Group).*Member = static_cast<T>(v);
}
template <auto Member>
double getTop(const ControllerParams& p) { return static_cast<double>(p.*Member); }
template <auto Member>
void setTop(ControllerParams& p, double v) {
  using T = typename MemberOf<decltype(Member)>::type;
  p.*Member = static_cast<T>(v);
}

template <typename T>
constexpr ParamSpec spec(const char* key, const char* member, const char* unit, Range range,
                         ParamFloor floor, const char* meaning,
                         double (*get)(const ControllerParams&),
                         void (*set)(ControllerParams&, double)) {
  return {key, member, unit, kindOf<T>(unit), range, floor, meaning, get, set, choicesOf<T>(),
          choiceCountOf<T>()};
}
// p.group.member, Group = &ControllerParams::group, Member = &GroupType::member.
template <auto Group, auto Member>
constexpr ParamSpec grouped(const char* key, const char* member, const char* unit, Range range,
                            ParamFloor floor, const char* meaning) {
  return spec<typename MemberOf<decltype(Member)>::type>(key, member, unit, range, floor, meaning,
                                                         &getIn<Group, Member>, &setIn<Group, Member>);
}
// p.member
template <auto Member>
constexpr ParamSpec top(const char* key, const char* member, const char* unit, Range range,
                        ParamFloor floor, const char* meaning) {
  return spec<typename MemberOf<decltype(Member)>::type>(key, member, unit, range, floor, meaning,
                                                         &getTop<Member>, &setTop<Member>);
}

}  // namespace param_detail

#define SKEIN_PARAM_SPEC_G(group, member, key, unit, range, floor, meaning)                   \
  param_detail::grouped<&ControllerParams::group, &decltype(ControllerParams::group)::member>( \
      key, #group "." #member, unit, range, floor, meaning),
#define SKEIN_PARAM_SPEC_T(member, key, unit, range, floor, meaning) \
  param_detail::top<&ControllerParams::member>(key, #member, unit, range, floor, meaning),

inline constexpr ParamSpec kControllerParams[] = {
    SKEIN_CONTROLLER_PARAMETERS(SKEIN_PARAM_SPEC_G, SKEIN_PARAM_SPEC_T)};

#undef SKEIN_PARAM_SPEC_G
#undef SKEIN_PARAM_SPEC_T

// The entry of `key`, or nullptr.
const ParamSpec* findParam(const std::string& key);
// The last part of a key ("speed_min_mps"), for messages that name a sibling.
const char* shortKey(const char* key);

// The README's table of controller parameters (markdown rows with a header), from this list.
std::string controllerParameterTable();

}  // namespace skein
