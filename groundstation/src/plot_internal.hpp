#pragma once
// Shared between plot_data.cpp, plot_figures.cpp and report.cpp (not installed).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/plots.hpp"
#include "skein/scenario.hpp"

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
  std::vector<Obstacle> obstacles;
  std::optional<ReferenceDefinition> reference;
  std::vector<TurnSegment> turns;
  InputBounds bounds;
  double collision_radius_m = 20, protection_radius_m = 200;
  double obstacle_min_clearance_m = 100;
  double formation_tolerance_m = 50;
  double formation_right_extent_m = 0;  // largest |x^dr| of the slots (0 without scenario)
  double solver_max_time_s = 0;         // the solve's wall-clock bound (0 without scenario)

  int uav_id = 4;  // of the inputs figure
  std::vector<std::string> warnings;
};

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

// Wrapped to (-pi, pi].
double wrapAngle(double a);

}  // namespace skein::plots
