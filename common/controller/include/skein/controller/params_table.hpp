#pragma once
// Every controller parameter once: its scenario key, its member of ControllerParams, its unit,
// its range and what it means. The scenario loader, validate(), the DDS conversion and its
// bitwise comparison, and docs/scenarios.md's parameter table are all driven by this list, so a new
// parameter is one line here, beside its member in params.hpp (whose initialiser is the default)
// and its field in idl/skein.idl (the IDL mirrors the groups and members by name).
#include <cstddef>
#include <iterator>
#include <string>
#include <type_traits>

#include "skein/controller/params.hpp"
#include "skein/model/range.hpp"

// SKEIN_CONTROLLER_PARAMETERS(G, T) calls, in the order of docs/scenarios.md's table,
//   G(group, member, key, unit, range, floor, meaning, why)  for p.group.member, and
//   T(member, key, unit, range, floor, meaning, why)         for a member of ControllerParams.
// `range` is in the file's unit: a unit starting with "deg" is degrees in the file and radians in
// the member. `floor` is another parameter this one may not be below (ParamFloor). A key outside
// "controller." is a required top-level scenario key (horizon, dt_s). `why` says where the range
// comes from (docs/scenarios.md's table prints it); the shared reasons are the kWhy* below.
#define SKEIN_CONTROLLER_PARAMETERS(G, T)                                                         \
  T(horizon, "horizon", "steps", Range::closed(1, kMaxHorizon), kNoFloor,                        \
    "N, the prediction horizon", "the plan's fixed capacity")                                     \
  T(dt_s, "dt_s", "s", Range::closed(0.01, 10), kNoFloor, "Ts, the control period",               \
    "below 10 ms no solve fits in a period; above 10 s a UAV flies kilometres between two "       \
    "commands")                                                                                   \
  T(avoidance, "controller.avoidance", "", Range::any(), kNoFloor,                                \
    "`safe`: hard separation and clearance over a look-ahead; `paper`: the paper's penalties only", \
    "")                                                                                           \
  G(safety, lookahead_steps, "controller.safety.lookahead_steps", "steps",                        \
    Range::closed(1, kMaxLookahead), ParamFloor{"horizon"}, "L, the published plan's steps (safe mode)", \
    "the published plan's fixed capacity")                                                        \
  G(safety, obstacle_lookahead_steps, "controller.safety.obstacle_lookahead_steps", "steps",      \
    Range::closed(1, kMaxObstacleLookahead), ParamFloor{"controller.safety.lookahead_steps"},     \
    "steps of the escape turns checked against obstacles (safe mode)", "the look-ahead's fixed capacity") \
  G(safety, moving_lookahead_steps, "controller.safety.moving_lookahead_steps", "steps",          \
    Range::closed(1, kMaxObstacleLookahead), ParamFloor{"controller.safety.obstacle_lookahead_steps"}, \
    "steps of the escapes checked against moving obstacles (safe mode)", "the look-ahead's fixed capacity") \
  G(safety, separation_m, "controller.safety.separation_m", "m", Range::leftOpen(0, 2e4), kNoFloor, \
    "hard separation of any pair, between 2 d_M and 2 d_D (safe mode)",                           \
    "between 2 collision_radius_m and 2 protection_radius_m")                                     \
  G(safety, obstacle_margin_m, "controller.safety.obstacle_margin_m", "m", Range::closed(0, 1e4), \
    kNoFloor, "hard clearance from every obstacle's edge (safe mode)", kWhyDistance)              \
  G(safety, formup_guide, "controller.safety.formup_guide", "", Range::any(), kNoFloor,           \
    "far from the slot with an obstacle in the way, track a path planned round it (safe mode)", "") \
  G(safety, arrival_envelope, "controller.safety.arrival_envelope", "", Range::any(), kNoFloor,   \
    "closing on the slot's track more steeply than an arc at 18 deg of roll turns out of, track that arc (safe mode)", "") \
  G(vehicle, speed_lag_s, "controller.vehicle.speed_lag_s", "s", Range::closed(0.01, 100),        \
    kNoFloor, "alpha_v of (2.1), Table 1", kWhyLag)                                               \
  G(vehicle, roll_lag_s, "controller.vehicle.roll_lag_s", "s", Range::closed(0.01, 100),          \
    kNoFloor, "alpha_gamma of (2.1), Table 1", kWhyLag)                                           \
  G(vehicle, gravity_mps2, "controller.vehicle.gravity_mps2", "m/s²", Range::closed(9.7, 9.9),    \
    kNoFloor, "g of (2.1)",                                                                       \
    "Earth's: 9.78 at the equator to 9.83 at the poles, 0.003 less per km of height")             \
  G(bounds, speed_min_mps, "controller.bounds.speed_min_mps", "m/s", Range::leftOpen(0, 500),     \
    kNoFloor, "commanded speed bound, Table 1", kWhySpeed)                                        \
  G(bounds, speed_max_mps, "controller.bounds.speed_max_mps", "m/s", Range::atMost(500),          \
    (ParamFloor{"controller.bounds.speed_min_mps", true}), "commanded speed bound, Table 1",      \
    kWhySpeed)                                                                                    \
  G(bounds, roll_max_rad, "controller.bounds.roll_max_deg", "deg", Range::open(0, 80), kNoFloor,  \
    "commanded roll bound, Table 1",                                                              \
    "tan(roll) in (2.1) grows without bound towards 90 deg; 80 deg is a 5.8 g turn")              \
  G(bounds, speed_rate_max_mps2, "controller.bounds.speed_rate_max_mps2", "m/s²",                 \
    Range::leftOpen(0, 100), kNoFloor, "commanded speed rate bound, Table 1",                     \
    "100 m/s² is 10 g along the path, past any airframe")                                         \
  G(bounds, roll_rate_max_radps, "controller.bounds.roll_rate_max_degps", "deg/s",                \
    Range::leftOpen(0, 720), kNoFloor, "commanded roll rate bound, Table 1",                      \
    "aerobatic aircraft roll at up to 720 deg/s")                                                 \
  G(weights, q_position, "controller.weights.q_position", "per m²", Range::closed(0, 1e6),        \
    kNoFloor, "Q of (3.2), position", kWhyWeight)                                                 \
  G(weights, q_heading, "controller.weights.q_heading", "per rad²", Range::closed(0, 1e6),        \
    kNoFloor, "Q of (3.2), heading", kWhyWeight)                                                  \
  G(weights, q_speed, "controller.weights.q_speed", "per (m/s)²", Range::closed(0, 1e6), kNoFloor, \
    "Q of (3.2), speed", kWhyWeight)                                                              \
  G(weights, qn_position, "controller.weights.qn_position", "per m²", Range::closed(0, 1e6),      \
    kNoFloor, "Q_N of (3.2), position (s = N)", kWhyWeight)                                       \
  G(weights, qn_heading, "controller.weights.qn_heading", "per rad²", Range::closed(0, 1e6),      \
    kNoFloor, "Q_N of (3.2), heading", kWhyWeight)                                                \
  G(weights, qn_speed, "controller.weights.qn_speed", "per (m/s)²", Range::closed(0, 1e6),        \
    kNoFloor, "Q_N of (3.2), speed", kWhyWeight)                                                  \
  G(weights, p_speed, "controller.weights.p_speed", "per (m/s)²", Range::closed(0, 1e6), kNoFloor, \
    "P of (3.2), commanded minus reference speed", kWhyWeight)                                    \
  G(weights, p_roll, "controller.weights.p_roll", "per rad²", Range::closed(0, 1e6), kNoFloor,    \
    "P of (3.2), commanded minus reference roll", kWhyWeight)                                     \
  G(obstacle, danger_distance_m, "controller.obstacle_penalty.danger_distance_m", "m",            \
    Range::leftOpen(0, 1e5), kNoFloor, "l_D of (3.3)", kWhyDistance)                              \
  G(obstacle, min_clearance_m, "controller.obstacle_penalty.min_clearance_m", "m",                \
    Range::closed(0, 1e4), kNoFloor, "l_M of (3.3)", kWhyDistance)                                \
  G(obstacle, weight_per_m, "controller.obstacle_penalty.weight_per_m", "per m",                  \
    Range::closed(0, 1e6), kNoFloor, "a of (3.4), cost per metre of clearance per step", kWhyWeight) \
  G(inter_uav, protection_radius_m, "controller.inter_uav_penalty.protection_radius_m", "m",      \
    Range::atMost(1e4), (ParamFloor{"controller.inter_uav_penalty.collision_radius_m", true}),    \
    "d_D of (3.6)", kWhyDistance)                                                                 \
  G(inter_uav, collision_radius_m, "controller.inter_uav_penalty.collision_radius_m", "m",        \
    Range::leftOpen(0, 1e3), kNoFloor, "d_M of (3.6)", "a UAV's size, with margin: 1 km is none") \
  G(inter_uav, weight_per_m, "controller.inter_uav_penalty.weight_per_m", "per m",                \
    Range::closed(0, 1e6), kNoFloor, "b of (3.7), cost per metre of separation per step", kWhyWeight) \
  G(solver, backend, "controller.solver.backend", "", Range::any(), kNoFloor,                     \
    "`slsqp` (no allocation), `nlopt` (the same SLSQP through Debian's libnlopt) or `ipopt`", "")  \
  G(solver, max_iterations, "controller.solver.max_iterations", "", Range::closed(1, 1e6),        \
    kNoFloor, "bound on objective evaluations per solve", "a bound that still ends a solve")      \
  G(solver, max_time_s, "controller.solver.max_time_s", "s", Range::leftOpen(0, 60), kNoFloor,    \
    "bound on one solve in thread CPU time (a paused run stays deterministic)",                   \
    "a bound that still ends a solve")                                                            \
  G(solver, ftol_rel, "controller.solver.ftol_rel", "", Range::closed(0, 1), kNoFloor,            \
    "relative cost tolerance", "a relative tolerance above 1 accepts any point")                  \
  G(solver, xtol_rel, "controller.solver.xtol_rel", "", Range::closed(0, 1), kNoFloor,            \
    "relative input tolerance", "a relative tolerance above 1 accepts any point")                 \
  G(solver, model_substeps, "controller.solver.model_substeps", "",                               \
    Range::closed(1, kMaxModelSubsteps), kNoFloor, "RK4 sub-steps of the prediction model",       \
    "the adjoint's RK4 stage tape is sized for 50")                                               \
  G(solver, plant_substeps, "controller.solver.plant_substeps", "",                               \
    Range::closed(1, kMaxPlantSubsteps), ParamFloor{"controller.solver.model_substeps"},          \
    "RK4 sub-steps of the simulated vehicle, at least as fine as the model",                      \
    "200 RK4 steps integrate (2.1) to round-off (vehicle.hpp)")                                   \
  G(solver, analytic_gradients, "controller.solver.analytic_gradients", "", Range::any(),         \
    kNoFloor, "false: central finite differences (benchmark baseline)", "")                       \
  G(solver, warm_start, "controller.solver.warm_start", "", Range::any(), kNoFloor,               \
    "the shifted previous plan as the initial guess", "")                                         \
  T(max_plan_age_steps, "controller.max_plan_age_steps", "steps", Range::closed(1, 100),          \
    kNoFloor, "older neighbour plans are not used", "the plan store's reach")

