// The figures of a run (the paper's Figs. 4-11 and the solver's times), drawn by gnuplot from
// generated data files and scripts in DIR/plots/.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "plot_internal.hpp"
#include "skein/process.hpp"
#include "skein/types.hpp"

namespace fs = std::filesystem;

namespace skein::plots {

// ---------------------------------------------------------------- text helpers (plot_internal.hpp)

// A gnuplot double-quoted string whose text reads literally in enhanced mode, except where the
// caller inserts enhanced markup itself (use raw() for that part).
std::string q(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\\\\\"; break;
      case '_': case '^': case '@': case '&': case '{': case '}': case '~':
        out += "\\\\";
        out += c;
        break;
      case '\n': out += "\\n"; break;
      default: out += c;
    }
  }
  return out + "\"";
}

// A single-quoted gnuplot string (file names): no escapes but '' for '.
std::string sq(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

std::string g(double v) { return fmt("%.7g", v); }

void writeFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw PlotError("cannot write " + path.string());
  out << text;
  if (!out) throw PlotError("failed writing " + path.string());
}

std::string terminal(const PlotOptions& o, bool png, const std::string& base) {
  std::ostringstream os;
  if (png)
    os << "set terminal pngcairo size " << o.png_width << "," << o.png_height
       << " enhanced font 'DejaVu Sans,15' linewidth 1.3 background rgb 'white'\n"
       << "set output " << sq(base + ".png") << "\n";
  else
    os << "set terminal svg size " << o.png_width << "," << o.png_height
       << " enhanced font 'DejaVu Sans,15' linewidth 1.3 background rgb 'white'\n"
       << "set output " << sq(base + ".svg") << "\n";
  return os.str();
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += sep;
    out += parts[i];
  }
  return out;
}

std::string plotCommand(const std::vector<std::string>& clauses) {
  return "plot " + join(clauses, ", \\\n     ") + "\n";
}

namespace {

const char* uavColor(std::size_t index) {
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                  "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};
  return kColors[index % (sizeof(kColors) / sizeof(kColors[0]))];
}

// Pairs: ten clearly different colours, then dash types for the next ten.
std::string pairStyle(std::size_t index) {
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                  "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#000000"};
  std::string s = "lc rgb '" + std::string(kColors[index % 10]) + "'";
  s += " dt " + std::to_string(1 + static_cast<int>(index / 10) % 5);
  return s;
}

double radToDegD(double r) { return r * 180.0 / M_PI; }

std::string uavData(int id) { return "data/uav" + std::to_string(id) + ".dat"; }

// ---------------------------------------------------------------- data files

struct Layout {
  // Trajectory extent in km, padded.
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  bool have_reference = false;
  int hist_max = 0;  // largest count of a solve-time histogram bin
};

// The rows nearest to t = 0, interval, 2 interval, ... (within one step), and the last row.
template <typename Row, typename TimeOf>
std::vector<const Row*> marks(const std::vector<Row>& rows, double interval, double dt,
                              TimeOf time_of) {
  std::vector<const Row*> out;
  if (rows.empty() || interval <= 0) return out;
  std::size_t i = 0;
  for (int k = 0;; ++k) {
    const double target = k * interval;
    if (target > time_of(rows.back()) + 0.5 * dt) break;
    while (i + 1 < rows.size() &&
           std::abs(time_of(rows[i + 1]) - target) <= std::abs(time_of(rows[i]) - target))
      ++i;
    if (std::abs(time_of(rows[i]) - target) <= dt + 1e-9) out.push_back(&rows[i]);
  }
  return out;
}

