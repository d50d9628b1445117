// The figure of the solver's work: every UAV's NMPC solve times and SLSQP iterations.
#include <algorithm>
#include <sstream>
#include <vector>

#include "plot_figure_parts.hpp"

namespace skein::plots {

namespace {

// (a) every solve's time over the run, a point a solve.
void solveTimesOverRun(std::ostringstream& os, const RunData& d) {
  double smax = 0;
  for (const auto& [id, rows] : d.by_uav)
    for (const LogRow& r : rows) smax = std::max(smax, r.solve_us / 1000);
  os << "set title '(a) solve time over the run'\nset xlabel 't [s]'\nset ylabel 'solve time [ms]'\n"
     << "set xrange [0:" << g(d.t_end_s) << "]\nset yrange " << rangeWithKeyRoom(0, smax, 0.15)
     << "\nset key inside top center horizontal opaque reverse Left samplen 1 width 1 font ',12'\n"
     << turnObjects(d);
  std::vector<std::string> c;
  for (std::size_t i = 0; i < d.ids.size(); ++i)
    c.push_back(sq(uavData(d.ids[i])) + " using 1:15 with points pt 7 ps 0.45 lc rgb '" +
                uavColor(i) + "' title " + q("UAV " + std::to_string(d.ids[i])));
  os << plotCommand(c);
  os << "unset object\n";
}

// A boxplot a UAV, at x = 1, 2, ..., of the uavN.dat column `column`.
std::string boxplotPerUav(const RunData& d, int column) {
  std::vector<std::string> c;
  for (std::size_t i = 0; i < d.ids.size(); ++i)
    c.push_back(sq(uavData(d.ids[i])) + " using (" + std::to_string(i + 1) + "):" + std::to_string(column) +
                " with boxplot lc rgb '" + uavColor(i) + "' fs solid 0.4 notitle");
  return plotCommand(c);
}

// (b) the distribution of solve times and (c) of SLSQP iterations, per UAV.
void solvesPerUav(std::ostringstream& os, const RunData& d) {
  std::string xt;
  for (std::size_t i = 0; i < d.ids.size(); ++i)
    xt += (i ? ", " : "") + q("UAV " + std::to_string(d.ids[i])) + " " + std::to_string(i + 1);
  os << "set title '(b) solve time per UAV'\n"
     << "set xlabel ''\nset ylabel 'solve time [ms]'\nunset key\n"
     << "set xrange [0.3:" << g(d.ids.size() + 0.7) << "]\nset yrange [0:*]\n"
     << "set xtics (" << xt << ")\n";
  os << boxplotPerUav(d, 15);
  os << "set title '(c) SLSQP iterations per solve'\nset ylabel 'iterations'\n";
  os << boxplotPerUav(d, 16);
}

// (d) the histogram of solve times, a line a UAV.
void solveTimesHistogram(std::ostringstream& os, const RunData& d, int hmax) {
  os << "set title '(d) histogram of solve times'\nset xlabel 'solve time [ms]'\n"
     << "set ylabel 'solves'\nset xtics auto\nset xrange [0:*]\nset yrange " << rangeWithKeyRoom(0, hmax, 0.15)
     << "\nset key inside top center horizontal opaque reverse Left samplen 2 width 1 font ',12'\n";
  std::vector<std::string> c;
  for (std::size_t i = 0; i < d.ids.size(); ++i)
    c.push_back("'data/solve_hist.dat' using 1:" + std::to_string(i + 2) +
                " with histeps lw 2 lc rgb '" + uavColor(i) + "' title " +
                q("UAV " + std::to_string(d.ids[i])));
  os << plotCommand(c);
}

}  // namespace

std::string solveTimesBody(const RunData& d, const PlotOptions&, const Layout& lay) {
  std::ostringstream os;
  std::string title = "NMPC solves, " + d.name;
  if (d.solver_max_time_s > 0)
    title += " (wall-clock bound per solve: " + fmt("%g", d.solver_max_time_s * 1000) + " ms)";
  std::string sub = "boxes: quartiles and median, whiskers: min-max";
  if (!turnSubtitle(d).empty()) sub += ",   " + turnSubtitle(d);
  os << "set multiplot layout 2,2 title " << titleWithSubtitle(title, sub)
     << " font ',17'\n"
     << "set grid lc rgb '#dddddd'\n"
     << "set style boxplot nooutliers range 1e9\nset style data boxplot\nset boxwidth 0.5\n"
     << "set lmargin 10\n"
     << "set pointsize 0.4\n";
  solveTimesOverRun(os, d);
  solvesPerUav(os, d);
  solveTimesHistogram(os, d, lay.hist_max);
  os << "unset multiplot\n";
  return os.str();
}

}  // namespace skein::plots
