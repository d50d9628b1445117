// The data files of a run's figures (DIR/plots/data/), written from the log, the summary and
// the scenario, and the trajectory extent they span.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "plot_figure_parts.hpp"
#include "skein/model/types.hpp"

namespace fs = std::filesystem;

namespace skein::plots {

std::vector<double> obstacleInstants(const RunData& d, std::size_t i) {
  if (!d.obstacles[i].moving()) return {0.0};
  const auto [from, to] = i < d.obstacle_span_s.size() ? d.obstacle_span_s[i]
                                                        : std::pair<double, double>(0, d.t_end_s);
  return {from, (from + to) / 2, to};
}

std::string obstacleMotionText(const Obstacle& o) {
  if (!o.moving()) return "";
  double bearing = std::atan2(o.vx_mps, o.vy_mps) * 180 / kPi;  // from north, clockwise
  if (bearing < 0) bearing += 360;
  return "moves at " + fmt("%g", std::hypot(o.vx_mps, o.vy_mps)) + " m/s towards " +
         fmt("%.0f", bearing) + "°";
}

namespace {

// The extent of what the trajectories figure shows, in km.
struct Extent {
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  void extend(double x, double y, double r) {
    xmin = std::min(xmin, x - r);
    xmax = std::max(xmax, x + r);
    ymin = std::min(ymin, y - r);
    ymax = std::max(ymax, y + r);
  }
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

// uavN.dat (every logged row) and marks_uavN.dat (the position and heading marks) of each UAV.
void writeUavFiles(const RunData& d, const PlotOptions& opt, const fs::path& data_dir, Extent& ext) {
  for (const auto& [id, rows] : d.by_uav) {
    std::ostringstream os;
    os << "# UAV " << id << " of run " << d.name << "\n"
       << "# t_s x_km y_km heading_deg speed_mps roll_deg cmd_speed_mps cmd_roll_deg "
          "x_err_m y_err_m distance_error_m heading_err_deg obstacle_active avoiding solve_ms "
          "iterations fallback\n";
    for (const LogRow& r : rows) {
      os << g(r.t_s) << ' ' << g(r.x_m / 1000) << ' ' << g(r.y_m / 1000) << ' '
         << g(radToDeg(r.heading_rad)) << ' ' << g(r.speed_mps) << ' '
         << g(radToDeg(r.roll_rad)) << ' ' << g(r.cmd_speed_mps) << ' '
         << g(radToDeg(r.cmd_roll_rad)) << ' ' << g(r.x_m - r.x_des_m) << ' '
         << g(r.y_m - r.y_des_m) << ' ' << g(r.distance_error_m) << ' '
         << g(radToDeg(wrapAngle(r.heading_rad - r.heading_des_rad))) << ' '
         << (r.obstacle_active ? 1 : 0) << ' ' << (r.avoiding ? 1 : 0) << ' '
         << g(r.solve_us / 1000) << ' ' << r.iterations << ' ' << (r.fallback ? 1 : 0) << '\n';
      ext.extend(r.x_m / 1000, r.y_m / 1000, 0);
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
}

// Where the time label of reference mark p (at time t) goes: beside the formation, on the side
// (right or left, near or far) farthest from the obstacles and from the UAVs at that time.
std::pair<double, double> labelPlace(const RunData& d, const ReferencePoint& p, double t) {
  const double rx = std::cos(p.heading_rad), ry = -std::sin(p.heading_rad);  // right
  double best_x = 0, best_y = 0, best_score = -std::numeric_limits<double>::infinity();
  for (double dist : {d.formation_right_extent_m + 550, d.formation_right_extent_m + 1100})
    for (double side : {1.0, -1.0}) {
      const double lx = p.x_m + side * dist * rx, ly = p.y_m + side * dist * ry;
      double score = std::numeric_limits<double>::infinity();
      for (const Obstacle& o : d.obstacles)  // a moving one where it is at t
        score = std::min(score, obstacleClearance(Position(lx, ly), obstacleAt(o, t)));
      for (const auto& [id, rows] : d.by_uav) {
        const auto it = std::lower_bound(rows.begin(), rows.end(), t,
                                         [](const LogRow& r, double at) { return r.t_s < at; });
        if (it != rows.end()) score = std::min(score, std::hypot(lx - it->x_m, ly - it->y_m));
      }
      // Prefer the near right-hand place when it is clear enough (450 m).
      score = std::min(score, 450.0) - (dist > d.formation_right_extent_m + 600 ? 1 : 0) -
              (side < 0 ? 0.5 : 0);
      if (score > best_score) best_score = score, best_x = lx, best_y = ly;
    }
  return {best_x, best_y};
}

// reference.dat (the reference point at the log's step times) and marks_reference.dat (its marks,
// with where their time labels go in columns 5, 6).
void writeReferenceFiles(const RunData& d, const PlotOptions& opt, const fs::path& data_dir,
                         Extent& ext) {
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
    ext.extend(pts[i].x_m / 1000, pts[i].y_m / 1000, 0);
  }
  writeFile(data_dir / "reference.dat", os.str());
  std::ostringstream ms;
  ms << "# reference marks every " << opt.marker_interval_s
     << " s: t_s x_km y_km heading_rad label_x_km label_y_km\n";
  std::vector<std::size_t> idx(pts.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  for (const std::size_t* i : marks(idx, opt.marker_interval_s, d.dt_s,
                                    [&](std::size_t j) { return ts[j]; })) {
    const ReferencePoint& p = pts[*i];
    const auto [label_x, label_y] = labelPlace(d, p, ts[*i]);
    ms << g(ts[*i]) << ' ' << g(p.x_m / 1000) << ' ' << g(p.y_m / 1000) << ' '
       << g(p.heading_rad) << ' ' << g(label_x / 1000) << ' ' << g(label_y / 1000) << '\n';
  }
  writeFile(data_dir / "marks_reference.dat", ms.str());
  if (d.group_references.empty()) return;
  std::ostringstream gs;  // one block per further group, a blank line between
  gs << "# the further groups' reference points: t_s x_km y_km\n";
  for (const ReferenceDefinition& def : d.group_references) {
    const ReferenceTrajectory gr(def);
    for (std::size_t i = 0; i < ts.size(); ++i) {
      const ReferencePoint p = gr.at(ts[i]);
      gs << g(ts[i]) << ' ' << g(p.x_m / 1000) << ' ' << g(p.y_m / 1000) << '\n';
      ext.extend(p.x_m / 1000, p.y_m / 1000, 0);
    }
    gs << '\n';
  }
  writeFile(data_dir / "reference_groups.dat", gs.str());
}

// obstacles.dat (every circle drawn: a moving obstacle's at obstacleInstants),
// obstacle_tracks.dat (a moving obstacle's centre from the start to the end of its span, one
// block per obstacle) and pair_A_B.dat (the distance of each pair over time).
void writeObstacleAndPairFiles(const RunData& d, const fs::path& data_dir, Extent& ext) {
  std::ostringstream ob, tracks;
  ob << "# obstacles: x_km y_km radius_km t_s\n";
  tracks << "# moving obstacles' centres: x_km y_km t_s, one block per obstacle\n";
  for (std::size_t i = 0; i < d.obstacles.size(); ++i) {
    const Obstacle& o = d.obstacles[i];
    const std::vector<double> instants = obstacleInstants(d, i);
    for (const double t : instants) {
      const Obstacle at = obstacleAt(o, t);
      ob << g(at.x_m / 1000) << ' ' << g(at.y_m / 1000) << ' ' << g(at.radius_m / 1000) << ' '
         << g(t) << '\n';
      ext.extend(at.x_m / 1000, at.y_m / 1000, at.radius_m / 1000);
    }
    if (!o.moving()) continue;
    for (const double t : {instants.front(), instants.back()}) {
      const Position c = o.centreAt(t);
      tracks << g(c.x() / 1000) << ' ' << g(c.y() / 1000) << ' ' << g(t) << '\n';
    }
    tracks << "\n\n";
  }
  writeFile(data_dir / "obstacles.dat", ob.str());
  writeFile(data_dir / "obstacle_tracks.dat", tracks.str());

  for (const PairSeries& p : d.pairs) {
    std::ostringstream os;
    os << "# distance between UAV " << p.a << " and UAV " << p.b << ": t_s distance_m\n";
    for (const auto& [t, dist] : p.t_d) os << g(t) << ' ' << g(dist) << '\n';
    writeFile(data_dir / ("pair_" + std::to_string(p.a) + "_" + std::to_string(p.b) + ".dat"),
              os.str());
  }
}

// solve_hist.dat, the solve-time histogram of every UAV; returns the largest bin count.
// 40 bins up to the largest solve time (robust to a single outlier: the top bin collects
// everything above the 99.9th percentile).
int writeSolveHistogram(const RunData& d, const fs::path& data_dir) {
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
  int hist_max = 0;
  for (int b = 0; b < bins; ++b) {
    hs << g((b + 0.5) * width);
    for (std::size_t u = 0; u < d.ids.size(); ++u) {
      hs << ' ' << counts[u][b];
      hist_max = std::max(hist_max, counts[u][b]);
    }
    hs << '\n';
  }
  writeFile(data_dir / "solve_hist.dat", hs.str());
  return hist_max;
}

// The padded extent, widened to the canvas' shape.
Layout fitLayout(Extent e, const PlotOptions& opt) {
  Layout lay;
  if (!std::isfinite(e.xmin)) e.xmin = 0, e.xmax = 1, e.ymin = 0, e.ymax = 1;
  const double span = std::max({e.xmax - e.xmin, e.ymax - e.ymin, 0.5});
  const double pad = 0.04 * span;
  lay.xmin = e.xmin - pad;
  lay.xmax = e.xmax + pad;
  lay.ymin = e.ymin - pad;
  lay.ymax = e.ymax + pad;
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

}  // namespace

Layout writeData(const RunData& d, const PlotOptions& opt, const fs::path& data_dir) {
  Extent ext;
  writeUavFiles(d, opt, data_dir, ext);
  if (d.reference) writeReferenceFiles(d, opt, data_dir, ext);
  writeObstacleAndPairFiles(d, data_dir, ext);
  const int hist_max = writeSolveHistogram(d, data_dir);
  Layout lay = fitLayout(ext, opt);
  lay.have_reference = d.reference.has_value();
  lay.hist_max = hist_max;
  return lay;
}

}  // namespace skein::plots