Layout writeData(const RunData& d, const PlotOptions& opt, const fs::path& data_dir) {
  Layout lay;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  auto extend = [&](double x, double y, double r) {
    xmin = std::min(xmin, x - r);
    xmax = std::max(xmax, x + r);
    ymin = std::min(ymin, y - r);
    ymax = std::max(ymax, y + r);
  };

  for (const auto& [id, rows] : d.by_uav) {
    std::ostringstream os;
    os << "# UAV " << id << " of run " << d.name << "\n"
       << "# t_s x_km y_km heading_deg speed_mps roll_deg cmd_speed_mps cmd_roll_deg "
          "x_err_m y_err_m distance_error_m heading_err_deg obstacle_active avoiding solve_ms "
          "iterations fallback\n";
    for (const LogRow& r : rows) {
      os << g(r.t_s) << ' ' << g(r.x_m / 1000) << ' ' << g(r.y_m / 1000) << ' '
         << g(radToDegD(r.heading_rad)) << ' ' << g(r.speed_mps) << ' '
         << g(radToDegD(r.roll_rad)) << ' ' << g(r.cmd_speed_mps) << ' '
         << g(radToDegD(r.cmd_roll_rad)) << ' ' << g(r.x_m - r.x_des_m) << ' '
         << g(r.y_m - r.y_des_m) << ' ' << g(r.distance_error_m) << ' '
         << g(radToDegD(wrapAngle(r.heading_rad - r.heading_des_rad))) << ' '
         << (r.obstacle_active ? 1 : 0) << ' ' << (r.avoiding ? 1 : 0) << ' '
         << g(r.solve_us / 1000) << ' ' << r.iterations << ' ' << (r.fallback ? 1 : 0) << '\n';
      extend(r.x_m / 1000, r.y_m / 1000, 0);
    }
    writeFile(data_dir / ("uav" + std::to_string(id) + ".dat"), os.str());

    std::ostringstream ms;
    ms << "# marks of UAV " << id << " every " << opt.marker_interval_s
       << " s: t_s x_km y_km heading_rad\n";
    for (const LogRow* r : marks(rows, opt.marker_interval_s, d.dt_s,
                                 [](const LogRow& row) { return row.t_s; }))
      ms << g(r->t_s) << ' ' << g(r->x_m / 1000) << ' ' << g(r->y_m / 1000) << ' '
         << g(r->heading_rad) << '\n';
    writeFile(data_dir / ("marks_uav" + std::to_string(id) + ".dat"), ms.str());
  }

  // The reference point, at the log's step times.
  if (d.reference) {
    ReferenceTrajectory ref(*d.reference);
    std::vector<ReferencePoint> pts;
    std::vector<double> ts;
    const auto steps = static_cast<long>(std::llround(d.t_end_s / d.dt_s));
    for (long k = 0; k <= steps; ++k) {
      ts.push_back(k * d.dt_s);
      pts.push_back(ref.at(k * d.dt_s));
    }
    std::ostringstream os;
    os << "# reference point: t_s x_km y_km heading_rad\n";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      os << g(ts[i]) << ' ' << g(pts[i].x_m / 1000) << ' ' << g(pts[i].y_m / 1000) << ' '
         << g(pts[i].heading_rad) << '\n';
      extend(pts[i].x_m / 1000, pts[i].y_m / 1000, 0);
    }
    writeFile(data_dir / "reference.dat", os.str());
    std::ostringstream ms;
    ms << "# reference marks every " << opt.marker_interval_s
       << " s: t_s x_km y_km heading_rad label_x_km label_y_km\n";
    std::vector<std::size_t> idx(pts.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    // Columns 5, 6: where the time label goes: beside the formation, on the side (right or
    // left, near or far) farthest from the obstacles and from the UAVs at that time.
    for (const std::size_t* i : marks(idx, opt.marker_interval_s, d.dt_s,
                                      [&](std::size_t j) { return ts[j]; })) {
      const ReferencePoint& p = pts[*i];
      const double rx = std::cos(p.heading_rad), ry = -std::sin(p.heading_rad);  // right
      double best_x = 0, best_y = 0, best_score = -std::numeric_limits<double>::infinity();
      for (double dist : {d.formation_right_extent_m + 550, d.formation_right_extent_m + 1100})
        for (double side : {1.0, -1.0}) {
          const double lx = p.x_m + side * dist * rx, ly = p.y_m + side * dist * ry;
          double score = std::numeric_limits<double>::infinity();
          for (const Obstacle& o : d.obstacles)
            score = std::min(score, std::hypot(lx - o.x_m, ly - o.y_m) - o.radius_m);
          for (const auto& [id, rows] : d.by_uav) {
            const auto it = std::lower_bound(
                rows.begin(), rows.end(), ts[*i],
                [](const LogRow& r, double t) { return r.t_s < t; });
            if (it != rows.end()) score = std::min(score, std::hypot(lx - it->x_m, ly - it->y_m));
          }
          // Prefer the near right-hand place when it is clear enough (450 m).
          score = std::min(score, 450.0) - (dist > d.formation_right_extent_m + 600 ? 1 : 0) -
                  (side < 0 ? 0.5 : 0);
          if (score > best_score) best_score = score, best_x = lx, best_y = ly;
        }
      ms << g(ts[*i]) << ' ' << g(p.x_m / 1000) << ' ' << g(p.y_m / 1000) << ' '
         << g(p.heading_rad) << ' ' << g(best_x / 1000) << ' ' << g(best_y / 1000) << '\n';
    }
    writeFile(data_dir / "marks_reference.dat", ms.str());
    lay.have_reference = true;
  }

  std::ostringstream ob;
  ob << "# obstacles: x_km y_km radius_km\n";
  for (const Obstacle& o : d.obstacles) {
    ob << g(o.x_m / 1000) << ' ' << g(o.y_m / 1000) << ' ' << g(o.radius_m / 1000) << '\n';
    extend(o.x_m / 1000, o.y_m / 1000, o.radius_m / 1000);
  }
  writeFile(data_dir / "obstacles.dat", ob.str());

  for (const PairSeries& p : d.pairs) {
    std::ostringstream os;
    os << "# distance between UAV " << p.a << " and UAV " << p.b << ": t_s distance_m\n";
    for (const auto& [t, dist] : p.t_d) os << g(t) << ' ' << g(dist) << '\n';
    writeFile(data_dir / ("pair_" + std::to_string(p.a) + "_" + std::to_string(p.b) + ".dat"),
              os.str());
  }

  // Solve-time histogram: 40 bins up to the largest solve time (robust to a single outlier:
  // the top bin collects everything above the 99.9th percentile).
  std::vector<double> all;
  for (const auto& [id, rows] : d.by_uav)
    for (const LogRow& r : rows) all.push_back(r.solve_us / 1000);
  std::sort(all.begin(), all.end());
  double top = all.empty() ? 1.0 : all[static_cast<std::size_t>(0.999 * (all.size() - 1))];
  if (!(top > 0)) top = all.empty() || !(all.back() > 0) ? 1.0 : all.back();
  const int bins = 40;
  const double width = top / bins;
  std::ostringstream hs;
  hs << "# solve-time histogram, bin width " << width << " ms (last bin: everything above)\n"
     << "# bin_centre_ms";
  for (int id : d.ids) hs << " uav" << id;
  hs << '\n';
  std::vector<std::vector<int>> counts(d.ids.size(), std::vector<int>(bins, 0));
  for (std::size_t u = 0; u < d.ids.size(); ++u)
    for (const LogRow& r : d.by_uav.at(d.ids[u])) {
      int b = static_cast<int>(std::floor((r.solve_us / 1000) / width));
      counts[u][std::clamp(b, 0, bins - 1)]++;
    }
  for (int b = 0; b < bins; ++b) {
    hs << g((b + 0.5) * width);
    for (std::size_t u = 0; u < d.ids.size(); ++u) {
      hs << ' ' << counts[u][b];
      lay.hist_max = std::max(lay.hist_max, counts[u][b]);
    }
    hs << '\n';
  }
  writeFile(data_dir / "solve_hist.dat", hs.str());

  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  const double span = std::max({xmax - xmin, ymax - ymin, 0.5});
  const double pad = 0.04 * span;
  lay.xmin = xmin - pad;
  lay.xmax = xmax + pad;
  lay.ymin = ymin - pad;
  lay.ymax = ymax + pad;
  // Widen the shorter side so that the equal-scale plot fills the canvas (the plot box spans
  // about 90 % of the width and 74 % of the height, see trajectoriesBody's margins).
  const double target = (0.9 * opt.png_width) / (0.74 * opt.png_height);
  const double w = lay.xmax - lay.xmin, h = lay.ymax - lay.ymin;
  if (w / h < target) {
    const double grow = (target * h - w) / 2;
    lay.xmin -= grow;
    lay.xmax += grow;
  } else {
    const double grow = (w / target - h) / 2;
    lay.ymin -= grow;
    lay.ymax += grow;
  }
  return lay;
}

