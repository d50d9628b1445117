// skein-sweep: a Monte-Carlo campaign. Runs skein-sim once per seed (as child processes, at most
// --jobs at a time), each with its initial states drawn by --random-init SEED or on a scenario
// generated for that seed, and gathers the runs' summaries into DIR/sweep.csv, DIR/sweep.json,
// DIR/report.md and DIR/plots/.
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "skein/process/cli.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_families.hpp"
#include "skein/scenario/scenario_generator.hpp"
#include "sweep.hpp"
#include "sweep_run.hpp"
#include "sweep_study.hpp"

namespace fs = std::filesystem;
using skein::sweep::Options;
using skein::sweep::RunRow;

namespace {

using skein::kExitBadInput;
using skein::kExitOk;
using skein::kExitRunFailed;
using skein::kExitInterrupted;
using skein::kExitSweepNotFormed;
using skein::kExitSweepUnsafe;
using skein::kExitSweepUnsafeFeasible;

// Thrown for bad input: the message names the option and the value.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::uint64_t parseSeed(const std::string& text, const std::string& option, const std::string& value) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto res = std::from_chars(text.data(), end, v);
  if (text.empty() || res.ec != std::errc() || res.ptr != end)
    throw BadInput(option + " " + value + ": '" + text + "' is not a seed (a whole number from 0 to " +
                   std::to_string(UINT64_MAX) + ")");
  return v;
}

// "A..B" or "A".
std::pair<std::uint64_t, std::uint64_t> parseSeedRange(const std::string& text) {
  const auto dots = text.find("..");
  if (dots == std::string::npos) {
    const std::uint64_t a = parseSeed(text, "--seeds", text);
    return {a, a};
  }
  return {parseSeed(text.substr(0, dots), "--seeds", text), parseSeed(text.substr(dots + 2), "--seeds", text)};
}


std::string shellWord(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") ==
                        std::string::npos)
    return w;
  std::string out = "'";
  for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

fs::path defaultSim() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("skein-sim") : self.parent_path() / "skein-sim";
}

// The seed options as given.
struct SeedOptions {
  std::string text;
  std::optional<std::uint64_t> from, to;
};

const char* kDescription =
    "skein-sweep: a Monte-Carlo campaign of skein-sim runs, one per seed.\n"
    "Each seed S runs 'skein-sim --scenario FILE --random-init S --out DIR/runs/S --no-plots --quiet' "
    "(with --generate: on the scenario generated from FILE for seed S, written to "
    "DIR/runs/S/scenario.yaml, as skein-scenario --base FILE --layout L --uavs N --seed S makes it), "
    "at most --jobs at a time. With --family NAME the scenario of seed S is drawn from FILE "
    "(skein-scenario --base FILE --family NAME --seed S), written to DIR/runs/S/scenario.yaml, with a "
    "map update beside it (obstacles_at_STEP.yaml, flown with --obstacles-at) when the family has one. "
    "Families (ranges in docs/campaigns.md): large_obstacles (the box's starts, 1-4 obstacles of "
    "radius 0.3-5 km 0-25 km along the reference path, half of them on it, none within "
    "min_obstacle_clearance_m of a start); obstacle_field (4-8 obstacles of radius 0.3-1.5 km "
    "200-800 m apart edge to edge, about the path 8-20 km ahead); popup (the base's start and "
    "obstacles; at a step in 60-150 s a map adds one of radius 0.3-2 km 3-5 km ahead of the reference "
    "point within +-1 km, or in a third of the seeds inside the formation's footprint); moving (the "
    "box's starts, the base's obstacles and 1-3 of radius 0.3-1.5 km at 20-100 m/s crossing the path "
    "at 20-150 s within +-2 km of the reference point); tight_start (a square of side 2 d_D "
    "ceil(sqrt N) 1.2 about the reference start, 2 d_D apart, any heading); head_on (no obstacles; a "
    "second formation of the base's slots on a straight reference that meets the base's reference "
    "point at 40-130 s, 0-500 m aside, within 20 deg of head on). No family rejects a start "
    "by the start-feasibility test: each summary.json carries its verdict (`feasibility`). "
    "Outputs: DIR/sweep.csv (a row per run, written as runs end, sorted by "
    "seed at the end; collisions, incursions, min_separation_m, min_clearance_m are continuous time, "
    "the *_sampled columns the same at the samples only, feasible 1/0 the test's verdict, "
    "formation_error_rms_m the RMS distance error over the run's last quarter, prediction_error_p50_m and "
    "_p99_m where the plans in use put a neighbour against where it was, plans_lost by the communication model), "
    "DIR/sweep.json (totals, with the share of runs the test rejected and the collisions and "
    "incursions over the runs it passed and over all), DIR/report.md, DIR/plots/{min_separation_cdf,"
    "formation_time_cdf}.png. A run's folder is deleted once its summary is read, unless --keep-runs, "
    "the run failed, or it had a collision or an obstacle incursion.\n"
    "Exit codes: 0 every run completed; 1 some run failed (skein-sim exited non-zero or left no "
    "readable summary.json); 2 bad input; 3 with --require-safe, every run completed but some had a "
    "collision or incursion; 4 with --require-formed P, fewer than P % of the runs had every UAV in "
    "formation by --formed-by; 8 with --require-safe-feasible, some run whose start and map changes "
    "passed the start-feasibility test had a collision or incursion; 130 interrupted (SIGINT/SIGTERM: the finished runs are written).";

