// The figures of how far the UAVs were from their slots (every UAV's distance error, paper
// Figs. 6, 10) and from each other (every pair's distance, Figs. 7, 11).
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "plot_figure_parts.hpp"

namespace skein::plots {

namespace {

// Pairs: ten clearly different colours, then dash types for the next ten.
std::string pairStyle(std::size_t index) {
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                  "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#000000"};
  std::string s = "lc rgb '" + std::string(kColors[index % 10]) + "'";
  s += " dt " + std::to_string(1 + static_cast<int>(index / 10) % 5);
  return s;
}

std::string tolString(double v) { return fmt("%g", v); }

// Zoom of the distance errors: what matters once formed (tolerance, turn errors).
double errorZoom(const RunData& d) {
  double last_formed = 0;
  bool all_formed = true;
  for (int id : d.ids) {
    const auto t = formationTime(d, id);
    if (!t) all_formed = false;
    else last_formed = std::max(last_formed, *t);
  }
  double worst = 0;
  if (all_formed)
    for (const auto& [id, rows] : d.by_uav)
      for (const LogRow& r : rows)
        if (r.t_s >= last_formed) worst = std::max(worst, r.distance_error_m);
  return std::max(3 * d.formation_tolerance_m, 1.15 * worst);
}

// Tic marks 1, 2, 5 x 10^n within [lo, hi], labelled plainly.
std::string logTics(double lo, double hi) {
  std::vector<std::string> tics;
  for (int e = static_cast<int>(std::floor(std::log10(lo))); e <= static_cast<int>(std::ceil(std::log10(hi))); ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (v >= lo * 0.999 && v <= hi * 1.001) tics.push_back("'" + fmt("%g", v) + "' " + g(v));
    }
  return join(tics, ", ");
}

}  // namespace

std::string distanceErrorsBody(const RunData& d, const PlotOptions&) {
  std::ostringstream os;
  const double tol = d.formation_tolerance_m;
  os << "set multiplot layout 2,1 title "
     << titleWithSubtitle("Distance error of every UAV, " + d.name, turnSubtitle(d))
     << " font ',17'\n"
     << "set grid lc rgb '#dddddd'\nset xlabel 't [s]'\nset ylabel 'e [m]'\n"
     << "set xrange [0:" << g(d.t_end_s) << "]\n"
     << "set key inside top center horizontal reverse Left samplen 2 spacing 1.25 width 1 font ',13'\n"
     << "set lmargin 10\nset rmargin 3\n"
     << turnObjects(d);
  auto clauses = [&](bool with_titles) {
    std::vector<std::string> c;
    for (std::size_t i = 0; i < d.ids.size(); ++i) {
      const int id = d.ids[i];
      c.push_back(sq(uavData(id)) + " using 1:11 with lines lw 2 lc rgb '" + uavColor(i) + "' " +
                  (with_titles ? "title " + q("UAV " + std::to_string(id)) : "notitle"));
    }
    c.push_back(g(tol) + " with lines dt 2 lw 2 lc rgb '#000000' " +
                (with_titles ? "title " + q("tolerance " + tolString(tol) + " m")
                             : "notitle"));
    return c;
  };
  double emax = 0;
  for (const auto& [id, rows] : d.by_uav)
    for (const LogRow& r : rows) emax = std::max(emax, r.distance_error_m);
  os << "set title '(a) whole run'\nset yrange [0:" << g(std::max(emax, tol) * 1.35) << "]\n"
     << plotCommand(clauses(true));
  os << "set title " << q("(b) zoom on 0 - " + fmt("%.0f", errorZoom(d)) + " m") << "\n"
     << "set yrange [0:" << g(errorZoom(d)) << "]\nunset key\n"
     << plotCommand(clauses(false));
  os << "unset multiplot\n";
  return os.str();
}

std::string separationsBody(const RunData& d, const PlotOptions&) {
  std::ostringstream os;
  const double coll = 2 * d.collision_radius_m, prot = 2 * d.protection_radius_m;
  double dmin = std::numeric_limits<double>::infinity(), dmax = 0, tmin = 0;
  int amin = 0, bmin = 0;
  for (const PairSeries& p : d.pairs)
    for (const auto& [t, dist] : p.t_d) {
      if (dist < dmin) dmin = dist, tmin = t, amin = p.a, bmin = p.b;
      dmax = std::max(dmax, dist);
    }
  const double ylo = std::max(1.0, std::min(coll * 0.5, std::isfinite(dmin) ? dmin * 0.5 : coll));
  const double yhi = std::max(prot * 3, dmax * 1.6);
  os << "set title "
     << titleWithSubtitle("Distance between every pair of UAVs, " + d.name + " (log scale)",
                          turnSubtitle(d))
     << "\n"
     << "set grid lc rgb '#dddddd'\nset grid mytics\nset xlabel 't [s]'\n"
     << "set ylabel 'd_{ij} [m]'\nset logscale y\n"
     << "set xrange [0:" << g(d.t_end_s) << "]\n"
     << "set yrange [" << g(ylo) << ":" << g(yhi) << "]\n"
     << "set key outside right top vertical samplen 2 spacing 1.1 font ',13' title 'pair'\n"
     << "set ytics (" << logTics(ylo, yhi) << ")\nset mytics 10\n"
     << "set label \"2·d_M = " << fmt("%g", coll) << " m: collision\" at graph 0.99, first "
     << g(coll * 1.12) << " right front font ',13' tc rgb '#c62828'\n"
     << "set label \"2·d_D = " << fmt("%g", prot) << " m: protection zones touch\" at graph 0.99, first "
     << g(prot * 0.9) << " right front font ',13' tc rgb '#1565c0'\n"
     << turnObjects(d);
  if (std::isfinite(dmin))
    os << "set label "
       << q("min " + fmt("%.1f", dmin) + " m (UAV " + std::to_string(amin) + "-" +
            std::to_string(bmin) + ", t = " + fmt("%.1f", tmin) + " s)")
       << " at " << g(tmin) << "," << g(dmin)
       << " point pt 7 ps 1.5 lc rgb '#000000' offset 1,-1.1 front font ',13'\n";
  std::vector<std::string> c;
  for (std::size_t i = 0; i < d.pairs.size(); ++i) {
    const PairSeries& p = d.pairs[i];
    c.push_back(sq("data/pair_" + std::to_string(p.a) + "_" + std::to_string(p.b) + ".dat") +
                " using 1:2 with lines lw 2 " + pairStyle(i) + " title " +
                q("UAV " + std::to_string(p.a) + "-" + std::to_string(p.b)));
  }
  // The two thresholds are labelled on the plot, not in the key.
  c.push_back(g(prot) + " with lines dt 2 lw 2.5 lc rgb '#1565c0' notitle");
  c.push_back(g(coll) + " with lines lw 3 lc rgb '#c62828' notitle");
  os << plotCommand(c);
  return os.str();
}

}  // namespace skein::plots
