#include "skein/eval/metrics.hpp"

#include "skein/eval/feasibility_verdict.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "skein/eval/feasibility_verdict.hpp"
#include "skein/eval/log_columns.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/scenario/slot_flyability.hpp"
#include "metrics_parts.hpp"

namespace skein {

namespace {

constexpr double kBoundTol = 1e-9;  // slack on every bound and rate check
constexpr double kTimeTol = 1e-9;   // slack on time comparisons (t + hold)

// Shortest decimal text that reads back to exactly the same double (std::to_chars).
void appendRoundTrip(std::string& out, double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, res.ptr);
}

void appendFormat(std::string& out, const char* fmt, double v) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof(buf), fmt, v);
  if (n > 0) out.append(buf, static_cast<std::size_t>(std::min<int>(n, sizeof(buf) - 1)));
}

void appendJoined(std::string& out, const std::vector<int>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ';';
    out += std::to_string(values[i]);
  }
}

// "id:x:y;id:x:y", each coordinate round-trip exact (a resumed run's summary reads them back).
void appendPredictions(std::string& out, const std::vector<NeighbourPrediction>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ';';
    out += std::to_string(values[i].id);
    out += ':';
    appendRoundTrip(out, values[i].position.x());
    out += ':';
    appendRoundTrip(out, values[i].position.y());
  }
}

nlohmann::json optionalNumber(bool has, double v) {
  return has ? nlohmann::json(v) : nlohmann::json(nullptr);
}

bool commandInBox(const InputVector& u, const InputBounds& b) {
  const double v = u(kCmdSpeed), g = u(kCmdRoll);
  if (!std::isfinite(v) || !std::isfinite(g)) return false;
  return v >= b.speed_min_mps - kBoundTol && v <= b.speed_max_mps + kBoundTol &&
         std::abs(g) <= b.roll_max_rad + kBoundTol;
}

bool commandStepOk(double prev_speed, double prev_roll, const InputVector& u, double max_dv,
                   double max_droll) {
  const double dv = std::abs(u(kCmdSpeed) - prev_speed);
  const double dg = std::abs(u(kCmdRoll) - prev_roll);
  if (!std::isfinite(dv) || !std::isfinite(dg)) return false;
  return dv <= max_dv + kBoundTol && dg <= max_droll + kBoundTol;
}

void appendCell(std::string& s, const StepRecord& r, LogColumn c) {
  switch (c) {
    case LogColumn::kStep: s += std::to_string(r.step); return;
    case LogColumn::kTime: appendRoundTrip(s, r.t_s); return;
    case LogColumn::kId: s += std::to_string(r.id); return;
    case LogColumn::kX: appendRoundTrip(s, r.state.x_m); return;
    case LogColumn::kY: appendRoundTrip(s, r.state.y_m); return;
    case LogColumn::kHeading: appendRoundTrip(s, r.state.heading_rad); return;
    case LogColumn::kSpeed: appendRoundTrip(s, r.state.speed_mps); return;
    case LogColumn::kRoll: appendRoundTrip(s, r.state.roll_rad); return;
    case LogColumn::kCmdSpeed: appendRoundTrip(s, r.command(kCmdSpeed)); return;
    case LogColumn::kCmdRoll: appendRoundTrip(s, r.command(kCmdRoll)); return;
    case LogColumn::kXDesired: appendRoundTrip(s, r.desired_position.x()); return;
    case LogColumn::kYDesired: appendRoundTrip(s, r.desired_position.y()); return;
    case LogColumn::kHeadingDesired: appendRoundTrip(s, r.desired_heading_rad); return;
    case LogColumn::kDistanceError: appendRoundTrip(s, r.distance_error_m); return;
    case LogColumn::kPriorityRank: s += std::to_string(r.priority_rank); return;
    case LogColumn::kObstacleActive: s += r.obstacle_active ? '1' : '0'; return;
    case LogColumn::kAvoidingIds: appendJoined(s, r.avoiding_ids); return;
    case LogColumn::kPlanAgeSteps: appendJoined(s, r.plan_ages_steps); return;
    case LogColumn::kSolveUs: appendFormat(s, "%.1f", r.solve_us); return;
    case LogColumn::kIterations: s += std::to_string(r.iterations); return;
    case LogColumn::kSolverStatus: {
      const char* status = toString(r.solver_status);
      s += status != nullptr ? status : "";
      return;
    }
    case LogColumn::kCost: appendFormat(s, "%.10g", r.cost); return;
    case LogColumn::kFallback: s += r.fallback_used ? '1' : '0'; return;
    case LogColumn::kSafetyRows: s += std::to_string(r.safety_rows); return;
    case LogColumn::kSafetyViolation: appendFormat(s, "%.3f", r.safety_violation_m); return;
    case LogColumn::kSafetyFallback: s += r.safety_fallback ? '1' : '0'; return;
    case LogColumn::kPredictions: appendPredictions(s, r.predictions); return;
  }
}

