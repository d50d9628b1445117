// skein-sweep: a Monte-Carlo campaign. Runs skein-sim once per seed (as child processes, at most
// --jobs at a time), each with its initial states drawn by --random-init SEED or on a scenario
// generated for that seed, and gathers the runs' summaries into DIR/sweep.csv, DIR/sweep.json,
// DIR/report.md and DIR/plots/.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "skein/cli.hpp"
#include "skein/exit_codes.hpp"
#include "skein/run_output.hpp"
#include "skein/scenario.hpp"
#include "skein/scenario_generator.hpp"
#include "sweep.hpp"

extern char** environ;

namespace fs = std::filesystem;
using skein::sweep::RunRow;

namespace {

using skein::kExitBadInput;
using skein::kExitOk;
using skein::kExitRunFailed;
constexpr int kExitUnsafe = 3, kExitNotFormed = 4, kExitInterrupted = 130;

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void onStopSignal(int sig) { g_stop_signal = sig; }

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

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The last non-empty line of a file (a child's error), at most 300 characters.
std::string lastLine(const fs::path& p) {
  std::string text = slurp(p);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  const auto nl = text.rfind('\n');
  std::string line = nl == std::string::npos ? text : text.substr(nl + 1);
  const auto cr = line.rfind('\r');  // the last state of a progress line
  if (cr != std::string::npos) line = line.substr(cr + 1);
  return line.size() > 300 ? line.substr(0, 300) + "..." : line;
}

// Written next to the target and renamed, so a reader never sees half a file.
void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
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

// The command line: what the sweep is (opt.s, also written to sweep.json) and how it runs.
struct Options {
  skein::sweep::SweepSettings s;
  std::string out_dir, gnuplot = "gnuplot";
  std::optional<double> formed_by_s;
  bool keep_runs = false, no_plots = false, require_safe = false, quiet = false;
  std::optional<double> require_formed_pct;  // exit 4 below this share of runs all formed by formed_by
};

// One seed's skein-sim, running.
struct Child {
  std::uint64_t seed = 0;
  fs::path dir;
  std::chrono::steady_clock::time_point start;
};

class Sweep {
 public:
  Sweep(const Options& opt, std::string base_yaml)
      : opt_(opt), base_yaml_(std::move(base_yaml)), out_(opt.out_dir), csv_path_(out_ / "sweep.csv"),
        total_(opt.s.seed_to - opt.s.seed_from + 1), progress_("skein-sweep", opt.quiet, "run") {}

  // Runs every seed; returns false when interrupted.
  bool run() {
    csv_.open(csv_path_, std::ios::binary | std::ios::trunc);
    if (!csv_) throw std::runtime_error("cannot write " + csv_path_.string());
    csv_ << skein::sweep::csvHeader() << std::flush;
    std::uint64_t launched = 0;
    bool forwarded = false;
    while (true) {
      while (!g_stop_signal && running_.size() < static_cast<std::size_t>(opt_.s.jobs) && launched < total_)
        launch(opt_.s.seed_from + launched++);
      if (g_stop_signal && !forwarded) {
        // Ctrl-C reached the children too; a SIGTERM sent to us alone is passed on.
        for (const auto& [pid, child] : running_) kill(pid, SIGTERM);
        forwarded = true;
      }
      if (running_.empty()) break;
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
      }
      const auto it = running_.find(pid);
      if (it == running_.end()) continue;
      const Child child = it->second;
      running_.erase(it);
      finish(child, WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
    }
    progress_.finish();
    return !g_stop_signal;
  }

  std::vector<RunRow>& rows() { return rows_; }

  // sweep.csv again, sorted by seed.
  void rewriteCsvSorted() {
    csv_.close();
    std::sort(rows_.begin(), rows_.end(), [](const RunRow& a, const RunRow& b) { return a.seed < b.seed; });
    std::string text = skein::sweep::csvHeader();
    for (const RunRow& r : rows_) text += skein::sweep::csvRow(r);
    writeAtomically(csv_path_, text);
  }

 private:
  std::string note() const {
    std::size_t failed = 0, unsafe = 0;
    for (const RunRow& r : rows_) {
      failed += !r.completed;
      unsafe += r.unsafe();
    }
    return std::to_string(failed) + " failed, " + std::to_string(unsafe) + " unsafe";
  }

  // Streams the run's row to sweep.csv and deletes its folder unless it is to be kept.
  void record(RunRow row, const fs::path& dir) {
    row.kept = opt_.keep_runs || !row.completed || row.unsafe();
    std::error_code ec;
    if (!row.kept) fs::remove_all(dir, ec);
    csv_ << skein::sweep::csvRow(row) << std::flush;
    rows_.push_back(std::move(row));
    progress_.update(static_cast<std::int64_t>(rows_.size()), static_cast<std::int64_t>(total_), note());
  }

  void launch(std::uint64_t seed) {
    const fs::path dir = out_ / "runs" / std::to_string(seed);
    RunRow row;
    row.seed = seed;
    std::error_code ec;
    fs::remove_all(dir, ec);  // nothing of an earlier sweep is read as this run's
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
    const fs::path log = dir / "sim.log";

    std::vector<std::string> args = {opt_.s.sim_path, "--scenario"};
    if (opt_.s.generate.empty()) {
      args.insert(args.end(), {opt_.s.scenario_path, "--random-init", std::to_string(seed)});
    } else {
      try {
        skein::GeneratorOptions g;
        g.uavs = opt_.s.generate_uavs;
        g.layout = skein::parseFormationLayout(opt_.s.generate);
        g.seed = seed;
        writeAtomically(dir / "scenario.yaml",
                        skein::generateScenario(base_yaml_, opt_.s.scenario_path, g).yaml);
      } catch (const std::exception& e) {
        std::ofstream(log) << "skein-sweep: generating the scenario of seed " << seed << ": " << e.what() << "\n";
        row.exit_code = kExitBadInput;
        row.error = std::string("scenario not generated: ") + e.what();
        record(std::move(row), dir);
        return;
      }
      args.push_back((dir / "scenario.yaml").string());
    }
    args.insert(args.end(), {"--out", dir.string(), "--no-plots", "--quiet"});
    if (!opt_.s.qos_path.empty()) args.insert(args.end(), {"--qos", opt_.s.qos_path});
    if (!opt_.s.avoidance.empty()) args.insert(args.end(), {"--avoidance", opt_.s.avoidance});
    if (opt_.s.delay_seed) args.insert(args.end(), {"--delay-seed", std::to_string(*opt_.s.delay_seed)});

    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    Child child{seed, dir, std::chrono::steady_clock::now()};
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, opt_.s.sim_path.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      row.exit_code = 127;
      row.error = "cannot start " + opt_.s.sim_path + ": " + std::strerror(rc);
      record(std::move(row), dir);
      return;
    }
    running_[pid] = child;
  }

  void finish(const Child& child, int exit_code) {
    std::error_code ec;
    if (g_stop_signal && exit_code != 0) {  // stopped by the interruption: not a failed run
      fs::remove_all(child.dir, ec);
      return;
    }
    RunRow row;
    row.seed = child.seed;
    row.exit_code = exit_code;
    row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - child.start).count();
    const fs::path summary = child.dir / "summary.json";
    if (exit_code != 0) {
      const std::string why = lastLine(child.dir / "sim.log");
      row.error = (exit_code > 128 ? "killed by signal " + std::to_string(exit_code - 128)
                                   : "skein-sim exited with " + std::to_string(exit_code)) +
                  (why.empty() ? "" : ": " + why);
    } else {
      try {
        std::ifstream in(summary, std::ios::binary);
        if (!in) throw std::runtime_error("no summary.json");
        skein::sweep::readSummary(nlohmann::json::parse(in), row);
      } catch (const std::exception& e) {
        row.completed = false;
        row.error = std::string("summary not read: ") + e.what();
      }
    }
    record(std::move(row), child.dir);
  }