void addOptions(CLI::App& app, Options& opt, SeedOptions& seeds) {
  app.add_option("--scenario", opt.s.scenario_path,
                 "Scenario YAML (with --generate: the base scenario)")->required();
  app.add_option("--seeds", seeds.text, "Seeds A..B (inclusive), or a single seed A");
  app.add_option("--seed-from", seeds.from, "First seed (with --seed-to; instead of --seeds)");
  app.add_option("--seed-to", seeds.to, "Last seed, inclusive");
  app.add_option("--jobs,-j", opt.s.jobs, "Runs at a time (default 1, at most 64)");
  app.add_option("--out", opt.out_dir, "Output folder")->required();
  app.add_option("--generate", opt.s.generate,
                 "Generate each seed's scenario from --scenario: layout v or grid (needs --uavs)");
  app.add_option("--uavs,-n", opt.s.generate_uavs, "With --generate: number of UAVs, 1 to 128");
  app.add_option("--family", opt.s.family,
                 "Draw each seed's world from --scenario: large_obstacles, obstacle_field, popup, moving, "
                 "tight_start or head_on (see above)");
  app.add_option("--qos", opt.qos_paths,
                 "Passed to skein-sim: QoS profile file of the communication model; several files: a study, one "
                 "sweep per model in DIR/<model>/ and DIR/study.{json,csv}, DIR/report.md, DIR/plots/degradation.png");
  app.add_option("--delay-seed", opt.s.delay_seed, "Passed to skein-sim: seed of the delay model");
  app.add_option("--avoidance", opt.s.avoidance, "Passed to skein-sim: safe or paper (default: the scenario's)")
      ->check(CLI::IsMember({"safe", "paper"}));
  app.add_option("--disturbance", opt.s.disturbance,
                 "Passed to skein-sim: a disturbance section as a YAML flow map, e.g. "
                 "'{wind_mps: 15, turbulence: light}' (default: the scenario's)");
  app.add_option("--formed-by", opt.formed_by_s,
                 "Count the runs in which every UAV formed by this time, in s (default: the duration)");
  app.add_option("--sim", opt.s.sim_path, "The skein-sim to run (default: the one next to skein-sweep)");
  app.add_flag("--keep-runs", opt.keep_runs, "Keep every run's folder (default: only failed and unsafe ones)");
  app.add_flag("--no-plots", opt.no_plots, "Skip the figures");
  app.add_flag("--require-safe", opt.require_safe,
               "Exit 3 when a run had a collision or an obstacle incursion");
  app.add_flag("--require-safe-feasible", opt.require_safe_feasible,
               "Exit 8 when a run whose start (and every map change) passed the start-feasibility test "
               "had a collision or an obstacle incursion (the runs it rejected are not judged)");
  app.add_option("--require-formed", opt.require_formed_pct,
                 "Exit 4 when fewer than this percentage of the runs had every UAV formed by --formed-by")
      ->check(CLI::Range(0.0, 100.0));
  app.add_flag("--quiet,-q", opt.quiet, "Print only errors");
}