// ---------------------------------------------------------------- scripts

std::string turnObjects(const RunData& d) {
  std::ostringstream os;
  for (const TurnSegment& s : d.turns) {
    if (s.rate_radps == 0) continue;
    os << "set object rect from " << g(s.from_s) << ", graph 0 to " << g(s.to_s)
       << ", graph 1 behind fc rgb '#ebebeb' fs solid 1.0 noborder\n";
  }
  return os.str();
}

// "grey band: reference turn (w_r = ... rad/s)" in enhanced markup, or "" without turns.
std::string turnSubtitle(const RunData& d) {
  double rate = 0;
  for (const TurnSegment& t : d.turns)
    if (std::abs(t.rate_radps) > std::abs(rate)) rate = t.rate_radps;
  if (rate == 0) return "";
  return "grey band: reference turn (w_r = " + fmt("%g", rate) + " rad/s)";
}

// A title (literal text) with a smaller second line in enhanced markup (built by the caller from
// fixed words and numbers only).
std::string titleWithSubtitle(const std::string& main, const std::string& sub) {
  std::string t = q(main);
  if (sub.empty()) return t;
  t.pop_back();
  return t + "\\n{/*0.75 " + sub + "}\"";
}

std::string tolString(double v) { return fmt("%g", v); }

std::string header(const RunData& d) {
  std::ostringstream os;
  os << "# Generated by skein (makeRunArtifacts) for run '" << d.name << "'.\n"
     << "# Re-run by hand from the plots folder: cd DIR/plots && gnuplot gnuplot/NAME.gp\n";
  return os.str();
}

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
  for (std::size_t i = 0; i < d.obstacles.size(); ++i) {
    const Obstacle& ob = d.obstacles[i];
    const std::string name = "O" + std::to_string(i + 1);
    const std::string radius = "R " + fmt("%g", ob.radius_m / 1000) + " km";
    if (2 * ob.radius_m / 1000 >= 0.06 * span)  // room inside the circle
      os << "set label " << q(name + "\n" + radius) << " at " << g(ob.x_m / 1000) << ","
         << g(ob.y_m / 1000) << " center front font ',12' tc rgb '#333333'\n";
    else  // under it
      os << "set label " << q(name + ", " + radius) << " at " << g(ob.x_m / 1000) << ","
         << g((ob.y_m - ob.radius_m) / 1000) << " center front offset 0,-0.8 font ',12' tc rgb '#333333'\n";
  }
  std::vector<std::string> c;
  if (!d.obstacles.empty())
    c.push_back("'data/obstacles.dat' using 1:2:3 with circles lc rgb '#8a8a8a' notitle");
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
  if (!d.obstacles.empty())
    c.push_back("NaN with boxes fs transparent solid 0.35 border lc rgb '#555555' fc rgb '#8a8a8a' "
                "title 'obstacle (true scale)'");
  c.push_back("NaN with lines lw 6 lc rgb '#666666' title 'obstacle mode (thick)'");
  os << plotCommand(c);
  return os.str();
}

