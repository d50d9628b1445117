#pragma once
// skein-sweep's runs: one skein-sim per seed as a child process, at most --jobs at a time, each
// run's row streamed to sweep.csv as it ends. sweep_main.cpp reads the command line and writes
// the totals, report and figures from the rows.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skein/results/run_output.hpp"
#include "skein/process/process.hpp"
#include "sweep.hpp"

namespace skein::sweep {

// The command line: what the sweep is (s, also written to sweep.json) and how it runs.
struct Options {
  SweepSettings s;
  std::string out_dir, gnuplot = "gnuplot";
  std::optional<double> formed_by_s;
  bool keep_runs = false, no_plots = false, require_safe = false, quiet = false;
  bool require_safe_feasible = false;  // exit 8: a run the feasibility test passed was unsafe
  std::optional<double> require_formed_pct;  // exit 4 below this share of runs all formed by formed_by
  std::vector<std::string> qos_paths;  // --qos: one model (s.qos_path), or a study of several
};

std::string slurp(const std::filesystem::path& p);
// Written next to the target and renamed, so a reader never sees half a file.
void writeAtomically(const std::filesystem::path& path, const std::string& text);

// SIGINT and SIGTERM stop the sweep: no run is started after them, the running ones are ended
// and the finished ones written.
void installStopHandlers();

class Sweep {
 public:
  Sweep(const Options& opt, std::string base_yaml);

  // Runs every seed; returns false when interrupted.
  bool run();
  std::vector<RunRow>& rows() { return rows_; }
  // sweep.csv again, sorted by seed.
  void rewriteCsvSorted();

 private:
  // One seed's skein-sim, running.
  struct Run {
    std::uint64_t seed = 0;
    std::filesystem::path dir;
    std::chrono::steady_clock::time_point start;
    process::Child sim;
  };
  std::string note() const;
  void record(RunRow row, const std::filesystem::path& dir);
  void launch(std::uint64_t seed);
  // skein-sim's --scenario arguments for `seed`; false (the row recorded) when the scenario
  // could not be generated.
  bool scenarioArgs(std::uint64_t seed, const std::filesystem::path& dir, std::vector<std::string>& args);
  // --family: the seed's scenario.yaml (and map update file) in `dir`, their skein-sim arguments.
  void familyArgs(std::uint64_t seed, const std::filesystem::path& dir, std::vector<std::string>& args);
  void finish(const Run& run, int exit_code);

  const Options& opt_;
  std::string base_yaml_;
  std::filesystem::path out_, csv_path_;
  std::uint64_t total_;
  ProgressLine progress_;
  std::ofstream csv_;
  std::map<pid_t, Run> running_;
  std::vector<RunRow> rows_;
};

}  // namespace skein::sweep