namespace skein {

enum class ParamKind { kNumber, kDegrees, kInteger, kBoolean, kChoice };

// Another parameter that bounds this one from below (strictly when `strict`).
struct ParamFloor {
  const char* key = nullptr;
  bool strict = false;
};
inline constexpr ParamFloor kNoFloor{};

// Reasons shared by several ranges (docs/scenarios.md's table prints them).
inline constexpr const char* kWhyLag =
    "also dt_s / model_substeps <= 2.5 lag: RK4 on a first-order lag is stable only for steps "
    "up to 2.785 lags, and a 1e-300 s lag flew `inf`";
inline constexpr const char* kWhySpeed =
    "no fixed-wing UAV flies faster; (2.1) knows no compressibility";
inline constexpr const char* kWhyWeight =
    "the paper's weights are below 100; at 1e6 a term swamps the solver's relative tolerances";
inline constexpr const char* kWhyDistance = "within one scenario's extent (its positions: ±1000 km)";

// RK4's stability interval on a first-order lag is h / lag <= 2.785; the model's step
// dt_s / model_substeps must keep this margin below it (validate() checks it).
inline constexpr double kMaxStepPerLag = 2.5;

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
  const char* why;      // where the range comes from ("" for booleans and choices)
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
                         ParamFloor floor, const char* meaning, const char* why,
                         double (*get)(const ControllerParams&),
                         void (*set)(ControllerParams&, double)) {
  return {key,     member, unit, kindOf<T>(unit), range,          floor,
          meaning, why,    get,  set,             choicesOf<T>(), choiceCountOf<T>()};
}
// p.group.member, Group = &ControllerParams::group, Member = &GroupType::member.
template <auto Group, auto Member>
constexpr ParamSpec grouped(const char* key, const char* member, const char* unit, Range range,
                            ParamFloor floor, const char* meaning, const char* why) {
  return spec<typename MemberOf<decltype(Member)>::type>(
      key, member, unit, range, floor, meaning, why, &getIn<Group, Member>, &setIn<Group, Member>);
}
// p.member
template <auto Member>
constexpr ParamSpec top(const char* key, const char* member, const char* unit, Range range,
                        ParamFloor floor, const char* meaning, const char* why) {
  return spec<typename MemberOf<decltype(Member)>::type>(key, member, unit, range, floor, meaning,
                                                         why, &getTop<Member>, &setTop<Member>);
}

}  // namespace param_detail

#define SKEIN_PARAM_SPEC_G(group, member, key, unit, range, floor, meaning, why)              \
  param_detail::grouped<&ControllerParams::group, &decltype(ControllerParams::group)::member>( \
      key, #group "." #member, unit, range, floor, meaning, why),
#define SKEIN_PARAM_SPEC_T(member, key, unit, range, floor, meaning, why) \
  param_detail::top<&ControllerParams::member>(key, #member, unit, range, floor, meaning, why),

inline constexpr ParamSpec kControllerParams[] = {
    SKEIN_CONTROLLER_PARAMETERS(SKEIN_PARAM_SPEC_G, SKEIN_PARAM_SPEC_T)};

#undef SKEIN_PARAM_SPEC_G
#undef SKEIN_PARAM_SPEC_T

// The entry of `key`, or nullptr.
const ParamSpec* findParam(const std::string& key);
// The last part of a key ("speed_min_mps"), for messages that name a sibling.
const char* shortKey(const char* key);

// docs/scenarios.md's table of controller parameters (markdown rows with a header), from this list.
std::string controllerParameterTable();

}  // namespace skein
