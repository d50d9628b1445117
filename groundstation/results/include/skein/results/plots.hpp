#pragma once
// Figures and the report of a run folder: reads DIR/log.csv and DIR/summary.json (and
// the scenario file they name, for obstacles, bounds and the reference path), draws the paper's
// figures with gnuplot into DIR/plots/ (PNG and SVG) and writes DIR/report.md.
//
// DIR/plots/ holds, besides the figures, what drew them: data/*.dat (the series, km and degrees)
// and gnuplot/NAME.gp (the script, re-runnable by hand: `cd DIR/plots && gnuplot gnuplot/NAME.gp`)
// with gnuplot/NAME.log (what gnuplot printed).
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/scenario/scenario.hpp"

namespace skein {

// A folder without log.csv or summary.json, a log that cannot be read, a missing UAV, or gnuplot
// that failed. The message names the path and what is missing.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PlotOptions {
  // UAV of the inputs figure (Figs. 5/9). Unset: UAV 4, or the highest id when there is no UAV 4.
  // Set to an id the log does not have: PlotError.
  std::optional<int> uav_id;
  // The scenario the run flew. When null, scenario_file is loaded; when that is unset too, the
  // summary's "source_file" (as given, then relative to DIR and its parents). Without any,
  // figures and report still come out, without obstacles and reference path, with the paper's
  // default bounds, and the report says so.
  const Scenario* scenario = nullptr;
  std::optional<std::filesystem::path> scenario_file;
  std::string gnuplot = "gnuplot";  // program name (searched in PATH) or path
  int png_width = 1400, png_height = 1000;  // every PNG (and SVG) has this size, in pixels
  double marker_interval_s = 25;   // position/heading marks on the trajectories (Figs. 4/8)
  double convergence_deadline_s = 100;  // the paper's "within about 100 s"
  // The sharp-turn claims ("roll saturates", errors grow then recover) are checked when the
  // scenario name contains "sharp" or when this is set.
  bool expect_roll_saturation = false;
  bool quiet = false;  // no notes on stderr (warnings still go into the report)
};

struct RunArtifacts {
  std::vector<std::filesystem::path> figures;  // the PNGs, in the report's order
  std::vector<std::filesystem::path> svgs;
  std::filesystem::path report;                // DIR/report.md
  std::vector<std::string> warnings;           // also listed in the report
  std::string scenario_used;                   // the scenario file read, or "" when none
};

// Writes DIR/plots/{trajectories,uav<ID>_inputs,distance_errors,separations,solve_times}.{png,svg}
// and DIR/report.md. Throws PlotError when DIR has no log.csv or summary.json, when a file cannot
// be read or written, or when gnuplot fails (then report.md has still been written).
RunArtifacts makeRunArtifacts(const std::filesystem::path& dir, const PlotOptions& options = {});

// The figures' base names, in the report's order, for the inputs figure of UAV `uav_id`.
std::vector<std::string> figureNames(int uav_id);

}  // namespace skein
