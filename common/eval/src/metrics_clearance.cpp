#include <algorithm>
#include <iterator>
#include <limits>
#include <vector>

#include "metrics_parts.hpp"

namespace skein::metrics {

namespace {

// The closest rows came to an obstacle of their map, and the rows inside one: at the samples
// (add(p, ...)) or over the rows' segments (add(segment, ...), see metrics_continuous.cpp).
struct Clearance {
  bool has = false;
  double min_m = std::numeric_limits<double>::infinity();
  int incursions = 0;

  // A sample at mission time t_s: each obstacle where it stands then.
  void add(const Position& p, double t_s, const std::vector<Obstacle>& obstacles) {
    bool inside = false;
    for (const Obstacle& o : obstacles) {
      const double c = obstacleClearance(p, obstacleAt(o, t_s));
      if (c < 0) inside = true;
      if (!has || c < min_m) {
        has = true;
        min_m = c;
      }
    }
    if (inside) ++incursions;
  }
  void add(const Segment& s, const std::vector<Obstacle>& obstacles) {
    bool inside = false;
    for (const Obstacle& o : obstacles) {
      const double c = clearanceLowerBound(s, o);
      if (c < 0) inside = true;
      if (!has || c < min_m) {
        has = true;
        min_m = c;
      }
    }
    if (inside) ++incursions;
  }
  void add(const Clearance& other) {
    if (other.has && (!has || other.min_m < min_m)) min_m = other.min_m;
    has = has || other.has;
    incursions += other.incursions;
  }
  nlohmann::json min() const { return has ? nlohmann::json(min_m) : nlohmann::json(nullptr); }
};

nlohmann::json obstaclesJson(const std::vector<Obstacle>& obstacles) {
  nlohmann::json list = nlohmann::json::array();
  for (const Obstacle& o : obstacles) {
    nlohmann::json e = {{"x_m", o.x_m}, {"y_m", o.y_m}, {"radius_m", o.radius_m}};
    if (o.moving()) {  // static entries keep their three keys; (x_m, y_m) is the centre at t = 0
      e["vx_mps"] = o.vx_mps;
      e["vy_mps"] = o.vy_mps;
    }
    list.push_back(std::move(e));
  }
  return list;
}

}  // namespace

void addClearances(nlohmann::json& out, const ObstacleSchedule& maps, const RowsByStep& by_step,
                   const SegmentsByStep& segments, std::int64_t steps) {
  const std::vector<ObstacleMapSpan> spans = maps.spans(steps);
  std::vector<Clearance> per_map(spans.size()), sampled(spans.size());
  for (const auto& [step, rows] : by_step) {
    // The map of `step` is the last to come into force by then (rows outside [0, steps), which
    // a run's own log does not have, go to the first or the last map, as ObstacleSchedule::at).
    // A segment [t_k, t_k+1] is judged against the map of its start step k.
    const auto after = std::upper_bound(spans.begin(), spans.end(), std::max<std::int64_t>(step, 0),
                                        [](std::int64_t k, const ObstacleMapSpan& s) { return k < s.from_step; });
    const std::size_t i = static_cast<std::size_t>(std::distance(spans.begin(), after)) - 1;
    const auto& segs = segments.at(step);
    for (const auto& [id, rec] : rows) {
      sampled[i].add(Position(rec->state.x_m, rec->state.y_m), rec->t_s, *spans[i].obstacles);
      per_map[i].add(segs.at(id), *spans[i].obstacles);
    }
  }
  Clearance run, run_sampled;
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < spans.size(); ++i) {
    run.add(per_map[i]);
    run_sampled.add(sampled[i]);
    list.push_back({{"from_step", spans[i].from_step},
                    {"to_step", spans[i].to_step},
                    {"source", spans[i].source},
                    {"obstacle_count", spans[i].obstacles->size()},
                    {"obstacles", obstaclesJson(*spans[i].obstacles)},
                    {"min_obstacle_clearance_m", per_map[i].min()},
                    {"obstacle_incursions", per_map[i].incursions},
                    {"min_obstacle_clearance_sampled_m", sampled[i].min()},
                    {"obstacle_incursions_sampled", sampled[i].incursions}});
  }
  out["min_obstacle_clearance_m"] = run.min();
  out["obstacle_incursions"] = run.incursions;
  out["min_obstacle_clearance_sampled_m"] = run_sampled.min();
  out["obstacle_incursions_sampled"] = run_sampled.incursions;
  out["obstacle_maps"] = std::move(list);
}

}  // namespace skein::metrics
