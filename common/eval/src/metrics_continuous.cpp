// Continuous-time safety figures: what the flown path did between the samples of log.csv.
//
// Method (b) of issue 27, an exact conservative bound. Over a segment [t0, t1] (h = t1 - t0) a
// UAV's position p(t) is compared with the point q(t) moving linearly along the chord from the
// logged p(t0) to the logged p(t1), at the same time t. Claim: if |p''(t)| <= A on the segment,
//   |p(t) - q(t)| <= A (t - t0)(t1 - t) / 2 <= A h^2 / 8.
// Proof: e = p - q has e(t0) = e(t1) = 0 and e'' = p'' (q is linear). For a unit vector n let
// f = n.e and g(t) = A (t - t0)(t1 - t) / 2, so g'' = -A. Then (f - g)'' = n.p'' + A >= 0: f - g
// is convex and 0 at both ends, hence <= 0, so f <= g. Taking n = e(t) / |e(t)| gives the claim.
// For a circular arc flown at speed v and turn rate w, A = v w and the bound is v h (w h) / 8,
// the arc's sagitta to first order (the chord's midpoint is the worst point).
//
// A for (2.1): the lateral acceleration is v psi' = g tan(roll) exactly, whatever the speed, and
// the roll is bounded by the autopilot's roll_max (and by the logged roll and roll commands,
// should they exceed it); the longitudinal one is |v'| = |u_v - v| / alpha_v, which (2.1)'s
// first-order lag makes largest at a segment's ends. The bound stays valid for any plant whose
// acceleration obeys these two figures, not only for the model's RK4 flight.
//
// Two UAVs: min over t of |p_a - p_b| >= min over t of |q_a - q_b| - D_a - D_b, and the right
// side is the closest approach of two points moving linearly, in closed form. An obstacle:
// |p - c| - R >= |q - c| - R - D, with the closest approach of the chord to the centre. Both are
// true lower bounds in continuous time, at most 2 (D_a + D_b) (resp. 2 D) below the exact figure
// (the chords are within D of the path, and D is taken off once more); with
// Table 1's bounds and Ts = 0.5 s, D <= 0.18 m in steady flight and <= 1 m at full speed change.
// A moving obstacle (constant velocity) is the same closed form on the chord relative to it.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>

#include "metrics_parts.hpp"

namespace skein::metrics {

namespace {

constexpr double kRollCap = 1.5;  // rad: tan() stays finite for a nonsense logged roll

Position at(const StepRecord& r) { return Position(r.state.x_m, r.state.y_m); }

// The largest |p''| the plant can reach between the rows a (step k) and b (step k + 1).
double accelerationBound(const StepRecord& a, const StepRecord& b, const ControllerParams& c) {
  const double roll = std::min(kRollCap, std::max({c.bounds.roll_max_rad, std::abs(a.state.roll_rad),
                                                   std::abs(b.state.roll_rad),
                                                   std::abs(a.command(kCmdRoll)),
                                                   std::abs(b.command(kCmdRoll))}));
  const double lateral = c.vehicle.gravity_mps2 * std::tan(roll);
  double dv = 0;
  for (const double u : {a.command(kCmdSpeed), b.command(kCmdSpeed)})
    for (const double v : {a.state.speed_mps, b.state.speed_mps}) dv = std::max(dv, std::abs(u - v));
  const double longitudinal = dv / c.vehicle.speed_lag_s;
  const double acc = std::hypot(lateral, longitudinal);
  return std::isfinite(acc) ? acc : std::numeric_limits<double>::infinity();
}

// A moving obstacle: its centre c(t) moves linearly too, so the chord's point relative to it,
// r(t) = q(t) - c(t), is linear over [t0, t1] and its closest approach to 0 is closed form; c(t)
// is exact, so |p - c| - R >= |r| - R - D as for a static obstacle.
double movingClearanceLowerBound(const Segment& s, const Obstacle& o) {
  const Position r0 = s.p0 - o.centreAt(s.t0);
  if (!(s.t1 > s.t0)) return r0.norm() - o.radius_m;  // no flight known: the sample itself
  const Position dr = (s.p1 - o.centreAt(s.t1)) - r0;
  double tau = 0;
  const double dr2 = dr.squaredNorm();
  if (dr2 > 0) tau = std::clamp(-r0.dot(dr) / dr2, 0.0, 1.0);
  return (r0 + tau * dr).norm() - o.radius_m - s.deviation_m;
}

}  // namespace

Segment segmentOf(const StepRecord& a, const StepRecord* b, const ControllerParams& c) {
  Segment s;
  s.p0 = s.p1 = at(a);
  s.t0 = s.t1 = a.t_s;
  if (b == nullptr || !(b->t_s > a.t_s)) return s;  // no flight known after this row
  s.p1 = at(*b);
  s.t1 = b->t_s;
  const double h = s.t1 - s.t0;
  s.deviation_m = accelerationBound(a, *b, c) * h * h / 8.0;
  return s;
}

SegmentsByStep segmentsOf(const RowsByStep& by_step, const ControllerParams& c) {
  SegmentsByStep out;
  for (auto it = by_step.begin(); it != by_step.end(); ++it) {
    const auto next = std::next(it);
    const bool has_next = next != by_step.end() && next->first == it->first + 1;
    auto& segs = out[it->first];
    for (const auto& [id, rec] : it->second) {
      const StepRecord* b = nullptr;
      if (has_next) {
        const auto found = next->second.find(id);
        if (found != next->second.end()) b = found->second;
      }
      segs.emplace(id, segmentOf(*rec, b, c));
    }
  }
  return out;
}

Approach closestApproach(const Segment& a, const Segment& b) {
  // Both on a common clock over the overlap of the two segments (a pair's segments share their
  // steps, so this is [t0, t1]); a segment without flight is its point at t0.
  const double t0 = std::max(a.t0, b.t0);
  const double t1 = std::max(t0, std::min(a.t1, b.t1));
  auto pos = [](const Segment& s, double t) -> Position {
    if (!(s.t1 > s.t0)) return s.p0;
    return s.p0 + (s.p1 - s.p0) * ((t - s.t0) / (s.t1 - s.t0));
  };
  const Position d0 = pos(a, t0) - pos(b, t0);
  const Position dd = (pos(a, t1) - pos(b, t1)) - d0;
  double tau = 0;
  const double dd2 = dd.squaredNorm();
  if (dd2 > 0) tau = std::clamp(-d0.dot(dd) / dd2, 0.0, 1.0);
  const double linear = (d0 + tau * dd).norm();
  const bool flown = t1 > t0;
  const double slack = flown ? a.deviation_m + b.deviation_m : 0.0;
  return {std::max(0.0, linear - slack), t0 + tau * (t1 - t0)};
}

double clearanceLowerBound(const Segment& s, const Obstacle& o) {
  if (o.moving()) return movingClearanceLowerBound(s, o);
  const Position c = o.centre();
  const Position d = s.p1 - s.p0;
  double tau = 0;
  const double d2 = d.squaredNorm();
  if (d2 > 0) tau = std::clamp((c - s.p0).dot(d) / d2, 0.0, 1.0);
  return (s.p0 + tau * d - c).norm() - o.radius_m - s.deviation_m;
}

}  // namespace skein::metrics

