// Scenario files (YAML): strict loading that names the file, the full key path, the value and
// what was expected; and the seeded, platform-independent draw of random initial states.
#include "skein/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <system_error>
#include <utility>

#include "skein/controller/params_table.hpp"
#include "skein/scenario/scenario_ranges.hpp"
#include "skein/scenario/slot_flyability.hpp"
#include "scenario_reference.hpp"
#include "scenario_uavs.hpp"
#include "skein/scenario/yaml_fields.hpp"

namespace skein {

namespace {

using namespace yaml_fields;

// ---- sections ---------------------------------------------------------------------------

// `hi_key` (optional, default `hi`) must be in [lo, hi_max], lo the value of key `lo_name`
// (already read). A bad explicit `hi_key` is reported there; a default
// `hi` that the explicit low bound exceeds is reported at the low key.
void orderedAbove(const MapView& m, const std::string& lo_name, const char* hi_key, double& hi,
                  double lo, double hi_max) {
  Range r = Range::closed(lo, hi_max);
  r.lo_name = lo_name.c_str();
  if (m.find(hi_key) != nullptr) {
    m.number(hi_key, hi, r);
    return;
  }
  if (r.contains(hi)) return;
  const Field* low = m.find(lo_name.c_str());
  if (low == nullptr) return;  // both defaults: nothing the user wrote is wrong
  m.ctx().bad(*low, std::string("expected a number <= ") + hi_key +
                        " (default " + fmt(hi) + ")");
}

// ---- controller parameters (params_table.hpp) --------------------------------------------

// One map of the controller section: controller itself ("") or one of its groups ("solver").
struct ControllerSection {
  std::string name;
  std::vector<std::string> keys;  // as allowed in the map
  std::vector<const ParamSpec*> params;
};

// The controller section's maps, in the table's order; section 0 is controller itself.
std::vector<ControllerSection> controllerSections() {
  std::vector<ControllerSection> out(1);
  const std::string prefix = "controller.";
  for (const ParamSpec& s : kControllerParams) {
    if (s.required()) continue;
    const std::string rest = std::string(s.key).substr(prefix.size());
    const std::size_t dot = rest.find('.');
    const std::string section = dot == std::string::npos ? "" : rest.substr(0, dot);
    auto it = std::find_if(out.begin(), out.end(),
                           [&](const ControllerSection& c) { return c.name == section; });
    if (it == out.end()) it = out.insert(out.end(), ControllerSection{section, {}, {}});
    it->keys.push_back(dot == std::string::npos ? rest : rest.substr(dot + 1));
    it->params.push_back(&s);
  }
  for (std::size_t i = 1; i < out.size(); ++i) out[0].keys.push_back(out[i].name);
  return out;
}

double parseChoice(const Ctx& ctx, const Field& f, const ParamSpec& s) {
  const std::string name = parseString(ctx, f);
  std::string expected = "expected ";
  for (std::size_t i = 0; i < s.choice_count; ++i) {
    if (name == s.choices[i]) return static_cast<double>(i);
    expected += std::string(i == 0 ? "" : i + 1 == s.choice_count ? " or " : ", ") + "'" +
                s.choices[i] + "'";
  }
  ctx.bad(f, expected);
}

// Reads parameter `s` from `f` into `c` (radians for a key in degrees).
void readParam(const Ctx& ctx, const Field& f, const ParamSpec& s, ControllerParams& c) {
  switch (s.kind) {
    case ParamKind::kNumber: s.set(c, parseNumber(ctx, f, s.range)); break;
    case ParamKind::kDegrees: s.set(c, degToRad(parseNumber(ctx, f, s.range))); break;
    case ParamKind::kInteger: s.set(c, parseInt(ctx, f, s.range)); break;
    case ParamKind::kBoolean: s.set(c, parseBool(ctx, f) ? 1 : 0); break;
    case ParamKind::kChoice: s.set(c, parseChoice(ctx, f, s)); break;
  }
}

// A parameter below the one that bounds it (ParamFloor) is reported where the user wrote it:
// at the parameter when written, else at its floor (whose value then exceeds the default).
void checkFloors(const Ctx& ctx, const std::map<std::string, Field>& written,
                 const ControllerParams& c) {
  for (const ParamSpec& s : kControllerParams) {
    if (s.floor.key == nullptr) continue;
    const ParamSpec& floor = *findParam(s.floor.key);
    const double v = s.get(c), lo = floor.get(c);
    if (s.floor.strict ? v > lo : v >= lo) continue;
    const char* what = s.kind == ParamKind::kInteger ? "an integer" : "a number";
    if (const auto it = written.find(s.key); it != written.end()) {
      Range r = s.range;
      r.lo = lo;
      r.lo_open = s.floor.strict;
      r.lo_name = shortKey(floor.key);
      ctx.bad(it->second, r.describe(what));
    }
    if (const auto it = written.find(floor.key); it != written.end()) {
      ctx.bad(it->second, std::string("expected ") + what + (s.floor.strict ? " < " : " <= ") +
                              shortKey(s.key) + " (default " + fmt(v) + ")");
    }
  }
}

// Every parameter of the table: the top-level ones (horizon, dt_s) and the controller section.
void parseController(const MapView& top, ControllerParams& c) {
  const Ctx& ctx = top.ctx();
  std::map<std::string, Field> written;  // by full key
  for (const ParamSpec& s : kControllerParams) {
    if (!s.required()) continue;
    const Field& f = top.require(s.key);
    readParam(ctx, f, s, c);
    written.emplace(s.key, f);
  }
  const std::vector<ControllerSection> sections = controllerSections();
  const MapView m = top.optionalMap("controller", sections[0].keys);
  for (const ControllerSection& section : sections) {
    const MapView view = section.name.empty() ? m : m.optionalMap(section.name.c_str(), section.keys);
    for (std::size_t i = 0; i < section.params.size(); ++i) {
      if (const Field* f = view.find(section.keys[i].c_str())) {
        readParam(ctx, *f, *section.params[i], c);
        written.emplace(section.params[i]->key, *f);
      }
    }
  }
  checkFloors(ctx, written, c);
}

}  // namespace

// Scenario files and obstacle map files (obstacle_schedule.cpp).
void yaml_fields::parseObstacles(const MapView& top, std::vector<Obstacle>& out) {
  out.clear();
  const Field* f = top.find("obstacles");
  if (f == nullptr) return;
  for (const Field& el : parseList(top.ctx(), *f, true)) {
    const MapView o(top.ctx(), el, {"x_m", "y_m", "radius_m", "vx_mps", "vy_mps"}, false);
    Obstacle ob;  // (x_m, y_m) is the centre at mission time t = 0, even in a later map
    ob.x_m = o.number("x_m", scenarioRange("obstacles[].x_m"));
    ob.y_m = o.number("y_m", scenarioRange("obstacles[].y_m"));
    ob.radius_m = o.number("radius_m", scenarioRange("obstacles[].radius_m"));
    o.number("vx_mps", ob.vx_mps, scenarioRange("obstacles[].vx_mps"));
    o.number("vy_mps", ob.vy_mps, scenarioRange("obstacles[].vy_mps"));
    if (!(std::hypot(ob.vx_mps, ob.vy_mps) <= kMaxObstacleSpeedMps)) {
      o.ctx().bad(*(o.find("vy_mps") != nullptr ? o.find("vy_mps") : o.find("vx_mps")),
                  "expected a speed hypot(vx_mps, vy_mps) <= " + fmt(kMaxObstacleSpeedMps) +
                      " m/s, got " + fmt(std::hypot(ob.vx_mps, ob.vy_mps)));
    }
    out.push_back(ob);
  }
}

namespace {

void parseDelay(const MapView& top, std::uint64_t default_seed, DelayModelParams& d) {
  const MapView m = top.optionalMap(
      "delay", {"min_steps", "max_steps", "drop_probability", "seed", "latency_ms", "jitter_ms", "burst_loss",
                "burst_s", "outage_every_s", "outage_s", "range_half_loss_m", "range_width_m"});
  static_assert(std::size(kLinkKeys) == 8, "every link key is an allowed key of delay:");
  d = DelayModelParams{};
  d.seed = default_seed;
  m.integer("max_steps", d.max_steps, scenarioRange("delay.max_steps"));
  Range min_range = scenarioRange("delay.min_steps");
  min_range.hi = d.max_steps;
  min_range.hi_name = "max_steps";
  m.integer("min_steps", d.min_steps, min_range);
  m.number("drop_probability", d.drop_probability, scenarioRange("delay.drop_probability"));
  m.uint64("seed", d.seed);
  for (const LinkKey& k : kLinkKeys) m.number(k.key, d.*k.field, linkKeyRangeIn(k, d));
}

void parseDisturbance(const MapView& top, std::uint64_t default_seed, DisturbanceParams& d) {
  const MapView m = top.optionalMap(
      "disturbance", {"wind_mps", "wind_from_deg", "turbulence", "position_noise_m",
                      "heading_noise_deg", "speed_noise_mps", "tau_v_s", "tau_gamma_s", "seed"});
  d = DisturbanceParams{};
  d.seed = default_seed;
  m.number("wind_mps", d.wind_mps, scenarioRange("disturbance.wind_mps"));
  m.number("wind_from_deg", d.wind_from_deg, scenarioRange("disturbance.wind_from_deg"));
  if (const Field* f = m.find("turbulence")) {
    const std::string name = parseString(m.ctx(), *f);
    if (!parseTurbulence(name, d.turbulence))
      m.ctx().bad(*f, "expected one of none, light, moderate, severe, got '" + name + "'");
  }
  m.number("position_noise_m", d.position_noise_m, scenarioRange("disturbance.position_noise_m"));
  m.number("heading_noise_deg", d.heading_noise_deg, scenarioRange("disturbance.heading_noise_deg"));
  m.number("speed_noise_mps", d.speed_noise_mps, scenarioRange("disturbance.speed_noise_mps"));
  m.number("tau_v_s", d.tau_v_s, scenarioRange("disturbance.tau_v_s"));
  m.number("tau_gamma_s", d.tau_gamma_s, scenarioRange("disturbance.tau_gamma_s"));
  m.uint64("seed", d.seed);
}

void parseRandomInit(const MapView& top, RandomInitParams& r) {
  const MapView m = top.optionalMap(
      "random_init", {"behind_m", "ahead_m", "half_width_m", "heading_spread_deg",
                      "speed_min_mps", "speed_max_mps", "min_obstacle_clearance_m",
                      "max_attempts"});
  m.number("behind_m", r.behind_m, scenarioRange("random_init.behind_m"));
  m.number("ahead_m", r.ahead_m, scenarioRange("random_init.ahead_m"));
  if (!(r.ahead_m >= -r.behind_m)) {  // the box is [-behind_m, ahead_m] along the heading
    const Field* f = m.find("ahead_m") != nullptr ? m.find("ahead_m") : m.find("behind_m");
    m.ctx().bad(*f, "expected -behind_m <= ahead_m (the box is [-behind_m, ahead_m] along the "
                    "reference heading; behind_m " + fmt(r.behind_m) + ", ahead_m " +
                    fmt(r.ahead_m) + ")");
  }
  m.number("half_width_m", r.half_width_m, scenarioRange("random_init.half_width_m"));
  m.number("heading_spread_deg", r.heading_spread_deg,
           scenarioRange("random_init.heading_spread_deg"));
  m.number("speed_min_mps", r.speed_min_mps, scenarioRange("random_init.speed_min_mps"));
  orderedAbove(m, "speed_min_mps", "speed_max_mps", r.speed_max_mps, r.speed_min_mps,
               scenarioRange("random_init.speed_max_mps").hi);
  m.number("min_obstacle_clearance_m", r.min_obstacle_clearance_m,
           scenarioRange("random_init.min_obstacle_clearance_m"));
  m.integer("max_attempts", r.max_attempts, scenarioRange("random_init.max_attempts"));
}

// The loader's warnings: UAVs whose initial states, as written, fail the start-feasibility test.
std::vector<std::string> startWarnings(const Scenario& sc) {
  std::vector<VehicleState> starts;
  std::vector<int> ids;
  for (const UavSpec& u : sc.uavs) {
    starts.push_back(u.initial);
    ids.push_back(u.id);
  }
  const StartFeasibilityReport report =
      checkStartFeasibility(starts, sc.obstacles, sc.controller, loaderFeasibilityOptions());
  std::vector<std::string> out;
  for (const std::string& c : describeConflicts(report, ids, sc.obstacles))
    out.push_back(sc.source_file + ": initial states in unavoidable conflict: " + c);
  return out;
}

Scenario parseDocument(const Ctx& ctx, const YAML::Node& root) {
  if (!root.IsDefined() || root.IsNull()) {
    ctx.fail("empty scenario: expected a map with at least name, duration_s, dt_s, horizon, "
             "reference and uavs");
  }
  const MapView top(ctx, Field{root, root.Mark(), ""}, scenarioKeys(), false);
  Scenario sc;
  sc.source_file = ctx.source();
  sc.name = top.string("name");
  if (sc.name.size() > kMaxNameBytes)
    ctx.bad(top.require("name"), "expected a name of at most " + std::to_string(kMaxNameBytes) +
                                     " bytes (it travels in the Mission's string<64>)");
  sc.duration_s = top.number("duration_s", scenarioRange("duration_s"));
  parseController(top, sc.controller);  // with the top-level horizon and dt_s
  sc.dt_s = sc.controller.dt_s;
  const double periods = sc.duration_s / sc.dt_s;
  if (!(periods <= static_cast<double>(std::numeric_limits<int>::max() / 2))) {
    ctx.bad(top.require("duration_s"), "expected at most " +
                                           std::to_string(std::numeric_limits<int>::max() / 2) +
                                           " periods of dt_s (" + fmt(sc.dt_s) + ")");
  }
  const double whole = static_cast<double>(std::llround(periods));
  if (whole < 1 || std::abs(periods - whole) > 1e-9 * std::max(1.0, periods)) {
    ctx.bad(top.require("duration_s"),
            "expected a whole number (>= 1) of periods dt_s (" + fmt(sc.dt_s) + ")");
  }
  top.uint64("seed", sc.seed);
  const std::string invalid = validate(sc.controller);
  if (!invalid.empty()) ctx.fail(invalid);  // "key: value: expected ..." from params.cpp

  scenario_reference::parseReferences(top, sc.controller, sc);
  parseObstacles(top, sc.obstacles);
  scenario_uavs::parseUavs(top, sc.controller, sc.obstacles, sc.groups(), sc.uavs);
  if (whole * static_cast<double>(sc.uavs.size()) > kMaxUavSteps) {
    ctx.bad(top.require("duration_s"),
            "expected at most " + fmt(kMaxUavSteps) + " UAV-steps in a run: " + fmt(whole) +
                " periods of dt_s (" + fmt(sc.dt_s) + ") times " + std::to_string(sc.uavs.size()) +
                " UAVs");
  }
  parseDelay(top, sc.seed, sc.delay);
  if (const std::string bad = delayModelProblem(sc.delay, sc.controller.dt_s); !bad.empty())
    ctx.fail(bad);
  parseDisturbance(top, sc.seed, sc.disturbance);
  top.number("formation_tolerance_m", sc.formation_tolerance_m,
             scenarioRange("formation_tolerance_m"));
  top.number("formation_hold_s", sc.formation_hold_s, scenarioRange("formation_hold_s"));
  parseRandomInit(top, sc.random_init);
  sc.warnings = startWarnings(sc);
  sc.formation_warnings = describeUnflyableSlots(sc, unflyableSlots(sc));
  return sc;
}

}  // namespace

const std::vector<std::string>& yaml_fields::scenarioKeys() {
  static const std::vector<std::string> keys = {
      "name",      "duration_s", "dt_s",  "horizon", "seed", "reference", "uavs", "obstacles",
      "groups", "delay", "disturbance", "formation_tolerance_m", "formation_hold_s", "random_init", "controller"};
  return keys;
}

int Scenario::steps() const { return static_cast<int>(std::llround(duration_s / dt_s)); }

DisturbanceParams parseDisturbanceSection(const std::string& flow_map, std::uint64_t default_seed,
                                          const std::string& source) {
  return parseDocumentText("disturbance: " + flow_map, source,
                           [&](const Ctx& ctx, const YAML::Node& root) {
                             const MapView top(ctx, Field{root, root.Mark(), ""}, {"disturbance"},
                                               false);
                             DisturbanceParams d;
                             parseDisturbance(top, default_seed, d);
                             return d;
                           });
}

Scenario parseScenario(const std::string& yaml_text, const std::string& source) {
  return parseDocumentText(yaml_text, source, parseDocument);
}

Scenario loadScenario(const std::string& path) {
  return parseScenario(readDocumentFile(path, "scenario file"), path);
}

}  // namespace skein
