#pragma once
// The parts of a run's figures (not installed): the data files and the layout they give
// (plot_series.cpp), the look the figures share (plot_style.cpp) and each figure's gnuplot body
// (plot_tracks.cpp, plot_errors.cpp, plot_solves.cpp). drawFigures (plot_figures.cpp) joins them.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "plot_internal.hpp"

namespace skein::plots {

// ---- The data files (plot_series.cpp).

// What the data files tell the scripts.
struct Layout {
  // Trajectory extent in km, padded.
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  bool have_reference = false;
  int hist_max = 0;  // largest count of a solve-time histogram bin
};

// Writes DATA_DIR/uavN.dat (every UAV's states, inputs, errors, solves), marks_uavN.dat,
// reference.dat, marks_reference.dat, obstacles.dat, pair_A_B.dat and solve_hist.dat.
Layout writeData(const RunData& d, const PlotOptions& opt, const std::filesystem::path& data_dir);

// ---- What the figures share (plot_style.cpp).

// The colour of the index-th UAV (of RunData::ids), the same in every figure.
const char* uavColor(std::size_t index);
// "data/uavN.dat", relative to the plots folder.
std::string uavData(int id);
// A grey band behind every turn of the reference.
std::string turnObjects(const RunData& d);
// "grey band: reference turn (w_r = ... rad/s)" in enhanced markup, or "" without turns.
std::string turnSubtitle(const RunData& d);
// A title (literal text) with a smaller second line in enhanced markup (built by the caller from
// fixed words and numbers only).
std::string titleWithSubtitle(const std::string& main, const std::string& sub);
// The comment lines that open every script.
std::string scriptHeader(const RunData& d);
// UAV id's formation time from the summary, unset when it never formed.
std::optional<double> formationTime(const RunData& d, int id);
// [lo, hi] of the values with room on top for a one- or two-row key inside the panel.
std::string rangeWithKeyRoom(double lo, double hi, double room = 0.3);

// ---- The figures' bodies, drawn to PNG and SVG by writeFigureScript.

// plot_tracks.cpp: the trajectories (paper Figs. 4, 8) and one UAV's inputs (Figs. 5, 9).
std::string trajectoriesBody(const RunData& d, const PlotOptions& o, const Layout& lay);
std::string inputsBody(const RunData& d, const PlotOptions& o);
// plot_errors.cpp: every UAV's distance error (Figs. 6, 10), every pair's distance (Figs. 7, 11).
std::string distanceErrorsBody(const RunData& d, const PlotOptions& o);
std::string separationsBody(const RunData& d, const PlotOptions& o);
// plot_solves.cpp: the solver's times and iterations.
std::string solveTimesBody(const RunData& d, const PlotOptions& o, const Layout& lay);

}  // namespace skein::plots