using metrics::RowsByStep;
using RowsOfUav = std::vector<const StepRecord*>;  // ascending step

// Commands outside Table 1's box, or that moved more than one step's rate from the last one.
int boundViolations(const Scenario& scenario, const std::map<int, RowsOfUav>& by_uav) {
  const InputBounds& bounds = scenario.controller.bounds;
  const double max_dv = bounds.speed_rate_max_mps2 * scenario.dt_s;
  const double max_droll = bounds.roll_rate_max_radps * scenario.dt_s;
  int bound_violations = 0;
  for (const auto& [id, rows] : by_uav) {
    bool has_prev = false;
    double prev_v = 0, prev_g = 0;
    for (const UavSpec& u : scenario.uavs) {
      if (u.id == id) {
        has_prev = true;
        prev_v = u.initial.speed_mps;
        prev_g = u.initial.roll_rad;
        break;
      }
    }
    for (const StepRecord* rec : rows) {
      bool ok = commandInBox(rec->command, bounds);
      if (has_prev && !commandStepOk(prev_v, prev_g, rec->command, max_dv, max_droll)) ok = false;
      if (!ok) ++bound_violations;
      has_prev = true;
      prev_v = rec->command(kCmdSpeed);
      prev_g = rec->command(kCmdRoll);
    }
  }
  return bound_violations;
}

// Formation time: the start of the first streak of rows with e < tol that reaches t + hold.
bool formationTime(const RowsOfUav& rows, double tol, double hold, double& formation_t) {
  bool in_streak = false;
  double streak_start = 0;
  for (const StepRecord* rec : rows) {
    if (rec->distance_error_m < tol) {
      if (!in_streak) {
        in_streak = true;
        streak_start = rec->t_s;
      }
      if (rec->t_s >= streak_start + hold - kTimeTol) {
        formation_t = streak_start;
        return true;
      }
    } else {
      in_streak = false;
    }
  }
  return false;
}

nlohmann::json uavSummary(int id, const RowsOfUav& rows, const Scenario& scenario) {
  using nlohmann::json;
  json u;
  u["id"] = id;
  double formation_t = 0;
  const bool formed =
      formationTime(rows, scenario.formation_tolerance_m, scenario.formation_hold_s, formation_t);
  u["formation_time_s"] = optionalNumber(formed, formation_t);
  u["final_distance_error_m"] =
      rows.empty() ? json(nullptr) : json(rows.back()->distance_error_m);

  double max_after = 0, max_roll = 0;
  int obstacle_steps = 0, avoidance_steps = 0, failures = 0, safety_fallbacks = 0, time_bound = 0;
  double max_violation = 0;
  std::vector<int> iterations;
  std::vector<double> solve_us;
  std::map<int, int> ages;
  for (const StepRecord* rec : rows) {
    if (formed && rec->t_s >= formation_t - kTimeTol)
      max_after = std::max(max_after, rec->distance_error_m);
    max_roll = std::max(max_roll, std::abs(rec->command(kCmdRoll)));
    if (rec->obstacle_active) ++obstacle_steps;
    if (!rec->avoiding_ids.empty()) ++avoidance_steps;
    if (rec->fallback_used && !rec->safety_fallback) ++failures;
    if (rec->safety_fallback) ++safety_fallbacks;
    if (rec->solver_status == SolverStatus::kMaxTime) ++time_bound;
    if (rec->safety_violation_m > max_violation) max_violation = rec->safety_violation_m;
    iterations.push_back(rec->iterations);
    solve_us.push_back(rec->solve_us);
    for (int a : rec->plan_ages_steps) ++ages[a];
  }
  u["max_distance_error_after_formation_m"] = optionalNumber(formed, max_after);
  u["max_abs_cmd_roll_deg"] = optionalNumber(!rows.empty(), radToDeg(max_roll));
  u["obstacle_active_steps"] = obstacle_steps;
  u["avoidance_steps"] = avoidance_steps;
  u["solver_failures"] = failures;
  u["safety_fallbacks"] = safety_fallbacks;
  // Solves stopped by the CPU time bound (max_time_s), their point flown: where results could
  // depend on the machine's load.
  u["time_bound_hits"] = time_bound;
  u["max_safety_violation_m"] = max_violation;
  u["iterations_p50"] = nearestRank(iterations, 50);
  u["solve_us"] = {{"p50", nearestRank(solve_us, 50)},
                   {"p99", nearestRank(solve_us, 99)},
                   {"max", nearestRank(solve_us, 100)}};
  json hist = json::object();
  for (const auto& [age, count] : ages) hist[std::to_string(age)] = count;
  u["plan_age_steps"] = hist;
  return u;
}