namespace skein::metrics {

namespace {

// The closest a pair came, and the steps with a pair below the collision distance.
struct Separation {
  bool has = false;
  double min_m = std::numeric_limits<double>::infinity();
  int a = 0, b = 0;
  double t_s = 0;
  int collisions = 0;

  void add(double d, int id_a, int id_b, double t) {
    if (has && d >= min_m) return;
    has = true;
    min_m = d;
    a = id_a;
    b = id_b;
    t_s = t;
  }
  void write(nlohmann::json& out, const std::string& suffix) const {
    out["min_separation" + suffix + "_m"] = has ? nlohmann::json(min_m) : nlohmann::json(nullptr);
    out["min_separation" + suffix + "_pair"] =
        has ? nlohmann::json::array({a, b}) : nlohmann::json(nullptr);
    out["min_separation" + suffix + "_t_s"] = has ? nlohmann::json(t_s) : nlohmann::json(nullptr);
    out[suffix.empty() ? std::string("collisions") : "collisions" + suffix] = collisions;
  }
};

}  // namespace

// Every pair present at a step (ids ascending, so the pair is ordered), at the step's sample and
// over the step's segment.
void addSeparations(nlohmann::json& out, const Scenario& scenario, const RowsByStep& by_step,
                    const SegmentsByStep& segments) {
  const double collision_distance = 2.0 * scenario.controller.inter_uav.collision_radius_m;
  Separation sampled, flown;
  for (const auto& [step, rows] : by_step) {
    const auto& segs = segments.at(step);
    bool hit_sampled = false, hit_flown = false;
    for (auto a = rows.begin(); a != rows.end(); ++a) {
      for (auto b = std::next(a); b != rows.end(); ++b) {
        const double dx = a->second->state.x_m - b->second->state.x_m;
        const double dy = a->second->state.y_m - b->second->state.y_m;
        const double d = std::hypot(dx, dy);
        if (d < collision_distance) hit_sampled = true;
        sampled.add(d, a->first, b->first, a->second->t_s);
        const Approach c = closestApproach(segs.at(a->first), segs.at(b->first));
        if (c.distance_m < collision_distance) hit_flown = true;
        flown.add(c.distance_m, a->first, b->first, c.t_s);
      }
    }
    if (hit_sampled) ++sampled.collisions;
    if (hit_flown) ++flown.collisions;
  }
  flown.write(out, "");
  sampled.write(out, "_sampled");
}

}  // namespace skein::metrics