// Vertical dashed line at t (formation) in the current panel.
std::string formedArrow(double t) {
  return "set arrow from " + g(t) + ", graph 0 to " + g(t) +
         ", graph 1 nohead dt 3 lw 2 lc rgb '#2e7d32' back\n";
}

std::optional<double> formationTime(const RunData& d, int id) {
  if (!d.summary.contains("uavs") || !d.summary["uavs"].is_array()) return std::nullopt;
  for (const auto& u : d.summary["uavs"])
    if (u.contains("id") && u["id"].is_number() && u["id"].get<int>() == id &&
        u.contains("formation_time_s") && u["formation_time_s"].is_number())
      return u["formation_time_s"].get<double>();
  return std::nullopt;
}

// [lo, hi] of the values with room on top for a one- or two-row key inside the panel.
std::string rangeWithKeyRoom(double lo, double hi, double room = 0.3) {
  if (!(hi > lo)) hi = lo + 1;
  const double span = hi - lo;
  // Zero stays the floor of quantities that cannot be negative.
  return "[" + g(lo == 0 ? 0.0 : lo - 0.05 * span) + ":" + g(hi + room / (1 - room) * span) + "]";
}

std::string inputsBody(const RunData& d, const PlotOptions&) {
  std::ostringstream os;
  const int id = d.uav_id;
  const std::string f = sq(uavData(id));
  const auto formed = formationTime(d, id);
  const double vmin = d.bounds.speed_min_mps, vmax = d.bounds.speed_max_mps;
  const double rmax = radToDegD(d.bounds.roll_max_rad);
  const std::vector<LogRow>& rows = d.by_uav.at(id);
  double emin = 0, emax = 0, hmin = 0, hmax = 0, smin = vmin, smax = vmax;
  for (const LogRow& r : rows) {
    for (double e : {r.x_m - r.x_des_m, r.y_m - r.y_des_m, r.distance_error_m}) {
      emin = std::min(emin, e);
      emax = std::max(emax, e);
    }
    const double h = radToDegD(wrapAngle(r.heading_rad - r.heading_des_rad));
    hmin = std::min(hmin, h);
    hmax = std::max(hmax, h);
    smin = std::min({smin, r.speed_mps, r.cmd_speed_mps});
    smax = std::max({smax, r.speed_mps, r.cmd_speed_mps});
  }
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

  // (a) speed
  os << "set title '(a) speed'\nset ylabel 'v [m/s]'\n"
     << "set yrange " << rangeWithKeyRoom(smin, smax, 0.24) << "\n";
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
  // (c) position errors
  os << "set title '(c) position errors'\nset ylabel 'error [m]'\n"
     << "set yrange " << rangeWithKeyRoom(emin, emax, 0.24) << "\n";
  {
    std::vector<std::string> c = {
        f + " using 1:9 with lines lw 2 lc rgb '#ff7f0e' title 'x - x^d'",
        f + " using 1:10 with lines lw 2 lc rgb '#2ca02c' title 'y - y^d'",
        f + " using 1:11 with lines lw 2.5 lc rgb '#000000' title 'distance error e'"};
    os << plotCommand(c);
  }
  // (d) heading error
  os << "set title '(d) heading error'\nset ylabel 'ψ - ψ_r [deg]'\n"
     << "set yrange " << rangeWithKeyRoom(hmin, hmax, 0.24) << "\n";
  {
    std::vector<std::string> c = {
        f + " using 1:12 with lines lw 2 lc rgb '#9467bd' title 'heading error ψ - ψ_r'",
        "0 with lines lw 1 lc rgb '#888888' notitle"};
    os << plotCommand(c);
  }
  os << "unset multiplot\n";
  return os.str();
}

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

