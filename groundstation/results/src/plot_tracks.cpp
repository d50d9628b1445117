// The figures of where the UAVs flew (the trajectories, paper Figs. 4, 8) and of how one UAV was
// commanded (its inputs, states and tracking errors, Figs. 5, 9).
#include <algorithm>
#include <sstream>
#include <vector>

#include "plot_figure_parts.hpp"
#include "skein/model/types.hpp"

namespace skein::plots {

namespace {

// Vertical dashed line at t (formation) in the current panel.
std::string formedArrow(double t) {
  return "set arrow from " + g(t) + ", graph 0 to " + g(t) +
         ", graph 1 nohead dt 3 lw 2 lc rgb '#2e7d32' back\n";
}

// The inputs figure's value ranges: speeds (the bounds at least), position and heading errors.
struct InputRanges {
  double emin = 0, emax = 0, hmin = 0, hmax = 0, smin = 0, smax = 0;
};

InputRanges inputRanges(const RunData& d, const std::vector<LogRow>& rows) {
  InputRanges x;
  x.smin = d.bounds.speed_min_mps;
  x.smax = d.bounds.speed_max_mps;
  for (const LogRow& r : rows) {
    for (double e : {r.x_m - r.x_des_m, r.y_m - r.y_des_m, r.distance_error_m}) {
      x.emin = std::min(x.emin, e);
      x.emax = std::max(x.emax, e);
    }
    const double h = radToDeg(wrapAngle(r.heading_rad - r.heading_des_rad));
    x.hmin = std::min(x.hmin, h);
    x.hmax = std::max(x.hmax, h);
    x.smin = std::min({x.smin, r.speed_mps, r.cmd_speed_mps});
    x.smax = std::max({x.smax, r.speed_mps, r.cmd_speed_mps});
  }
  return x;
}

// Panels (a) speed and (b) roll of data file f: commanded, actual and the bounds.
std::string commandPanels(const RunData& d, const std::string& f, const InputRanges& x) {
  std::ostringstream os;
  const double vmin = d.bounds.speed_min_mps, vmax = d.bounds.speed_max_mps;
  const double rmax = radToDeg(d.bounds.roll_max_rad);
  // (a) speed
  os << "set title '(a) speed'\nset ylabel 'v [m/s]'\n"
     << "set yrange " << rangeWithKeyRoom(x.smin, x.smax, 0.24) << "\n";
  {
    std::vector<std::string> c = {
        f + " using 1:7 with lines lw 2 lc rgb '#d62728' title 'commanded v^c'",
        f + " using 1:5 with lines lw 2 lc rgb '#1f77b4' title 'actual v'",
        g(vmin) + " with lines dt 2 lw 2 lc rgb '#000000' title " +
            q("bounds " + fmt("%g", vmin) + " / " + fmt("%g", vmax) + " m/s"),
        g(vmax) + " with lines dt 2 lw 2 lc rgb '#000000' notitle"};
    os << plotCommand(c);
  }
  // (b) roll
  os << "set title '(b) roll'\nset ylabel 'γ [deg]'\n"
     << "set yrange " << rangeWithKeyRoom(-rmax, rmax, 0.24) << "\n";
  {
    std::vector<std::string> c = {
        f + " using 1:8 with lines lw 2 lc rgb '#d62728' title 'commanded γ^c'",
        f + " using 1:6 with lines lw 2 lc rgb '#1f77b4' title 'actual γ'",
        g(rmax) + " with lines dt 2 lw 2 lc rgb '#000000' title " +
            q("bounds ±" + fmt("%g", rmax) + "°"),
        g(-rmax) + " with lines dt 2 lw 2 lc rgb '#000000' notitle"};
    os << plotCommand(c);
  }
  return os.str();
}

// Panels (c) position errors and (d) heading error of data file f.
std::string trackingPanels(const std::string& f, const InputRanges& x) {
  std::ostringstream os;
  // (c) position errors
  os << "set title '(c) position errors'\nset ylabel 'error [m]'\n"
     << "set yrange " << rangeWithKeyRoom(x.emin, x.emax, 0.24) << "\n";
  {
    std::vector<std::string> c = {
        f + " using 1:9 with lines lw 2 lc rgb '#ff7f0e' title 'x - x^d'",
        f + " using 1:10 with lines lw 2 lc rgb '#2ca02c' title 'y - y^d'",
        f + " using 1:11 with lines lw 2.5 lc rgb '#000000' title 'distance error e'"};
    os << plotCommand(c);
  }
  // (d) heading error
  os << "set title '(d) heading error'\nset ylabel 'ψ - ψ_r [deg]'\n"
     << "set yrange " << rangeWithKeyRoom(x.hmin, x.hmax, 0.24) << "\n";
  {
    std::vector<std::string> c = {
        f + " using 1:12 with lines lw 2 lc rgb '#9467bd' title 'heading error ψ - ψ_r'",
        "0 with lines lw 1 lc rgb '#888888' notitle"};
    os << plotCommand(c);
  }
  return os.str();
}

bool anyMoving(const RunData& d) {
  return std::any_of(d.obstacles.begin(), d.obstacles.end(),
                     [](const Obstacle& o) { return o.moving(); });
}

// A moving obstacle: each circle's time beside it, its name, radius and motion beside its last
// circle (where it has left the formation's path).
void movingObstacleLabels(std::ostringstream& os, const RunData& d, std::size_t i,
                          const std::string& when) {
  const std::vector<double> instants = obstacleInstants(d, i);
  for (const double t : instants) {
    const Obstacle at = obstacleAt(d.obstacles[i], t);
    os << "set label " << q("t " + fmt("%g", t) + " s") << " at "
       << g((at.x_m + at.radius_m) / 1000) << "," << g(at.y_m / 1000)
       << " left front offset 0.5,0 font ',11' tc rgb '#333333'\n";
  }
  const Obstacle last = obstacleAt(d.obstacles[i], instants.back());
  const std::string text = "O" + std::to_string(i + 1) + ", R " +
                           fmt("%g", last.radius_m / 1000) + " km\n" +
                           obstacleMotionText(d.obstacles[i]) + (when.empty() ? "" : "\n" + when);
  os << "set label " << q(text) << " at " << g((last.x_m + last.radius_m) / 1000) << ","
     << g(last.y_m / 1000) << " left front offset 0.5,-1.4 font ',12' tc rgb '#333333'\n";
}

// Every obstacle's name and radius: inside its circle where there is room, else under it.
void obstacleLabels(std::ostringstream& os, const RunData& d, double span) {
  for (std::size_t i = 0; i < d.obstacles.size(); ++i) {
    const Obstacle& ob = d.obstacles[i];
    // An obstacle of a map that was not in force the whole run (--obstacles-at) says when it was.
    const std::string when = i < d.obstacle_in_force.size() ? d.obstacle_in_force[i] : "";
    if (ob.moving()) {
      movingObstacleLabels(os, d, i, when);
      continue;
    }
    const std::string name = "O" + std::to_string(i + 1);
    std::string radius = "R " + fmt("%g", ob.radius_m / 1000) + " km";
    if (!when.empty()) radius += "\n" + when;
    if (2 * ob.radius_m / 1000 >= 0.06 * span)  // room inside the circle
      os << "set label " << q(name + "\n" + radius) << " at " << g(ob.x_m / 1000) << ","
         << g(ob.y_m / 1000) << " center front font ',12' tc rgb '#333333'\n";
    else  // under it
      os << "set label " << q(name + ", " + radius) << " at " << g(ob.x_m / 1000) << ","
         << g((ob.y_m - ob.radius_m) / 1000) << " center front offset 0,-0.8 font ',12' tc rgb '#333333'\n";
  }
}

// The trajectories' curves: obstacles, the reference point, every UAV's track with its arrows,
// then the time labels and the key's entries.
std::vector<std::string> trajectoryCurves(const RunData& d, const Layout& lay, double arrow_km) {
  std::vector<std::string> c;
  if (!d.obstacles.empty())
    c.push_back("'data/obstacles.dat' using 1:2:3 with circles lc rgb '#8a8a8a' notitle");
  if (anyMoving(d))
    c.push_back("'data/obstacle_tracks.dat' using 1:2 with linespoints dt 3 lw 2 pt 7 ps 0.6 "
                "lc rgb '#555555' notitle");
  if (lay.have_reference && !d.group_references.empty())
    c.push_back("'data/reference_groups.dat' using 2:3 with lines dt 4 lw 2 lc rgb '#444444' notitle");
  if (lay.have_reference) {
    c.push_back("'data/reference.dat' using 2:3 with lines dt 2 lw 2 lc rgb '#000000' notitle");
    c.push_back("'data/marks_reference.dat' using 2:3:(" + g(arrow_km) + "*sin($4)):(" +
                g(arrow_km) +
                "*cos($4)) with vectors head filled size screen 0.009,25 lw 2 lc rgb '#000000' "
                "notitle");
  }
  for (std::size_t i = 0; i < d.ids.size(); ++i) {
    const int id = d.ids[i];
    const std::string col = std::string("lc rgb '") + uavColor(i) + "'";
    c.push_back(sq(uavData(id)) + " using 2:3 with lines lw 2 " + col + " title " +
                q("UAV " + std::to_string(id)));
    // Thick overlay where the UAV's obstacle penalty is active.
    c.push_back(sq(uavData(id)) + " using 2:($13 > 0 ? $3 : NaN) with lines lw 6 " + col +
                " notitle");
    c.push_back(sq("data/marks_uav" + std::to_string(id) + ".dat") + " using 2:3:(" +
                g(arrow_km) + "*sin($4)):(" + g(arrow_km) +
                "*cos($4)) with vectors head filled size screen 0.009,25 lw 2 " + col +
                " notitle");
  }
  // Time labels last, on top of the lines.
  if (lay.have_reference)
    c.push_back("'data/marks_reference.dat' using 5:6:(sprintf('%g s', $1)) with labels boxed "
                "font ',11' tc rgb '#000000' notitle");
  if (lay.have_reference)
    c.push_back("NaN with lines dt 2 lw 2 lc rgb '#000000' title 'reference point'");
  if (lay.have_reference && !d.group_references.empty())
    c.push_back("NaN with lines dt 4 lw 2 lc rgb '#444444' title 'reference point of another group'");
  if (!d.obstacles.empty())
    c.push_back("NaN with boxes fs transparent solid 0.35 border lc rgb '#555555' fc rgb '#8a8a8a' "
                "title 'obstacle (true scale)'");
  if (anyMoving(d))
    c.push_back("NaN with lines dt 3 lw 2 lc rgb '#555555' title 'moving obstacle (centre)'");
  c.push_back("NaN with lines lw 6 lc rgb '#666666' title 'obstacle mode (thick)'");
  return c;
}

}  // namespace

std::string trajectoriesBody(const RunData& d, const PlotOptions& o, const Layout& lay) {
  std::ostringstream os;
  const double span = std::max(lay.xmax - lay.xmin, lay.ymax - lay.ymin);
  const double arrow_km = 0.03 * span;
  os << "set title " << q("Trajectories, " + d.name + ": arrows mark position and heading every " +
                           fmt("%g", o.marker_interval_s) + " s" +
                           (lay.have_reference ? " (times at the reference point)" : ""))
     << "\n"
     << "set xlabel 'x (east) [km]'\nset ylabel 'y (north) [km]'\n"
     << "set size ratio -1\nset bmargin at screen 0.19\nset tmargin at screen 0.93\n"
     << "set xrange [" << g(lay.xmin) << ":" << g(lay.xmax) << "]\n"
     << "set yrange [" << g(lay.ymin) << ":" << g(lay.ymax) << "]\n"
     << "set grid lc rgb '#dddddd'\nset xtics out nomirror\nset ytics out nomirror\n"
     << "set key at screen 0.5,0.015 center bottom horizontal box samplen 2.5 spacing 1.1 width 1\n"
     << "set style textbox opaque fc rgb 'white' noborder margins 1,1\n"
     << "set style fill transparent solid 0.35 border lc rgb '#555555'\n";
  obstacleLabels(os, d, span);
  os << plotCommand(trajectoryCurves(d, lay, arrow_km));
  return os.str();
}

std::string inputsBody(const RunData& d, const PlotOptions&) {
  std::ostringstream os;
  const int id = d.uav_id;
  const std::string f = sq(uavData(id));
  const auto formed = formationTime(d, id);
  const InputRanges x = inputRanges(d, d.by_uav.at(id));
  // The shading and the dashed line are explained once, under the title.
  std::string subtitle = turnSubtitle(d);
  if (formed)
    subtitle += std::string(subtitle.empty() ? "" : ",   ") + "green dotted line: UAV " +
                std::to_string(id) + " in formation from " + fmt("%.1f", *formed) + " s";
  const std::string title = titleWithSubtitle(
      "UAV " + std::to_string(id) + ": commands, states and tracking errors, " + d.name, subtitle);
  os << "set multiplot layout 2,2 title " << title << " font ',17'\n"
     << "set grid lc rgb '#dddddd'\nset xlabel 't [s]'\n"
     << "set xrange [0:" << g(d.t_end_s) << "]\n"
     << "set key inside top center horizontal opaque reverse Left samplen 1.5 spacing 1.25 width 1 font ',12'\n"
     << "set lmargin 10\nset rmargin 3\n"
     << turnObjects(d);
  if (formed) os << formedArrow(*formed);
  os << commandPanels(d, f, x) << trackingPanels(f, x) << "unset multiplot\n";
  return os.str();
}

}  // namespace skein::plots
