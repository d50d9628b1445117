// skein-plot: the figures (PNG, SVG) and report.md of a run folder written by skein-sim or
// skein-ground (DIR/log.csv + DIR/summary.json).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>

#include "skein/process/cli.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/results/plots.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "skein-plot: draw a run's figures (trajectories, UAV inputs, distance errors, separations, "
      "solve times) as PNG and SVG into DIR/plots/ and write DIR/report.md. Needs gnuplot."};
  app.option_defaults()->always_capture_default();
  std::string dir;
  std::optional<int> uav;
  std::string scenario;
  skein::PlotOptions options;
  app.add_option("DIR", dir, "Run folder (with log.csv and summary.json)")->required();
  app.add_option("--uav", uav,
                 "UAV of the inputs figure (default: 4, or the highest id when there is no UAV 4)");
  app.add_option("--scenario", scenario,
                 "Scenario file for obstacles, bounds and reference path (default: the summary's "
                 "source_file, looked up as given, then relative to DIR and its parents)");
  app.add_option("--gnuplot", options.gnuplot, "gnuplot program (name in PATH or path)");
  app.add_option("--width", options.png_width, "Figure width in pixels")->check(CLI::Range(400, 8000));
  app.add_option("--height", options.png_height, "Figure height in pixels")->check(CLI::Range(300, 8000));
  app.add_option("--marks", options.marker_interval_s,
                 "Interval of the position/heading marks on the trajectories, s")
      ->check(CLI::PositiveNumber);
  app.add_option("--deadline", options.convergence_deadline_s,
                 "Convergence time the report checks against (the paper's ~100 s), s")
      ->check(CLI::PositiveNumber);
  app.add_flag("--sharp-turn", options.expect_roll_saturation,
               "Check the sharp-turn claims (roll saturates, errors grow then recover) even when "
               "the scenario name has no 'sharp'");
  app.add_flag("--quiet,-q", options.quiet, "Only print errors");
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;
  options.uav_id = uav;
  if (!scenario.empty()) options.scenario_file = scenario;

  try {
    const skein::RunArtifacts out = skein::makeRunArtifacts(dir, options);
    if (!options.quiet) {
      std::printf("skein-plot: %zu figures (PNG + SVG) in %s/plots/, report in %s\n",
                  out.figures.size(), dir.c_str(), out.report.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-plot: error: %s\n", e.what());
    return skein::kExitRunFailed;
  }
  return skein::kExitOk;
}