  const Options& opt_;
  std::string base_yaml_;
  fs::path out_, csv_path_;
  std::uint64_t total_;
  skein::ProgressLine progress_;
  std::ofstream csv_;
  std::map<pid_t, Child> running_;
  std::vector<RunRow> rows_;
};

const char* kDescription =
    "skein-sweep: a Monte-Carlo campaign of skein-sim runs, one per seed.\n"
    "Each seed S runs 'skein-sim --scenario FILE --random-init S --out DIR/runs/S --no-plots --quiet' "
    "(with --generate: on the scenario generated from FILE for seed S, written to "
    "DIR/runs/S/scenario.yaml, as skein-scenario --base FILE --layout L --uavs N --seed S makes it), "
    "at most --jobs at a time. Outputs: DIR/sweep.csv (a row per run, written as runs end, sorted by "
    "seed at the end), DIR/sweep.json (totals), DIR/report.md, DIR/plots/{min_separation_cdf,"
    "formation_time_cdf}.png. A run's folder is deleted once its summary is read, unless --keep-runs, "
    "the run failed, or it had a collision or an obstacle incursion.\n"
    "Exit codes: 0 every run completed; 1 some run failed (skein-sim exited non-zero or left no "
    "readable summary.json); 2 bad input; 3 with --require-safe, every run completed but some had a "
    "collision or incursion; 4 with --require-formed P, fewer than P % of the runs had every UAV in "
    "formation by --formed-by; 130 interrupted (SIGINT/SIGTERM: the finished runs are written).";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription};
  Options opt;
  std::string seeds_text;
  std::optional<std::uint64_t> seed_from, seed_to;
  app.add_option("--scenario", opt.s.scenario_path,
                 "Scenario YAML (with --generate: the base scenario)")->required();
  app.add_option("--seeds", seeds_text, "Seeds A..B (inclusive), or a single seed A");
  app.add_option("--seed-from", seed_from, "First seed (with --seed-to; instead of --seeds)");
  app.add_option("--seed-to", seed_to, "Last seed, inclusive");
  app.add_option("--jobs,-j", opt.s.jobs, "Runs at a time (default 1, at most 64)");
  app.add_option("--out", opt.out_dir, "Output folder")->required();
  app.add_option("--generate", opt.s.generate,
                 "Generate each seed's scenario from --scenario: layout v or grid (needs --uavs)");
  app.add_option("--uavs,-n", opt.s.generate_uavs, "With --generate: number of UAVs, 1 to 64");
  app.add_option("--qos", opt.s.qos_path, "Passed to skein-sim: QoS profile file of the delay model");
  app.add_option("--delay-seed", opt.s.delay_seed, "Passed to skein-sim: seed of the delay model");
  app.add_option("--avoidance", opt.s.avoidance, "Passed to skein-sim: safe or paper (default: the scenario's)")
      ->check(CLI::IsMember({"safe", "paper"}));
  app.add_option("--formed-by", opt.formed_by_s,
                 "Count the runs in which every UAV formed by this time, in s (default: the duration)");
  app.add_option("--sim", opt.s.sim_path, "The skein-sim to run (default: the one next to skein-sweep)");
  app.add_flag("--keep-runs", opt.keep_runs, "Keep every run's folder (default: only failed and unsafe ones)");
  app.add_flag("--no-plots", opt.no_plots, "Skip the figures");
  app.add_flag("--require-safe", opt.require_safe,
               "Exit 3 when a run had a collision or an obstacle incursion");
  app.add_option("--require-formed", opt.require_formed_pct,
                 "Exit 4 when fewer than this percentage of the runs had every UAV formed by --formed-by")
      ->check(CLI::Range(0.0, 100.0));
  app.add_flag("--quiet,-q", opt.quiet, "Print only errors");
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;

  std::string base_yaml;
  try {
    // Seeds.
    if (!seeds_text.empty() && (seed_from || seed_to))
      throw BadInput("--seeds " + seeds_text + ": give either --seeds or --seed-from/--seed-to, not both");
    if (!seeds_text.empty()) {
      std::tie(opt.s.seed_from, opt.s.seed_to) = parseSeedRange(seeds_text);
      if (opt.s.seed_from > opt.s.seed_to)
        throw BadInput("--seeds " + seeds_text + ": the first seed is larger than the last");
    } else {
      if (!seed_from || !seed_to)
        throw BadInput(seed_from ? "--seed-from " + std::to_string(*seed_from) + ": needs --seed-to"
                       : seed_to ? "--seed-to " + std::to_string(*seed_to) + ": needs --seed-from"
                                 : std::string("no seeds: give --seeds A..B or --seed-from A --seed-to B"));
      opt.s.seed_from = *seed_from;
      opt.s.seed_to = *seed_to;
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

    // Scenario (and, with --generate, a trial of the generator for the first seed).
    if (!fs::is_regular_file(opt.s.scenario_path))
      throw BadInput("--scenario " + opt.s.scenario_path + ": no such file");
    if (!opt.s.qos_path.empty() && !fs::is_regular_file(opt.s.qos_path))
      throw BadInput("--qos " + opt.s.qos_path + ": no such file");
    const skein::Scenario scenario = skein::loadScenario(opt.s.scenario_path);
    if (opt.s.generate.empty() && opt.s.generate_uavs != 0)
      throw BadInput("--uavs " + std::to_string(opt.s.generate_uavs) + ": goes with --generate v|grid");
    if (!opt.s.generate.empty()) {
      if (opt.s.generate != "v" && opt.s.generate != "grid")
        throw BadInput("--generate " + opt.s.generate + ": expected v or grid");
      if (opt.s.generate_uavs == 0) throw BadInput("--generate " + opt.s.generate + ": needs --uavs N");
      base_yaml = slurp(opt.s.scenario_path);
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
    for (int i = 0; i < argc; ++i) opt.s.command_line += (i ? " " : "") + shellWord(argv[i]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-sweep: error: %s\n", e.what());
    return kExitBadInput;
  }

  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: waitpid returns on the signal
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const fs::path out = opt.out_dir;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    Sweep sweep(opt, base_yaml);
    const bool finished = sweep.run();
    sweep.rewriteCsvSorted();
    const std::vector<RunRow>& rows = sweep.rows();
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const nlohmann::json totals = skein::sweep::totalsJson(opt.s, rows, wall_s, !finished);
    writeAtomically(out / "sweep.json", totals.dump(2) + "\n");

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
    writeAtomically(out / "report.md", skein::sweep::reportMarkdown(opt.s, totals, rows, figures, figure_notes));
    if (fs::is_empty(out / "runs", ec)) fs::remove(out / "runs", ec);

    const std::size_t failed = totals["failed_runs"].get<std::size_t>();
    const std::size_t unsafe = totals["unsafe_runs"].get<std::size_t>();
    if (!opt.quiet) std::printf("%s", skein::sweep::summaryLine(opt.s, totals, out.string()).c_str());
    if (!finished) {
      std::fprintf(stderr, "skein-sweep: interrupted after %zu of %llu runs\n", rows.size(),
                   static_cast<unsigned long long>(opt.s.seed_to - opt.s.seed_from + 1));
      return kExitInterrupted;
    }
    if (failed > 0) return kExitRunFailed;
    if (opt.require_safe && unsafe > 0) return kExitUnsafe;
    if (opt.require_formed_pct) {
      const double runs = static_cast<double>(totals["runs"].get<std::size_t>());
      const double formed = static_cast<double>(totals["runs_all_formed_by"].get<std::size_t>());
      if (runs > 0 && 100.0 * formed / runs < *opt.require_formed_pct) {
        std::fprintf(stderr, "skein-sweep: %.0f of %.0f runs had every UAV formed by %g s (%.1f %%, required %g %%)\n",
                     formed, runs, totals["formed_by_s"].get<double>(), 100.0 * formed / runs, *opt.require_formed_pct);
        return kExitNotFormed;
      }
    }
    return kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-sweep: error: %s\n", e.what());
    return kExitRunFailed;
  }
}