std::string solveTimesBody(const RunData& d, const PlotOptions&, const Layout& lay) {
  std::ostringstream os;
  std::string xt;
  for (std::size_t i = 0; i < d.ids.size(); ++i)
    xt += (i ? ", " : "") + q("UAV " + std::to_string(d.ids[i])) + " " + std::to_string(i + 1);
  std::string title = "NMPC solves, " + d.name;
  if (d.solver_max_time_s > 0)
    title += " (wall-clock bound per solve: " + fmt("%g", d.solver_max_time_s * 1000) + " ms)";
  std::string sub = "boxes: quartiles and median, whiskers: min-max";
  if (!turnSubtitle(d).empty()) sub += ",   " + turnSubtitle(d);
  double smax = 0;
  for (const auto& [id, rows] : d.by_uav)
    for (const LogRow& r : rows) smax = std::max(smax, r.solve_us / 1000);
  const int hmax = lay.hist_max;
  os << "set multiplot layout 2,2 title " << titleWithSubtitle(title, sub)
     << " font ',17'\n"
     << "set grid lc rgb '#dddddd'\n"
     << "set style boxplot nooutliers range 1e9\nset style data boxplot\nset boxwidth 0.5\n"
     << "set lmargin 10\n"
     << "set pointsize 0.4\n";

  // (a) solve time over the run
  os << "set title '(a) solve time over the run'\nset xlabel 't [s]'\nset ylabel 'solve time [ms]'\n"
     << "set xrange [0:" << g(d.t_end_s) << "]\nset yrange " << rangeWithKeyRoom(0, smax, 0.15)
     << "\nset key inside top center horizontal opaque reverse Left samplen 1 width 1 font ',12'\n"
     << turnObjects(d);
  {
    std::vector<std::string> c;
    for (std::size_t i = 0; i < d.ids.size(); ++i)
      c.push_back(sq(uavData(d.ids[i])) + " using 1:15 with points pt 7 ps 0.45 lc rgb '" +
                  uavColor(i) + "' title " + q("UAV " + std::to_string(d.ids[i])));
    os << plotCommand(c);
  }
  os << "unset object\n";
  // (b) distribution of solve times per UAV
  os << "set title '(b) solve time per UAV'\n"
     << "set xlabel ''\nset ylabel 'solve time [ms]'\nunset key\n"
     << "set xrange [0.3:" << g(d.ids.size() + 0.7) << "]\nset yrange [0:*]\n"
     << "set xtics (" << xt << ")\n";
  {
    std::vector<std::string> c;
    for (std::size_t i = 0; i < d.ids.size(); ++i)
      c.push_back(sq(uavData(d.ids[i])) + " using (" + std::to_string(i + 1) +
                  "):15 with boxplot lc rgb '" + uavColor(i) + "' fs solid 0.4 notitle");
    os << plotCommand(c);
  }
  // (c) iterations per UAV
  os << "set title '(c) SLSQP iterations per solve'\nset ylabel 'iterations'\n";
  {
    std::vector<std::string> c;
    for (std::size_t i = 0; i < d.ids.size(); ++i)
      c.push_back(sq(uavData(d.ids[i])) + " using (" + std::to_string(i + 1) +
                  "):16 with boxplot lc rgb '" + uavColor(i) + "' fs solid 0.4 notitle");
    os << plotCommand(c);
  }
  // (d) histogram
  os << "set title '(d) histogram of solve times'\nset xlabel 'solve time [ms]'\n"
     << "set ylabel 'solves'\nset xtics auto\nset xrange [0:*]\nset yrange " << rangeWithKeyRoom(0, hmax, 0.15)
     << "\nset key inside top center horizontal opaque reverse Left samplen 2 width 1 font ',12'\n";
  {
    std::vector<std::string> c;
    for (std::size_t i = 0; i < d.ids.size(); ++i)
      c.push_back("'data/solve_hist.dat' using 1:" + std::to_string(i + 2) +
                  " with histeps lw 2 lc rgb '" + uavColor(i) + "' title " +
                  q("UAV " + std::to_string(d.ids[i])));
    os << plotCommand(c);
  }
  os << "unset multiplot\n";
  return os.str();
}