// The seeds, --jobs and --formed-by.
void checkSeeds(Options& opt, const SeedOptions& seeds, CLI::App& app) {
  if (!seeds.text.empty() && (seeds.from || seeds.to))
    throw BadInput("--seeds " + seeds.text + ": give either --seeds or --seed-from/--seed-to, not both");
  if (!seeds.text.empty()) {
    std::tie(opt.s.seed_from, opt.s.seed_to) = parseSeedRange(seeds.text);
    if (opt.s.seed_from > opt.s.seed_to)
      throw BadInput("--seeds " + seeds.text + ": the first seed is larger than the last");
  } else {
    if (!seeds.from || !seeds.to)
      throw BadInput(seeds.from ? "--seed-from " + std::to_string(*seeds.from) + ": needs --seed-to"
                     : seeds.to ? "--seed-to " + std::to_string(*seeds.to) + ": needs --seed-from"
                               : std::string("no seeds: give --seeds A..B or --seed-from A --seed-to B"));
    opt.s.seed_from = *seeds.from;
    opt.s.seed_to = *seeds.to;
    if (opt.s.seed_from > opt.s.seed_to)
      throw BadInput("--seed-from " + std::to_string(opt.s.seed_from) + " --seed-to " +
                     std::to_string(opt.s.seed_to) + ": the first seed is larger than the last");
  }
  if (opt.s.seed_to - opt.s.seed_from >= 1000000)
    throw BadInput("seeds " + std::to_string(opt.s.seed_from) + ".." + std::to_string(opt.s.seed_to) +
                   ": more than 1000000 runs");
  if (opt.s.jobs < 1 || opt.s.jobs > 64)
    throw BadInput("--jobs " + std::to_string(opt.s.jobs) + ": expected 1 to 64");
  if (opt.formed_by_s && !(std::isfinite(*opt.formed_by_s) && *opt.formed_by_s >= 0))
    throw BadInput("--formed-by " + app["--formed-by"]->as<std::string>() + ": expected a time >= 0 in s");
}

// --family: a known name, not with --generate, and a trial draw for the first seed.
void checkFamily(const Options& opt, std::string& base_yaml) {
  if (!opt.s.generate.empty())
    throw BadInput("--family " + opt.s.family + ": give either --family or --generate, not both");
  base_yaml = skein::sweep::slurp(opt.s.scenario_path);
  try {
    skein::drawFamily(skein::parseScenario(base_yaml, opt.s.scenario_path), skein::parseFamily(opt.s.family),
                      opt.s.seed_from);
  } catch (const std::exception& e) {
    throw BadInput("--family " + opt.s.family + ": " + e.what());
  }
}

