// skein-sweep's report.md and the line it prints at the end, from the totals of sweep.json and
// the rows of the runs.
#include <sstream>

#include "plot_internal.hpp"
#include "sweep.hpp"

namespace skein::sweep {

namespace {

using nlohmann::json;

std::string seedList(const json& seeds) {
  std::string out;
  for (const json& s : seeds) out += (out.empty() ? "" : ", ") + std::to_string(s.get<std::uint64_t>());
  return out;
}

std::string numOr(const json& j, const char* key, const char* f, const std::string& none = "-") {
  return j.is_object() && j.contains(key) && j[key].is_number() ? plots::fmt(f, j[key].get<double>())
                                                                  : none;
}

std::string cell(const std::optional<double>& v, const char* f, const std::string& none = "-") {
  return v ? plots::fmt(f, *v) : none;
}

std::string folderCell(const RunRow& r) {
  return r.kept ? "[runs/" + std::to_string(r.seed) + "/](runs/" + std::to_string(r.seed) + "/)" : "-";
}

// "12.34 m (seed 7)" of a worst-run entry of sweep.json, "-" when there is none.
std::string valueAndSeed(const json& w, const char* key, const char* f, const char* unit) {
  return w.is_null() ? "-"
                     : numOr(w, key, f) + " " + unit + " (seed " + std::to_string(w["seed"].get<std::uint64_t>()) +
                           ")";
}

// The title, the command line and how every run was made.
void reportIntro(std::ostringstream& os, const SweepSettings& s, const json& t) {
  const std::string seeds = std::to_string(s.seed_from) + ".." + std::to_string(s.seed_to);
  os << "# Sweep of " << s.scenario_name << ", seeds " << seeds << "\n\n"
     << "```\n" << s.command_line << "\n```\n\n";
  if (!s.family.empty())
    os << "Every run: the world of family `" << s.family << "` drawn from `" << s.scenario_path
       << "` for the seed (as `skein-scenario --base " << s.scenario_path << " --family " << s.family
       << " --seed SEED` makes it), flown by `skein-sim` with its map update if it has one.";
  else if (s.generate.empty())
    os << "Every run: `skein-sim --scenario " << s.scenario_path
       << " --random-init SEED`: the initial states drawn from the scenario's `random_init` box.";
  else
    os << "Every run: the scenario generated from `" << s.scenario_path << "` with `--layout "
       << s.generate << " --uavs " << s.generate_uavs << " --seed SEED` (as `skein-scenario` makes it), "
       << "flown by `skein-sim` as generated.";
  os << " Delay model: " << (s.qos_path.empty() ? "the scenario's" : "`" + s.qos_path + "`");
  if (s.delay_seed) os << ", seed " << *s.delay_seed;
  os << ". Avoidance: " << (s.avoidance.empty() ? "the scenario's" : "`" + s.avoidance + "`");
  if (!s.disturbance.empty()) os << ". Disturbance: `" << s.disturbance << "`";
  os << ". " << s.jobs << " at a time, " << plots::fmt("%.1f", t["wall_s"].get<double>()) << " s in all.";
  if (t["interrupted"].get<bool>())
    os << " **Interrupted**: " << t["runs"].get<std::size_t>() << " of "
       << t["runs_planned"].get<std::uint64_t>() << " runs recorded.";
  os << "\n\n";
}

// The totals of sweep.json as a table, then the unsafe seeds.
void reportTotals(std::ostringstream& os, const SweepSettings& s, const json& t) {
  os << "## Totals\n\n| | |\n|---|---|\n";
  os << "| runs | " << t["runs"].get<std::size_t>() << " (" << t["completed_runs"].get<std::size_t>()
     << " completed, " << t["failed_runs"].get<std::size_t>() << " failed" << ") |\n";
  os << "| runs with collisions (continuous-time separation < 2 d_M = " << plots::fmt("%g", s.collision_distance_m)
     << " m) | " << t["runs_with_collisions"].get<std::size_t>() << " |\n";
  os << "| runs with obstacle incursions | " << t["runs_with_incursions"].get<std::size_t>() << " |\n";
  os << "| runs in which every UAV formed by " << plots::fmt("%g", s.formed_by_s) << " s | "
     << t["runs_all_formed_by"].get<std::size_t>() << " |\n";
  os << "| runs in which some UAV never formed | " << t["runs_not_formed"].get<std::size_t>() << " |\n";
  os << "| worst min separation (continuous time) | " << valueAndSeed(t["worst_min_separation"], "min_separation_m", "%.2f", "m")
     << " |\n";
  os << "| worst min obstacle clearance (continuous time) | "
     << valueAndSeed(t["worst_min_clearance"], "min_clearance_m", "%.2f", "m") << " |\n";
  const json& ft = t["formation_time_s"];
  os << "| formation time p50 / p99 / max (the last UAV's, over the " << ft["runs"].get<std::size_t>()
     << " runs that formed) | " << numOr(ft, "p50", "%.1f") << " / " << numOr(ft, "p99", "%.1f")
     << " / " << numOr(ft, "max", "%.1f") << " s";
  if (ft["max_seed"].is_number()) os << " (seed " << ft["max_seed"].get<std::uint64_t>() << ")";
  os << " |\n";
  os << "| solver failures | " << t["solver_failures"].get<std::int64_t>() << " in "
     << t["runs_with_solver_failures"].get<std::size_t>() << " runs |\n";
  os << "| solves stopped by the CPU time bound (max_time_s) | "
     << t["time_bound_hits"].get<std::int64_t>() << " in "
     << t["runs_with_time_bound_hits"].get<std::size_t>() << " runs |\n";
  os << "| largest solve-time p99 | " << valueAndSeed(t["largest_solve_p99"], "solve_p99_us", "%.1f", "us")
     << " |\n";
  os << "| runs with bound violations | " << t["runs_with_bound_violations"].get<std::size_t>() << " |\n\n";
  if (!t["collision_seeds"].empty()) os << "Seeds with collisions: " << seedList(t["collision_seeds"]) << ".\n\n";
  if (!t["incursion_seeds"].empty()) os << "Seeds with incursions: " << seedList(t["incursion_seeds"]) << ".\n\n";
}

std::string worstEntry(const json& w, const char* count, const char* figure) {
  if (w.is_null()) return "-";
  return "seed " + std::to_string(w["seed"].get<std::uint64_t>()) + " (" +
         std::to_string(w[count].get<std::int64_t>()) + " " + count + ", " + numOr(w, figure, "%.2f") + " m)";
}

// The start-feasibility test beside the outcomes: what it rejected, the runs it passed, all runs.
void reportFeasibility(std::ostringstream& os, const json& t) {
  const json& f = t["feasibility"];
  os << "## Start feasibility\n\nThe test (checkStartFeasibility, summary.json's `feasibility`) on "
     << "each run's start and at each map change: it rejected " << f["runs_rejected"].get<std::size_t>()
     << " of " << f["runs_judged"].get<std::size_t>() << " runs ("
     << (f["rejected_share"].is_number() ? plots::fmt("%.1f", 100 * f["rejected_share"].get<double>()) : "-")
     << " %)" << (f["rejected_seeds"].empty() ? "" : ": seeds " + seedList(f["rejected_seeds"])) << ".\n\n"
     << "| runs | count | with collisions | with incursions | worst by collisions | worst by incursions |\n"
     << "|---|---:|---:|---:|---|---|\n";
  for (const char* which : {"passed", "all"}) {
    const json& g = f[which];
    os << "| " << (std::string(which) == "passed" ? "the test passed" : "all") << " | "
       << g["runs"].get<std::size_t>() << " | " << g["runs_with_collisions"].get<std::size_t>() << " | "
       << g["runs_with_incursions"].get<std::size_t>() << " | "
       << worstEntry(g["worst_collisions"], "collisions", "min_separation_m") << " | "
       << worstEntry(g["worst_incursions"], "incursions", "min_clearance_m") << " |\n";
  }
  os << "\nColumns of sweep.csv: collisions, incursions, min_separation_m and min_clearance_m are in "
     << "continuous time (between the samples too); the *_sampled columns are the same figures at "
     << "the 0.5 s samples only; feasible is the test's verdict (1 passed, 0 rejected).\n\n";
}

void reportFailedRuns(std::ostringstream& os, const std::vector<RunRow>& rows) {
  bool any_failed = false;
  for (const RunRow& r : rows) {
    if (r.completed) continue;
    if (!any_failed) os << "### Failed runs\n\n";
    any_failed = true;
    os << "- seed " << r.seed << ": " << r.error << (r.kept ? " (folder `runs/" + std::to_string(r.seed) + "/`)" : "")
       << "\n";
  }
  if (any_failed) os << "\n";
}

// The five worst seeds by min separation and by formation time.
void reportWorstSeeds(std::ostringstream& os, const std::vector<RunRow>& rows) {
  os << "## Worst seeds\n\nBy min separation:\n\n"
     << "| seed | min separation [m] | collisions | min clearance [m] | formation time [s] | folder |\n"
     << "|---:|---:|---:|---:|---:|---|\n";
  const auto sep = ascending(rows, [](const RunRow& r) { return r.min_separation_m; });
  for (std::size_t i = 0; i < sep.size() && i < 5; ++i) {
    const RunRow& r = *sep[i];
    os << "| " << r.seed << " | " << cell(r.min_separation_m, "%.2f") << " | " << r.collisions << " | "
       << cell(r.min_clearance_m, "%.2f") << " | " << cell(r.formation_time_s, "%.1f", "never") << " | "
       << folderCell(r) << " |\n";
  }
  os << "\nBy formation time (the last UAV's; \"never\": some UAV never formed):\n\n"
     << "| seed | formation time [s] | UAVs formed | min separation [m] | folder |\n"
     << "|---:|---:|---:|---:|---|\n";
  const auto slow = byFormationTime(rows);
  for (std::size_t i = 0; i < slow.size() && i < 5; ++i) {
    const RunRow& r = *slow[i];
    os << "| " << r.seed << " | " << cell(r.formation_time_s, "%.1f", "never") << " | " << r.uavs_formed
       << "/" << r.uavs << " | " << cell(r.min_separation_m, "%.2f") << " | " << folderCell(r) << " |\n";
  }
}

// The commands that fly one seed again, with the sweep's options.
void reportRerun(std::ostringstream& os, const SweepSettings& s) {
  const std::string sim_options = (s.qos_path.empty() ? "" : " --qos " + s.qos_path) +
                                  (s.delay_seed ? " --delay-seed " + std::to_string(*s.delay_seed) : "") +
                                  (s.avoidance.empty() ? "" : " --avoidance " + s.avoidance) +
                                  (s.disturbance.empty() ? "" : " --disturbance '" + s.disturbance + "'");
  os << "\nTo fly one seed again with its figures: ";
  if (!s.family.empty())
    os << "`skein-scenario --base " << s.scenario_path << " --family " << s.family
       << " --seed SEED --out DIR/scenario.yaml` (it names the map update it writes), then `skein-sim "
       << "--scenario DIR/scenario.yaml" << sim_options << " [--obstacles-at STEP:MAP] --out DIR`.\n";
  else if (s.generate.empty())
    os << "`skein-sim --scenario " << s.scenario_path << " --random-init SEED" << sim_options
       << " --out DIR`.\n";
  else
    os << "`skein-scenario --base " << s.scenario_path << " --layout " << s.generate << " --uavs "
       << s.generate_uavs << " --seed SEED --out DIR/scenario.yaml`, then `skein-sim --scenario "
       << "DIR/scenario.yaml" << sim_options << " --out DIR`.\n";
}

}  // namespace

std::string reportMarkdown(const SweepSettings& s, const json& t, const std::vector<RunRow>& rows,
                           const std::vector<std::string>& figures,
                           const std::vector<std::string>& figure_notes) {
  std::ostringstream os;
  reportIntro(os, s, t);
  reportTotals(os, s, t);
  reportFeasibility(os, t);
  reportFailedRuns(os, rows);
  reportWorstSeeds(os, rows);
  reportRerun(os, s);
  if (!figures.empty() || !figure_notes.empty()) {
    os << "\n## Figures\n\n";
    for (const std::string& f : figures) os << "![" << f << "](" << f << ")\n\n";
    for (const std::string& n : figure_notes) os << "- not drawn: " << n << "\n";
  }
  return os.str();
}

std::string summaryLine(const SweepSettings& s, const json& t, const std::string& out_dir) {
  const json& ft = t["formation_time_s"];
  std::ostringstream os;
  os << "skein-sweep: " << t["runs"].get<std::size_t>() << " runs, " << t["failed_runs"].get<std::size_t>()
     << " failed, " << t["runs_with_collisions"].get<std::size_t>() << " with collisions, "
     << t["runs_with_incursions"].get<std::size_t>() << " with incursions, "
     << t["runs_all_formed_by"].get<std::size_t>() << " all formed by " << plots::fmt("%g", s.formed_by_s)
     << " s; worst min separation " << valueAndSeed(t["worst_min_separation"], "min_separation_m", "%.2f", "m")
     << "; formation time p50 " << numOr(ft, "p50", "%.1f") << " s, p99 " << numOr(ft, "p99", "%.1f")
     << " s; " << plots::fmt("%.1f", t["wall_s"].get<double>()) << " s; results in " << out_dir << "/\n";
  return os.str();
}

}  // namespace skein::sweep