// ---------------------------------------------------------------- running gnuplot

struct Job {
  std::string name;
  process::Child gnuplot;  // none when it could not be started
  std::string spawn_error;
};

Job spawnGnuplot(const std::string& program, const fs::path& plots_dir_in, const std::string& name) {
  Job job;
  job.name = name;
  // Absolute: gnuplot changes to the plots folder before it loads the script, so a path
  // relative to our working directory (--out results/demo) would not be found from there.
  std::error_code ec;
  fs::path plots_dir = fs::absolute(plots_dir_in, ec);
  if (ec) plots_dir = plots_dir_in;
  const std::string cd = "cd " + sq(plots_dir.string());
  const std::string script = "gnuplot/" + name + ".gp";
  process::SpawnOptions o;
  o.output_file = (plots_dir / "gnuplot" / (name + ".log")).string();
  o.search_path = true;
  try {
    job.gnuplot = process::spawn({program, "-e", cd, (plots_dir / script).string()}, o);
  } catch (const process::SpawnError& e) {
    job.spawn_error = e.error == ENOENT ? "'" + program + "' not found: install gnuplot (Debian: gnuplot-nox)"
                                        : e.what();
  }
  return job;
}

std::string tail(const fs::path& file, std::size_t max_chars) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

void preparePlotsFolder(const fs::path& plots) {
  std::error_code ec;
  fs::remove_all(plots / "data", ec);  // no stale series from an earlier drawing
  for (const fs::path& p : {plots, plots / "data", plots / "gnuplot"}) {
    fs::create_directories(p, ec);
    if (ec) throw PlotError("cannot create " + p.string() + ": " + ec.message());
  }
}

