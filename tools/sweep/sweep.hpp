#pragma once
// skein-sweep (Monte-Carlo campaigns): one row per run from its summary.json, the sweep's totals
// (sweep.json), its report (report.md) and its figures. The runs themselves are started by
// sweep_main.cpp.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace skein::sweep {

// One run of the sweep: what sweep.csv holds.
struct RunRow {
  std::uint64_t seed = 0;
  int exit_code = -1;       // of skein-sim (128 + signal when killed)
  bool completed = false;   // exit 0 and summary.json read
  std::string error;        // why not completed ("" when completed)
  std::int64_t collisions = 0, incursions = 0, bound_violations = 0, solver_failures = 0;
  std::int64_t time_bound_hits = 0;  // solves the CPU time bound stopped, over the UAVs
  std::optional<double> min_separation_m, min_clearance_m;  // unset: no pair / no obstacle
  // The same figures at the 0.5 s samples only (the ones above are in continuous time).
  std::int64_t collisions_sampled = 0, incursions_sampled = 0;
  std::optional<double> min_separation_sampled_m, min_clearance_sampled_m;
  // summary.json's feasibility.feasible: the start-feasibility test passed the start and every
  // map change (unset: the summary has no verdict).
  std::optional<bool> feasible;
  std::optional<double> formation_time_s;  // the last UAV's; unset when some UAV never formed
  int uavs_formed = 0, uavs = 0;
  std::optional<double> solve_p99_us;      // the largest over the UAVs
  // The world's effect: steady formation error (RMS over the last quarter), the prediction error
  // of the plans in use (p50, p99) and the plans the communication model lost.
  std::optional<double> formation_error_rms_m, prediction_error_p50_m, prediction_error_p99_m;
  std::int64_t plans_lost = 0;
  double wall_s = 0;                        // spawn to exit, measured by skein-sweep
  bool kept = false;                        // runs/SEED/ left on disk

  bool unsafe() const { return completed && (collisions > 0 || incursions > 0); }
  bool passedTest() const { return completed && feasible.value_or(false); }
  bool allFormed() const { return completed && uavs > 0 && uavs_formed == uavs; }
};

// Completed runs with a value of `get`, ascending by value (ties by seed).
template <typename Get>
std::vector<const RunRow*> ascending(const std::vector<RunRow>& rows, Get get) {
  std::vector<const RunRow*> out;
  for (const RunRow& r : rows)
    if (r.completed && get(r)) out.push_back(&r);
  std::stable_sort(out.begin(), out.end(), [&](const RunRow* a, const RunRow* b) {
    return *get(*a) != *get(*b) ? *get(*a) < *get(*b) : a->seed < b->seed;
  });
  return out;
}

// Completed runs, the slowest to form first: those where fewer UAVs formed, then by formation
// time descending (ties by seed).
std::vector<const RunRow*> byFormationTime(const std::vector<RunRow>& rows);

// Fills the summary's fields of `row` from summary.json (buildSummary's schema) and sets
// completed. Throws std::runtime_error naming the key when the summary lacks one.
void readSummary(const nlohmann::json& summary, RunRow& row);

std::string csvHeader();
std::string csvRow(const RunRow& row);  // with the trailing newline

// What the sweep was asked to do (for sweep.json and report.md).
struct SweepSettings {
  std::string scenario_path, scenario_name;
  std::string generate;  // "" (--random-init runs), "v" or "grid"
  std::string family;    // "" or a sweep family (scenario_families.hpp): drawn per seed
  int generate_uavs = 0;
  std::uint64_t seed_from = 0, seed_to = 0;
  int jobs = 1;
  std::string sim_path, qos_path;  // qos_path: this sweep's (one of --qos's files)
  std::string avoidance;  // passed to skein-sim --avoidance (empty: the scenario's)
  std::string disturbance;  // passed to skein-sim --disturbance (empty: the scenario's)
  std::optional<std::uint64_t> delay_seed;
  double duration_s = 0;
  double formed_by_s = 0;
  double collision_distance_m = 0;  // 2 d_M
  std::string command_line;
};

// The totals of sweep.json. `rows` in any order.
nlohmann::json totalsJson(const SweepSettings& settings, const std::vector<RunRow>& rows,
                          double wall_s, bool interrupted);

// The text of report.md; `figures` are the PNGs (relative to the sweep folder) that were drawn
// and `figure_notes` the failures to mention.
std::string reportMarkdown(const SweepSettings& settings, const nlohmann::json& totals,
                           const std::vector<RunRow>& rows, const std::vector<std::string>& figures,
                           const std::vector<std::string>& figure_notes);

// The one line printed at the end.
std::string summaryLine(const SweepSettings& settings, const nlohmann::json& totals,
                        const std::string& out_dir);

// DIR/plots/min_separation_cdf.{png,svg} and formation_time_cdf.{png,svg}, drawn by `gnuplot`.
// Returns the PNGs made (relative to DIR); appends a message per figure not drawn to `failures`.
std::vector<std::string> drawFigures(const std::filesystem::path& dir, const SweepSettings& settings,
                                     const std::vector<RunRow>& rows, const std::string& gnuplot,
                                     std::vector<std::string>& failures);

}  // namespace skein::sweep