// The scenario (and, with --generate, a trial of the generator for the first seed), the
// skein-sim to run and the output folder; returns the base scenario's text with --generate.
std::string checkScenario(Options& opt, const CLI::App& app) {
  std::string base_yaml;
  if (!fs::is_regular_file(opt.s.scenario_path))
    throw BadInput("--scenario " + opt.s.scenario_path + ": no such file");
  std::set<std::string> models;
  for (const std::string& q : opt.qos_paths) {
    if (!fs::is_regular_file(q)) throw BadInput("--qos " + q + ": no such file");
    if (!models.insert(fs::path(q).stem().string()).second)
      throw BadInput("--qos " + q + ": another file of the study has the name " + fs::path(q).stem().string());
  }
  if (opt.qos_paths.size() == 1) opt.s.qos_path = opt.qos_paths.front();
  const skein::Scenario scenario = skein::loadScenario(opt.s.scenario_path);
  if (opt.s.generate.empty() && opt.s.generate_uavs != 0)
    throw BadInput("--uavs " + std::to_string(opt.s.generate_uavs) + ": goes with --generate v|grid");
  if (!opt.s.family.empty()) checkFamily(opt, base_yaml);
  if (!opt.s.generate.empty()) {
    if (opt.s.generate != "v" && opt.s.generate != "grid")
      throw BadInput("--generate " + opt.s.generate + ": expected v or grid");
    if (opt.s.generate_uavs == 0) throw BadInput("--generate " + opt.s.generate + ": needs --uavs N");
    base_yaml = skein::sweep::slurp(opt.s.scenario_path);
    skein::GeneratorOptions g;
    g.uavs = opt.s.generate_uavs;
    g.layout = skein::parseFormationLayout(opt.s.generate);
    g.seed = opt.s.seed_from;
    try {
      skein::generateScenario(base_yaml, opt.s.scenario_path, g);
    } catch (const std::exception& e) {
      throw BadInput("--generate " + opt.s.generate + " --uavs " + std::to_string(opt.s.generate_uavs) + ": " + e.what());
    }
  }

  // skein-sim.
  if (opt.s.sim_path.empty()) opt.s.sim_path = defaultSim().string();
  if (access(opt.s.sim_path.c_str(), X_OK) != 0)
    throw BadInput("--sim " + opt.s.sim_path + ": not an executable file" +
                   (app.count("--sim") ? "" : " (the default: skein-sim next to skein-sweep)"));

  std::error_code ec;
  fs::create_directories(fs::path(opt.out_dir) / "runs", ec);
  if (ec) throw BadInput("--out " + opt.out_dir + ": cannot create the folder: " + ec.message());

  opt.s.scenario_name = scenario.name;
  opt.s.duration_s = scenario.duration_s;
  opt.s.formed_by_s = opt.formed_by_s.value_or(scenario.duration_s);
  opt.s.collision_distance_m = 2 * scenario.controller.inter_uav.collision_radius_m;
  return base_yaml;
}

// Prints the summary line (unless --quiet) and returns the exit code of a sweep with `totals`.
int exitCode(const Options& opt, const nlohmann::json& totals, bool finished, std::size_t rows) {
  const std::size_t failed = totals["failed_runs"].get<std::size_t>();
  const std::size_t unsafe = totals["unsafe_runs"].get<std::size_t>();
  if (!opt.quiet) std::printf("%s", skein::sweep::summaryLine(opt.s, totals, opt.out_dir).c_str());
  if (!finished) {
    std::fprintf(stderr, "skein-sweep: interrupted after %zu of %llu runs\n", rows,
                 static_cast<unsigned long long>(opt.s.seed_to - opt.s.seed_from + 1));
    return kExitInterrupted;
  }
  if (failed > 0) return kExitRunFailed;
  if (opt.require_safe && unsafe > 0) return kExitSweepUnsafe;
  if (opt.require_safe_feasible && totals["feasibility"]["passed"]["runs_with_collisions"].get<std::size_t>() +
                                           totals["feasibility"]["passed"]["runs_with_incursions"].get<std::size_t>() >
                                       0) {
    std::fprintf(stderr, "skein-sweep: some run the start-feasibility test passed had a collision or incursion\n");
    return kExitSweepUnsafeFeasible;
  }
  if (opt.require_formed_pct) {
    const double runs = static_cast<double>(totals["runs"].get<std::size_t>());
    const double formed = static_cast<double>(totals["runs_all_formed_by"].get<std::size_t>());
    if (runs > 0 && 100.0 * formed / runs < *opt.require_formed_pct) {
      std::fprintf(stderr, "skein-sweep: %.0f of %.0f runs had every UAV formed by %g s (%.1f %%, required %g %%)\n",
                   formed, runs, totals["formed_by_s"].get<double>(), 100.0 * formed / runs, *opt.require_formed_pct);
      return kExitSweepNotFormed;
    }
  }
  return kExitOk;
}