// A number with `decimals` decimals, or "-" when the value is missing or null.
std::string num(const nlohmann::json& j, const char* key, int decimals) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, j[key].get<double>());
  return buf;
}

std::string integer(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "-";
  return std::to_string(j[key].get<long long>());
}

void cell(std::ostringstream& os, const std::string& text, int width) {
  const int pad = width - static_cast<int>(text.size());
  if (pad > 0) os << std::string(static_cast<std::size_t>(pad), ' ');
  os << text;
}

// The safety lines of formatResultTable: the continuous-time figures, with the sampled ones
// (at the log's rows) in brackets.
void safetyLines(std::ostringstream& os, const nlohmann::json& summary) {
  auto label = [&os](const char* text) {
    const std::string t(text);
    os << t << std::string(t.size() < 24 ? 24 - t.size() : 1, ' ');
  };
  auto metres = [&summary](const char* key) {
    const std::string v = num(summary, key, 2);
    return v == "-" ? v : v + " m";
  };
  label("min separation");
  if (summary.contains("min_separation_m") && summary["min_separation_m"].is_number()) {
    os << metres("min_separation_m");
    const auto& pair = summary["min_separation_pair"];
    if (pair.is_array() && pair.size() == 2 && pair[0].is_number() && pair[1].is_number())
      os << "  (UAV " << pair[0].get<int>() << " - UAV " << pair[1].get<int>() << ")";
    os << "  at t = " << num(summary, "min_separation_t_s", 1) << " s";
  } else {
    os << "-";
  }
  os << "  [sampled " << metres("min_separation_sampled_m") << "]\n";
  label("collisions");
  os << integer(summary, "collisions") << " steps  [sampled "
     << integer(summary, "collisions_sampled") << "]\n";
  label("min obstacle clearance");
  os << metres("min_obstacle_clearance_m") << "  [sampled "
     << metres("min_obstacle_clearance_sampled_m") << "]\n";
  label("obstacle incursions");
  os << integer(summary, "obstacle_incursions") << " rows  [sampled "
     << integer(summary, "obstacle_incursions_sampled") << "]\n";
}

}  // namespace

std::string logCsvHeader() {
  std::string s;
  for (std::size_t i = 0; i < kLogColumnCount; ++i) {
    if (i > 0) s += ',';
    s += kLogColumnNames[i];
  }
  return s + '\n';
}

std::string logCsvRow(const StepRecord& r) {
  std::string s;
  s.reserve(384);
  for (std::size_t i = 0; i < kLogColumnCount; ++i) {
    if (i > 0) s += ',';
    appendCell(s, r, logColumn(i));
  }
  s += '\n';
  return s;
}

