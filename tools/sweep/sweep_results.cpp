// skein-sweep's results: a row per run from its summary.json, sweep.csv's text and the totals of
// sweep.json.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "plot_internal.hpp"
#include "skein/eval/metrics.hpp"
#include "sweep.hpp"

namespace skein::sweep {

namespace {

using nlohmann::json;

// `where` is the path of `j` in the summary ("", "uavs[2].", ...), for the messages.
const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw std::runtime_error("summary.json: no \"" + where + key + "\"");
  return j[key];
}

std::optional<double> optionalNumber(const json& j, const char* key, const std::string& where) {
  const json& v = field(j, key, where);
  if (v.is_null()) return std::nullopt;
  if (!v.is_number())
    throw std::runtime_error("summary.json: \"" + where + key + "\" is not a number or null");
  return v.get<double>();
}

std::int64_t count(const json& j, const char* key, const std::string& where) {
  const json& v = field(j, key, where);
  if (!v.is_number_integer())
    throw std::runtime_error("summary.json: \"" + where + key + "\" is not an integer");
  return v.get<std::int64_t>();
}

// Shortest text that reads back to the same double, so that sweep.csv equals summary.json.
std::string roundTrip(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string optionalText(const std::optional<double>& v) { return v ? roundTrip(*v) : ""; }

json optionalJson(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

const char* statusOf(const RunRow& r) {
  if (!r.completed) return "failed";
  return r.unsafe() ? "unsafe" : "ok";
}

std::vector<std::uint64_t> seedsWhere(const std::vector<RunRow>& rows, bool (*pred)(const RunRow&)) {
  std::vector<std::uint64_t> out;
  for (const RunRow& r : rows)
    if (pred(r)) out.push_back(r.seed);
  return out;
}

// The sweep as it was asked for.
void putSettings(json& out, const SweepSettings& s, double wall_s, bool interrupted) {
  out["scenario"] = s.scenario_path;
  out["scenario_name"] = s.scenario_name;
  out["mode"] = !s.family.empty() ? "family" : s.generate.empty() ? "random-init" : "generate";
  out["family"] = s.family.empty() ? json(nullptr) : json(s.family);
  out["generate"] = s.generate.empty() ? json(nullptr)
                                       : json{{"layout", s.generate}, {"uavs", s.generate_uavs}};
  out["seeds"] = {{"from", s.seed_from}, {"to", s.seed_to}};
  out["jobs"] = s.jobs;
  out["sim"] = s.sim_path;
  out["qos"] = s.qos_path.empty() ? json(nullptr) : json(s.qos_path);
  out["avoidance"] = s.avoidance.empty() ? json(nullptr) : json(s.avoidance);
  out["delay_seed"] = s.delay_seed ? json(*s.delay_seed) : json(nullptr);
  out["duration_s"] = s.duration_s;
  out["formed_by_s"] = s.formed_by_s;
  out["collision_distance_m"] = s.collision_distance_m;
  out["interrupted"] = interrupted;
  out["wall_s"] = wall_s;
}

// How many runs, and which seeds, failed, were unsafe, did not form or had solver failures.
void putCounts(json& out, const SweepSettings& s, const std::vector<RunRow>& rows) {
  out["runs_planned"] = s.seed_to - s.seed_from + 1;
  out["runs"] = rows.size();
  out["completed_runs"] = seedsWhere(rows, [](const RunRow& r) { return r.completed; }).size();
  out["failed_seeds"] = seedsWhere(rows, [](const RunRow& r) { return !r.completed; });
  out["failed_runs"] = out["failed_seeds"].size();
  out["collision_seeds"] =
      seedsWhere(rows, [](const RunRow& r) { return r.completed && r.collisions > 0; });
  out["runs_with_collisions"] = out["collision_seeds"].size();
  out["incursion_seeds"] =
      seedsWhere(rows, [](const RunRow& r) { return r.completed && r.incursions > 0; });
  out["runs_with_incursions"] = out["incursion_seeds"].size();
  out["unsafe_runs"] = seedsWhere(rows, [](const RunRow& r) { return r.unsafe(); }).size();
  out["not_formed_seeds"] =
      seedsWhere(rows, [](const RunRow& r) { return r.completed && !r.allFormed(); });
  out["runs_not_formed"] = out["not_formed_seeds"].size();
  std::size_t formed_by = 0;
  std::int64_t failures = 0;
  std::size_t runs_failures = 0, runs_bounds = 0, runs_time_bound = 0;
  std::int64_t time_bound = 0;
  for (const RunRow& r : rows) {
    if (r.allFormed() && *r.formation_time_s <= s.formed_by_s + 1e-9) ++formed_by;
    failures += r.solver_failures;
    runs_failures += r.solver_failures > 0;
    runs_bounds += r.bound_violations > 0;
    time_bound += r.time_bound_hits;
    runs_time_bound += r.time_bound_hits > 0;
  }
  out["runs_all_formed_by"] = formed_by;
  out["solver_failures"] = failures;
  out["runs_with_solver_failures"] = runs_failures;
  out["runs_with_bound_violations"] = runs_bounds;
  out["time_bound_hits"] = time_bound;
  out["runs_with_time_bound_hits"] = runs_time_bound;
}

// The steady formation error over the runs (p50, worst), the prediction errors and plans lost.
void putWorld(json& out, const std::vector<RunRow>& rows) {
  std::vector<double> steady, pred50, pred99;
  std::int64_t lost = 0;
  for (const RunRow& r : rows) {
    if (!r.completed) continue;
    if (r.formation_error_rms_m) steady.push_back(*r.formation_error_rms_m);
    if (r.prediction_error_p50_m) pred50.push_back(*r.prediction_error_p50_m);
    if (r.prediction_error_p99_m) pred99.push_back(*r.prediction_error_p99_m);
    lost += r.plans_lost;
  }
  const auto worst = ascending(rows, [](const RunRow& r) { return r.formation_error_rms_m; });
  out["steady_formation_error_rms_m"] = {
      {"runs", steady.size()}, {"p50", nearestRank(steady, 50)}, {"max", nearestRank(steady, 100)},
      {"max_seed", worst.empty() ? json(nullptr) : json(worst.back()->seed)}};
  out["prediction_error_m"] = {{"p50_of_runs_p50", nearestRank(pred50, 50)},
                               {"max_of_runs_p99", nearestRank(pred99, 100)}};
  out["plans_lost"] = lost;
}

// The extreme runs: the worst separation and clearance, the largest solve time, the formation
// times and the five worst seeds by separation and by formation time.
void putExtremes(json& out, const std::vector<RunRow>& rows) {
  const auto sep = ascending(rows, [](const RunRow& r) { return r.min_separation_m; });
  out["worst_min_separation"] =
      sep.empty() ? json(nullptr)
                  : json{{"seed", sep[0]->seed}, {"min_separation_m", *sep[0]->min_separation_m}};
  const auto clear = ascending(rows, [](const RunRow& r) { return r.min_clearance_m; });
  out["worst_min_clearance"] =
      clear.empty() ? json(nullptr)
                    : json{{"seed", clear[0]->seed}, {"min_clearance_m", *clear[0]->min_clearance_m}};
  const auto solve = ascending(rows, [](const RunRow& r) { return r.solve_p99_us; });
  out["largest_solve_p99"] =
      solve.empty() ? json(nullptr)
                    : json{{"seed", solve.back()->seed}, {"solve_p99_us", *solve.back()->solve_p99_us}};

  // Over the runs in which every UAV formed (the others are counted in runs_not_formed).
  const auto formed = ascending(rows, [](const RunRow& r) { return r.formation_time_s; });
  std::vector<double> times;
  for (const RunRow* r : formed) times.push_back(*r->formation_time_s);
  out["formation_time_s"] = {{"runs", times.size()},
                             {"p50", nearestRank(times, 50)},
                             {"p99", nearestRank(times, 99)},
                             {"max", times.empty() ? json(nullptr) : json(times.back())},
                             {"max_seed", formed.empty() ? json(nullptr) : json(formed.back()->seed)}};

  json worst_sep = json::array();
  for (std::size_t i = 0; i < sep.size() && i < 5; ++i)
    worst_sep.push_back({{"seed", sep[i]->seed},
                         {"min_separation_m", *sep[i]->min_separation_m},
                         {"collisions", sep[i]->collisions}});
  out["worst_by_min_separation"] = worst_sep;
  const auto slow = byFormationTime(rows);
  json worst_formed = json::array();
  for (std::size_t i = 0; i < slow.size() && i < 5; ++i)
    worst_formed.push_back({{"seed", slow[i]->seed},
                            {"formation_time_s", optionalJson(slow[i]->formation_time_s)},
                            {"uavs_formed", slow[i]->uavs_formed},
                            {"uavs", slow[i]->uavs}});
  out["worst_by_formation_time"] = worst_formed;
  putWorld(out, rows);
}

// Collisions and incursions over `rows` passing `pred`: runs with each, their seeds and the worst
// run of each (most collision steps / incursion rows, then the lowest figure, by seed).
json safetyOver(const std::vector<RunRow>& rows, bool (*pred)(const RunRow&)) {
  json out;
  std::size_t runs = 0;
  const RunRow *worst_c = nullptr, *worst_i = nullptr;
  std::vector<std::uint64_t> cs, is;
  for (const RunRow& r : rows) {
    if (!pred(r)) continue;
    ++runs;
    if (r.collisions > 0) cs.push_back(r.seed);
    if (r.incursions > 0) is.push_back(r.seed);
    if (r.collisions > 0 && (!worst_c || r.collisions > worst_c->collisions)) worst_c = &r;
    if (r.incursions > 0 && (!worst_i || r.incursions > worst_i->incursions)) worst_i = &r;
  }
  out["runs"] = runs;
  out["runs_with_collisions"] = cs.size();
  out["collision_seeds"] = cs;
  out["runs_with_incursions"] = is.size();
  out["incursion_seeds"] = is;
  out["worst_collisions"] = worst_c ? json{{"seed", worst_c->seed}, {"collisions", worst_c->collisions},
                                           {"min_separation_m", optionalJson(worst_c->min_separation_m)}}
                                    : json(nullptr);
  out["worst_incursions"] = worst_i ? json{{"seed", worst_i->seed}, {"incursions", worst_i->incursions},
                                           {"min_clearance_m", optionalJson(worst_i->min_clearance_m)}}
                                    : json(nullptr);
  return out;
}

// The start-feasibility test beside the outcomes: the share of runs it rejected, and the
// collisions and incursions over the runs it passed and over all.
void putFeasibility(json& out, const std::vector<RunRow>& rows) {
  std::size_t judged = 0, rejected = 0;
  for (const RunRow& r : rows) {
    judged += r.completed && r.feasible.has_value();
    rejected += r.completed && r.feasible.has_value() && !*r.feasible;
  }
  out["feasibility"] = {
      {"runs_judged", judged},
      {"runs_rejected", rejected},
      {"rejected_share", judged > 0 ? json(static_cast<double>(rejected) / judged) : json(nullptr)},
      {"rejected_seeds", seedsWhere(rows, [](const RunRow& r) { return r.completed && r.feasible && !*r.feasible; })},
      {"passed", safetyOver(rows, [](const RunRow& r) { return r.passedTest(); })},
      {"all", safetyOver(rows, [](const RunRow& r) { return r.completed; })}};
}

// The steady formation error and the communication figures (summaries before issue 28 have
// neither: left unset).
void readWorld(const json& summary, RunRow& row) {
  row.formation_error_rms_m.reset();
  row.prediction_error_p50_m.reset();
  row.prediction_error_p99_m.reset();
  row.plans_lost = 0;
  if (summary.contains("steady_formation_error_m"))
    row.formation_error_rms_m = optionalNumber(summary["steady_formation_error_m"], "rms", "steady_formation_error_m.");
  if (!summary.contains("communication")) return;
  const json& c = summary["communication"];
  const json& e = field(c, "prediction_error_m", "communication.");
  row.prediction_error_p50_m = optionalNumber(e, "p50", "communication.prediction_error_m.");
  row.prediction_error_p99_m = optionalNumber(e, "p99", "communication.prediction_error_m.");
  if (field(c, "plans_lost", "communication.").is_number_integer()) row.plans_lost = count(c, "plans_lost", "communication.");
}

}  // namespace

std::vector<const RunRow*> byFormationTime(const std::vector<RunRow>& rows) {
  std::vector<const RunRow*> out;
  for (const RunRow& r : rows)
    if (r.completed) out.push_back(&r);
  auto missing = [](const RunRow* r) { return r->uavs - r->uavs_formed; };
  std::stable_sort(out.begin(), out.end(), [&](const RunRow* a, const RunRow* b) {
    if (missing(a) != missing(b)) return missing(a) > missing(b);
    const double ta = a->formation_time_s.value_or(0), tb = b->formation_time_s.value_or(0);
    return ta != tb ? ta > tb : a->seed < b->seed;
  });
  return out;
}


void readSummary(const json& summary, RunRow& row) {
  row.collisions = count(summary, "collisions", "");
  row.incursions = count(summary, "obstacle_incursions", "");
  row.bound_violations = count(summary, "bound_violations", "");
  row.min_separation_m = optionalNumber(summary, "min_separation_m", "");
  row.min_clearance_m = optionalNumber(summary, "min_obstacle_clearance_m", "");
  row.collisions_sampled = count(summary, "collisions_sampled", "");
  row.incursions_sampled = count(summary, "obstacle_incursions_sampled", "");
  row.min_separation_sampled_m = optionalNumber(summary, "min_separation_sampled_m", "");
  row.min_clearance_sampled_m = optionalNumber(summary, "min_obstacle_clearance_sampled_m", "");
  row.feasible.reset();
  if (summary.contains("feasibility")) {
    const json& f = field(field(summary, "feasibility", ""), "feasible", "feasibility.");
    if (!f.is_boolean()) throw std::runtime_error("summary.json: \"feasibility.feasible\" is not a boolean");
    row.feasible = f.get<bool>();
  }
  const json& uavs = field(summary, "uavs", "");
  if (!uavs.is_array()) throw std::runtime_error("summary.json: \"uavs\" is not an array");
  row.uavs = static_cast<int>(uavs.size());
  row.uavs_formed = 0;
  row.solver_failures = 0;
  row.time_bound_hits = 0;
  row.solve_p99_us.reset();
  double last_formed = 0;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    const std::string where = "uavs[" + std::to_string(i) + "].";
    const json& u = uavs[i];
    if (const auto t = optionalNumber(u, "formation_time_s", where)) {
      ++row.uavs_formed;
      last_formed = std::max(last_formed, *t);
    }
    row.solver_failures += count(u, "solver_failures", where);
    if (u.contains("time_bound_hits")) row.time_bound_hits += count(u, "time_bound_hits", where);
    if (const auto p99 = optionalNumber(field(u, "solve_us", where), "p99", where + "solve_us."))
      row.solve_p99_us = std::max(row.solve_p99_us.value_or(*p99), *p99);
  }
  row.formation_time_s.reset();
  if (row.uavs > 0 && row.uavs_formed == row.uavs) row.formation_time_s = last_formed;
  readWorld(summary, row);
  row.completed = true;
  row.error.clear();
}

std::string csvHeader() {
  return "seed,exit_code,collisions,incursions,min_separation_m,min_clearance_m,formation_time_s,"
         "uavs_formed,uavs,solver_failures,solve_p99_us,bound_violations,wall_s,status,feasible,"
         "collisions_sampled,incursions_sampled,min_separation_sampled_m,min_clearance_sampled_m,"
         "time_bound_hits,formation_error_rms_m,prediction_error_p50_m,prediction_error_p99_m,plans_lost\n";
}

std::string csvRow(const RunRow& r) {
  std::ostringstream os;
  os << r.seed << ',' << r.exit_code << ',';
  if (r.completed)
    os << r.collisions << ',' << r.incursions << ',' << optionalText(r.min_separation_m) << ','
       << optionalText(r.min_clearance_m) << ',' << optionalText(r.formation_time_s) << ','
       << r.uavs_formed << ',' << r.uavs << ',' << r.solver_failures << ','
       << optionalText(r.solve_p99_us) << ',' << r.bound_violations << ',';
  else
    os << ",,,,,,,,,,";
  os << plots::fmt("%.3f", r.wall_s) << ',' << statusOf(r) << ',';
  if (r.completed)  // new columns at the end: scripts reading the old ones by position still work
    os << (r.feasible ? (*r.feasible ? "1" : "0") : "") << ',' << r.collisions_sampled << ','
       << r.incursions_sampled << ',' << optionalText(r.min_separation_sampled_m) << ','
       << optionalText(r.min_clearance_sampled_m) << ',' << r.time_bound_hits << ','
       << optionalText(r.formation_error_rms_m) << ',' << optionalText(r.prediction_error_p50_m) << ','
       << optionalText(r.prediction_error_p99_m) << ',' << r.plans_lost;
  else
    os << ",,,,,,,,,";
  os << '\n';
  return os.str();
}

json totalsJson(const SweepSettings& s, const std::vector<RunRow>& rows, double wall_s,
                bool interrupted) {
  json out;
  putSettings(out, s, wall_s, interrupted);
  putCounts(out, s, rows);
  putExtremes(out, rows);
  putFeasibility(out, rows);
  return out;
}

}  // namespace skein::sweep