int runSweep(const Options& opt, const std::string& base_yaml) {
  const fs::path out = opt.out_dir;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    skein::sweep::Sweep sweep(opt, base_yaml);
    const bool finished = sweep.run();
    sweep.rewriteCsvSorted();
    const std::vector<RunRow>& rows = sweep.rows();
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const nlohmann::json totals = skein::sweep::totalsJson(opt.s, rows, wall_s, !finished);
    skein::sweep::writeAtomically(out / "sweep.json", totals.dump(2) + "\n");

    std::vector<std::string> figures, figure_notes;
    std::error_code ec;
    if (opt.no_plots) {
      for (const char* f : {"min_separation_cdf.png", "min_separation_cdf.svg", "formation_time_cdf.png",
                            "formation_time_cdf.svg"})
        fs::remove(out / "plots" / f, ec);  // no figures of an earlier sweep next to this report
    } else {
      try {
        figures = skein::sweep::drawFigures(out, opt.s, rows, opt.gnuplot, figure_notes);
      } catch (const std::exception& e) {
        figure_notes.push_back(e.what());
      }
      for (const std::string& n : figure_notes) std::fprintf(stderr, "skein-sweep: figure: %s\n", n.c_str());
    }
    skein::sweep::writeAtomically(out / "report.md",
                                  skein::sweep::reportMarkdown(opt.s, totals, rows, figures, figure_notes));
    if (fs::is_empty(out / "runs", ec)) fs::remove(out / "runs", ec);
    return exitCode(opt, totals, finished, rows.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-sweep: error: %s\n", e.what());
    return kExitRunFailed;
  }
}

// Several --qos files: one sweep per model into DIR/<model>/, then the study beside them. The exit
// code is the worst: interrupted, then a failed run, then the first model's requirement missed.
int runStudy(const Options& opt, const std::string& base_yaml) {
  std::vector<skein::sweep::StudyEntry> entries;
  int code = kExitOk;
  for (const std::string& q : opt.qos_paths) {
    Options one = opt;
    one.s.qos_path = q;
    one.out_dir = (fs::path(opt.out_dir) / fs::path(q).stem()).string();
    std::error_code ec;
    fs::create_directories(fs::path(one.out_dir) / "runs", ec);
    if (ec) {
      std::fprintf(stderr, "skein-sweep: error: --out %s: %s\n", one.out_dir.c_str(), ec.message().c_str());
      return kExitRunFailed;
    }
    skein::sweep::StudyEntry e{fs::path(q).stem().string(), q, nlohmann::json::object(), runSweep(one, base_yaml)};
    try {
      e.totals = nlohmann::json::parse(skein::sweep::slurp(fs::path(one.out_dir) / "sweep.json"));
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "skein-sweep: %s/sweep.json: %s\n", one.out_dir.c_str(), ex.what());
    }
    if (e.exit_code == kExitInterrupted || (e.exit_code == kExitRunFailed && code != kExitInterrupted) ||
        code == kExitOk)
      code = e.exit_code;
    entries.push_back(std::move(e));
    if (code == kExitInterrupted) break;
  }
  const fs::path out = opt.out_dir;
  try {
    skein::sweep::writeAtomically(out / "study.json", skein::sweep::studyJson(opt.s, entries).dump(2) + "\n");
    skein::sweep::writeAtomically(out / "study.csv", skein::sweep::studyCsv(entries));
    std::vector<std::string> figures, notes;
    if (!opt.no_plots) {
      try {
        figures = skein::sweep::drawStudyFigure(out, opt.s, entries, opt.gnuplot, notes);
      } catch (const std::exception& e) {
        notes.push_back(e.what());
      }
    }
    skein::sweep::writeAtomically(out / "report.md", skein::sweep::studyMarkdown(opt.s, entries, figures, notes));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-sweep: error: %s\n", e.what());
    return kExitRunFailed;
  }
  std::error_code ec;
  fs::remove(out / "runs", ec);  // made by checkScenario; the runs are in the models' folders
  if (!opt.quiet) std::printf("study of %zu models: %s/report.md\n", entries.size(), opt.out_dir.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription};
  Options opt;
  SeedOptions seeds;
  addOptions(app, opt, seeds);
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;

  std::string base_yaml;
  try {
    checkSeeds(opt, seeds, app);
    base_yaml = checkScenario(opt, app);
    for (int i = 0; i < argc; ++i) opt.s.command_line += (i ? " " : "") + shellWord(argv[i]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-sweep: error: %s\n", e.what());
    return kExitBadInput;
  }
  skein::sweep::installStopHandlers();
  if (opt.qos_paths.size() <= 1) return runSweep(opt, base_yaml);
  return runStudy(opt, base_yaml);
}