nlohmann::json buildSummary(const Scenario& scenario, const std::vector<StepRecord>& records,
                            const RunInfo& info) {
  using nlohmann::json;

  // Group by step and id. A (step, id) that occurs twice counts once: the later record wins.
  RowsByStep by_step;
  for (const StepRecord& r : records) by_step[r.step][r.id] = &r;
  std::map<int, RowsOfUav> by_uav;
  for (const auto& [step, rows] : by_step) {
    for (const auto& [id, rec] : rows) by_uav[id].push_back(rec);
  }
  std::set<int> ids;
  for (const UavSpec& u : scenario.uavs) ids.insert(u.id);
  for (const auto& [id, rows] : by_uav) ids.insert(id);

  json out;
  out["scenario"] = scenario.name;
  out["mode"] = info.mode;
  out["clock"] = info.clock;
  out["qos_profile"] = info.qos_profile ? json(*info.qos_profile) : json(nullptr);
  out["disturbance"] = disturbanceJson(scenario.disturbance);  // what the vehicles flew in
  out["dt_s"] = scenario.dt_s;
  out["steps"] = by_step.size();
  out["wall_s"] = info.wall_s;
  out["formation_tolerance_m"] = scenario.formation_tolerance_m;
  // The safety figures in continuous time, over each step's segment (metrics_continuous.cpp),
  // and at the samples beside them (*_sampled).
  const metrics::SegmentsByStep segments = metrics::segmentsOf(by_step, scenario.controller);
  metrics::addSeparations(out, scenario, by_step, segments);
  metrics::addClearances(out, ObstacleSchedule(scenario.obstacles, info.obstacle_updates), by_step,
                         segments, scenario.steps());
  out["bound_violations"] = boundViolations(scenario, by_uav);
  out["communication"] = metrics::communicationSummary(by_step, info);
  out["steady_formation_error_m"] = metrics::steadyFormationError(by_step, scenario.duration_s);
  // Whether the test passed the start and each map change: judged beside the outcome.
  out["feasibility"] = feasibilityVerdict(scenario, records, info.obstacle_updates);
  // Whether every slot can be held through the reference turns (slot_flyability.hpp): where not,
  // a UAV's distance error in the turn is the mission's, not the controller's.
  json unflyable = json::array();
  for (const UnflyableSlot& s : unflyableSlots(scenario))
    unflyable.push_back({{"id", s.uav_id}, {"group", s.group}, {"from_s", s.turn.from_s},
                         {"to_s", s.turn.to_s}, {"speed_mps", s.speed_mps},
                         {"roll_deg", radToDeg(s.roll_rad)}});
  out["formation_possible"] = unflyable.empty();
  out["unflyable_slots"] = std::move(unflyable);

  const RowsOfUav none;  // a scenario's UAV without rows
  json uavs = json::array();
  for (int id : ids) {
    const auto it = by_uav.find(id);
    uavs.push_back(uavSummary(id, it != by_uav.end() ? it->second : none, scenario));
  }
  out["uavs"] = std::move(uavs);

  out["uav_count"] = ids.size();
  out["obstacle_count"] = scenario.obstacles.size();
  out["source_file"] = scenario.source_file;
  return out;
}

std::string formatResultTable(const nlohmann::json& summary) {
  std::ostringstream os;
  const nlohmann::json empty = nlohmann::json::object();
  os << "scenario " << (summary.contains("scenario") && summary["scenario"].is_string()
                            ? summary["scenario"].get<std::string>()
                            : std::string("-"))
     << "  steps " << integer(summary, "steps") << "  dt " << num(summary, "dt_s", 2) << " s"
     << "  tolerance " << num(summary, "formation_tolerance_m", 1) << " m\n";

  const int w[] = {4, 10, 10, 10, 9, 8, 8, 6, 10, 10};
  const char* headers[] = {"id",      "formed_s", "final_m", "worst_m",  "roll_deg",
                           "obst",    "avoid",    "fail",    "p50_us",   "p99_us"};
  for (int i = 0; i < 10; ++i) cell(os, headers[i], w[i] + (i > 0 ? 1 : 0));
  os << '\n';
  if (summary.contains("uavs") && summary["uavs"].is_array()) {
    for (const nlohmann::json& u : summary["uavs"]) {
      const nlohmann::json& su = u.contains("solve_us") ? u["solve_us"] : empty;
      const std::string cols[] = {integer(u, "id"),
                                  num(u, "formation_time_s", 1),
                                  num(u, "final_distance_error_m", 2),
                                  num(u, "max_distance_error_after_formation_m", 2),
                                  num(u, "max_abs_cmd_roll_deg", 2),
                                  integer(u, "obstacle_active_steps"),
                                  integer(u, "avoidance_steps"),
                                  integer(u, "solver_failures"),
                                  num(su, "p50", 1),
                                  num(su, "p99", 1)};
      for (int i = 0; i < 10; ++i) cell(os, cols[i], w[i] + (i > 0 ? 1 : 0));
      os << '\n';
    }
  }

  auto label = [&os](const char* text) {
    const std::string t(text);
    os << t << std::string(t.size() < 24 ? 24 - t.size() : 1, ' ');
  };
  safetyLines(os, summary);
  label("bound violations");
  os << integer(summary, "bound_violations") << " rows\n";
  label("wall time");
  os << num(summary, "wall_s", 3) << " s\n";
  return os.str();
}

}  // namespace skein
