#pragma once
// Shared by the run's figures and report (plot_*.cpp, report*.cpp) and skein-sweep (not installed).
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/results/plots.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein::plots {

struct LogRow {
  std::int64_t step = 0;
  double t_s = 0;
  int id = 0;
  double x_m = 0, y_m = 0, heading_rad = 0, speed_mps = 0, roll_rad = 0;
  double cmd_speed_mps = 0, cmd_roll_rad = 0;
  double x_des_m = 0, y_des_m = 0, heading_des_rad = 0, distance_error_m = 0;
  bool obstacle_active = false;
  bool avoiding = false;  // avoiding_ids not empty
  double solve_us = 0;
  int iterations = 0;
  bool fallback = false;
};

struct PairSeries {
  int a = 0, b = 0;
  std::vector<std::pair<double, double>> t_d;  // (t_s, distance_m), ascending t
};

// Everything the figures and the report need, read from a run folder.
struct RunData {
  std::filesystem::path dir;
  nlohmann::json summary;
  std::string name;                          // summary "scenario"
  std::map<int, std::vector<LogRow>> by_uav;  // ascending step
  std::vector<int> ids;
  std::vector<PairSeries> pairs;  // every pair with at least one common step, (a < b)
  double dt_s = 0.5;
  double t_end_s = 0;

  // From the scenario (or defaults when it could not be found).
  bool have_scenario = false;
  std::string scenario_path;  // the file read ("" when none)
  std::vector<Obstacle> obstacles;  // every obstacle of every map in force at some step
  // Per obstacle: when it was in force ("" throughout the run, else "t 0-2.5 s"), from the
  // summary's obstacle_maps (--obstacles-at).
  std::vector<std::string> obstacle_in_force;
  // Per obstacle: the first and last instant it was in force [s]; a moving one's track is drawn
  // over it (centreAt(t), (x_m, y_m) being its centre at t = 0).
  std::vector<std::pair<double, double>> obstacle_span_s;
  std::optional<ReferenceDefinition> reference;        // group 0's
  std::vector<ReferenceDefinition> group_references;  // the scenario's further formations
  std::vector<TurnSegment> turns;
  InputBounds bounds;
  double collision_radius_m = 20, protection_radius_m = 200;
  double obstacle_min_clearance_m = 100;
  double formation_tolerance_m = 50;
  double formation_right_extent_m = 0;  // largest |x^dr| of the slots (0 without scenario)
  std::map<int, FormationOffset> offsets;  // every group-0 UAV's slot (empty without scenario)
  std::set<int> other_group_ids;           // UAVs of the scenario's further groups
  double gravity_mps2 = 9.81;
  double solver_max_time_s = 0;         // the solve's wall-clock bound (0 without scenario)

  int uav_id = 4;  // of the inputs figure
  std::vector<std::string> warnings;
};

// The instants at which obstacle i's circle is drawn: t = 0 for a static one; the start, the
// middle and the end of its span for a moving one.
std::vector<double> obstacleInstants(const RunData& d, std::size_t i);
// "moves at 100 m/s towards 90°" for a moving obstacle, "" for a static one.
std::string obstacleMotionText(const Obstacle& o);

// Reads DIR/log.csv, DIR/summary.json and the scenario. Throws PlotError.
RunData loadRunData(const std::filesystem::path& dir, const PlotOptions& options);

// Writes the data files and gnuplot scripts, runs gnuplot. Returns the PNG and SVG paths of the
// figures that were made and appends a message per failed figure to `failures`.
struct FigureResult {
  std::vector<std::filesystem::path> pngs, svgs;
  std::vector<std::string> failures;
};
FigureResult drawFigures(const RunData& data, const PlotOptions& options);

// The text of DIR/report.md.
std::string reportMarkdown(const RunData& data, const PlotOptions& options,
                           const FigureResult& figures);

// ---- Writing (plot_script.cpp) and running (plot_figures.cpp) gnuplot scripts; skein-sweep draws
// with these too.

// printf of one number ("%g", "%.1f", ...); g(v) is "%.7g", the precision of every data file.
std::string fmt(const char* f, double v);
std::string g(double v);
// A gnuplot double-quoted string that reads literally in enhanced mode (q), and a single-quoted
// one for file names (sq).
std::string q(const std::string& text);
std::string sq(const std::string& text);
std::string join(const std::vector<std::string>& parts, const std::string& sep);
// "plot " and the clauses, one per line.
std::string plotCommand(const std::vector<std::string>& clauses);
// Throws PlotError naming the path.
void writeFile(const std::filesystem::path& path, const std::string& text);
// The "set terminal ... set output 'BASE.png'" (or .svg) lines of every figure.
std::string terminal(const PlotOptions& o, bool png, const std::string& base);
// Creates PLOTS/, PLOTS/data/ (emptied first) and PLOTS/gnuplot/. Throws PlotError.
void preparePlotsFolder(const std::filesystem::path& plots);
// Writes PLOTS/gnuplot/NAME.gp: `header`, then `body` drawn to NAME.png and again to NAME.svg
// (paths relative to PLOTS/); removes an earlier NAME.png/.svg.
void writeFigureScript(const std::filesystem::path& plots, const PlotOptions& o,
                       const std::string& header, const std::string& name, const std::string& body);
// Runs `program` (gnuplot) on PLOTS/gnuplot/NAME.gp for every name, all at once, from PLOTS/;
// its output goes to PLOTS/gnuplot/NAME.log. A figure without its PNG and SVG is a failure.
FigureResult runGnuplot(const std::string& program, const std::filesystem::path& plots,
                        const std::vector<std::string>& names);

// Wrapped to (-pi, pi].
double wrapAngle(double a);

}  // namespace skein::plots