void writeFigureScript(const fs::path& plots, const PlotOptions& o, const std::string& header,
                       const std::string& name, const std::string& body) {
  std::string script = header;
  for (bool png : {true, false})
    script += "\n" + terminal(o, png, name) + "reset\nset encoding utf8\n" + body + "set output\n";
  writeFile(plots / "gnuplot" / (name + ".gp"), script);
  std::error_code ec;
  for (const char* ext : {".png", ".svg"}) fs::remove(plots / (name + ext), ec);
}

FigureResult runGnuplot(const std::string& program, const fs::path& plots,
                        const std::vector<std::string>& names) {
  FigureResult res;
  std::error_code ec;
  // All figures at once, each its own gnuplot.
  std::vector<Job> jobs;
  for (const std::string& name : names) jobs.push_back(spawnGnuplot(program, plots, name));
  for (Job& job : jobs) {
    const fs::path log = plots / "gnuplot" / (job.name + ".log");
    if (job.gnuplot.pid() < 0) {
      res.failures.push_back(job.name + ": " + job.spawn_error);
      continue;
    }
    const int status = job.gnuplot.wait().status;
    const fs::path png = plots / (job.name + ".png"), svg = plots / (job.name + ".svg");
    const bool ok_exit = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    const bool have_png = fs::is_regular_file(png, ec) && fs::file_size(png, ec) > 0;
    const bool have_svg = fs::is_regular_file(svg, ec) && fs::file_size(svg, ec) > 0;
    if (!ok_exit || !have_png || !have_svg) {
      std::string msg = job.name + ": gnuplot " +
                        (ok_exit ? std::string("wrote no ") + (have_png ? "SVG" : "PNG")
                                 : "failed (status " + std::to_string(status) + ")") +
                        "; script " + (plots / "gnuplot" / (job.name + ".gp")).string() +
                        ", log " + log.string();
      const std::string t = tail(log, 600);
      if (!t.empty()) msg += ":\n" + t;
      res.failures.push_back(msg);
    }
    if (have_png) res.pngs.push_back(png);
    if (have_svg) res.svgs.push_back(svg);
  }
  return res;
}

FigureResult drawFigures(const RunData& d, const PlotOptions& o) {
  const fs::path plots = d.dir / "plots";
  preparePlotsFolder(plots);
  const Layout lay = writeData(d, o, plots / "data");

  const std::vector<std::string> names = figureNames(d.uav_id);
  std::vector<std::string> bodies = {trajectoriesBody(d, o, lay), inputsBody(d, o),
                                     distanceErrorsBody(d, o), separationsBody(d, o),
                                     solveTimesBody(d, o, lay)};
  for (std::size_t i = 0; i < names.size(); ++i)
    writeFigureScript(plots, o, header(d), names[i], bodies[i]);
  return runGnuplot(o.gnuplot, plots, names);
}

}  // namespace skein::plots
