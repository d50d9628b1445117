// Scenario generator for N UAVs: slots (V or grid), obstacles moved with the formation, a start
// box about the formation with the base's margins, seeded initial states. Why this geometry
// (wedge, obstacles moved about the reference path, radii kept, the box about the footprint):
// docs/scenarios.md, "Generated scenarios".

#include "skein/scenario/scenario_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "scenario_document.hpp"
#include "skein/scenario/reference_path.hpp"
#include "skein/controller/controller.hpp"  // kMaxNeighbours

namespace skein {

namespace {

constexpr int kMaxGeneratedUavs = kMaxNeighbours;
using scenario_document::rounded;

[[noreturn]] void badOption(const std::string& option, const std::string& value,
                            const std::string& expected) {
  throw std::invalid_argument("option " + option + ": value '" + value + "': expected " +
                              expected);
}

double extentOf(const std::vector<FormationOffset>& slots) {
  double e = 0;
  for (const FormationOffset& o : slots) e = std::max(e, std::hypot(o.right_m, o.forward_m));
  return e;
}

// How far a formation reaches behind, ahead of and to the side of the reference point.
struct Footprint {
  double rear_m = 0, front_m = 0, half_width_m = 0;  // max of -forward, forward, |right|
};
Footprint footprintOf(const std::vector<FormationOffset>& slots) {
  Footprint f;
  f.rear_m = f.front_m = -std::numeric_limits<double>::infinity();
  for (const FormationOffset& o : slots) {
    f.rear_m = std::max(f.rear_m, -o.forward_m);
    f.front_m = std::max(f.front_m, o.forward_m);
    f.half_width_m = std::max(f.half_width_m, std::abs(o.right_m));
  }
  return f;
}

// Smallest distance between two slots of the base, or 0 for a single UAV.
double smallestSlotDistance(const std::vector<UavSpec>& uavs) {
  double best = 0;
  for (std::size_t i = 0; i < uavs.size(); ++i)
    for (std::size_t j = i + 1; j < uavs.size(); ++j) {
      const double d = std::hypot(uavs[i].offset.right_m - uavs[j].offset.right_m,
                                  uavs[i].offset.forward_m - uavs[j].offset.forward_m);
      if (best == 0 || d < best) best = d;
    }
  return best;
}

}  // namespace

FormationLayout parseFormationLayout(const std::string& name) {
  if (name == "v") return FormationLayout::kV;
  if (name == "grid") return FormationLayout::kGrid;
  badOption("--layout", name, "'v' or 'grid'");
}

ObstacleScaling parseObstacleScaling(const std::string& name) {
  if (name == "shift") return ObstacleScaling::kShift;
  if (name == "scale") return ObstacleScaling::kScale;
  badOption("--obstacles", name, "'shift' or 'scale'");
}

std::vector<FormationOffset> formationSlots(int n, FormationLayout layout, double spacing_m) {
  if (n < 1) badOption("--uavs", std::to_string(n), "at least 1");
  if (!(std::isfinite(spacing_m) && spacing_m > 0))
    badOption("--spacing-m", rounded(spacing_m, 1e-9), "a positive number");
  std::vector<FormationOffset> out;
  out.reserve(static_cast<std::size_t>(n));
  if (layout == FormationLayout::kV) {
    // Triangular lattice: row r holds r + 1 slots, spacing apart, row_step behind row r - 1.
    const double row_step = spacing_m * std::sqrt(3.0) / 2.0;
    int last_row = 0;
    while ((last_row + 1) * (last_row + 2) / 2 < n) ++last_row;
    // The reference point at the centroid of the full wedge (the paper's arrow: tip 577 m ahead).
    const double tip = 2.0 / 3.0 * last_row * row_step;
    for (int r = 0; static_cast<int>(out.size()) < n; ++r) {
      // Ends first, then inwards: left, right, second from left, second from right, ...
      for (int lo = 0, hi = r; lo <= hi && static_cast<int>(out.size()) < n; ++lo, --hi) {
        out.push_back({(lo - r / 2.0) * spacing_m, tip - r * row_step});
        if (hi != lo && static_cast<int>(out.size()) < n)
          out.push_back({(hi - r / 2.0) * spacing_m, tip - r * row_step});
      }
    }
  } else {
    const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)) - 1e-12));
    const int rows = (n + cols - 1) / cols;
    for (int q = 0; q < rows; ++q) {
      const int count = std::min(cols, n - q * cols);
      const double forward = ((rows - 1) / 2.0 - q) * spacing_m;
      for (int j = 0; j < count; ++j) out.push_back({(j - (count - 1) / 2.0) * spacing_m, forward});
    }
  }
  // Rounded to 0.1 m, as a scenario file holds them.
  for (FormationOffset& o : out) {
    o.right_m = std::round(o.right_m * 10) / 10 + 0.0;
    o.forward_m = std::round(o.forward_m * 10) / 10 + 0.0;
  }
  return out;
}

namespace {

// The slot spacing: the option's, or the base's smallest slot distance to 10 m (paper_arrow's
// offsets are rounded to 1 m: its 500 m lattice measures 499.1 m); above 2 d_D.
double slotSpacing(const Scenario& base, const GeneratorOptions& opt) {
  const double d_d = base.controller.inter_uav.protection_radius_m;
  double spacing = opt.spacing_m > 0 ? opt.spacing_m
                                     : std::round(smallestSlotDistance(base.uavs) / 10) * 10;
  if (spacing == 0) spacing = 2.5 * d_d;  // a one-UAV base: the paper's 2.5 d_D
  if (!(spacing > 2 * d_d)) {
    badOption(opt.spacing_m > 0 ? "--spacing-m" : "--base", rounded(spacing, 0.1),
              "a slot spacing above 2 d_D = " + rounded(2 * d_d, 0.1) +
                  " m (formed neighbours would sit inside each other's protection zones)");
  }
  return spacing;
}

// The base's obstacle i moved for the formation (see the top of this file), rounded to 0.1 m.
Obstacle movedObstacle(const Scenario& base, const std::string& base_source, std::size_t i,
                       const std::vector<Position>& path, const GeneratorOptions& opt,
                       double scale, double shift_left, double shift_right) {
  const Obstacle& o = base.obstacles[i];
  const Position c = o.centre();
  Position tangent;
  const Position q = nearestOnPolyline(path, c, &tangent);
  const Position d = c - q;  // from the path out to the centre
  Position nc = c;
  double radius = o.radius_m;
  if (opt.obstacles == ObstacleScaling::kScale) {
    nc = q + scale * d;
    radius = scale * o.radius_m;
  } else if (d.norm() > 0) {
    const Position right(tangent.y(), -tangent.x());
    const double shift = d.dot(right) >= 0 ? shift_right : shift_left;
    nc = q + d * ((d.norm() + shift) / d.norm());
  }
  Obstacle n;
  n.x_m = std::round(nc.x() * 10) / 10;
  n.y_m = std::round(nc.y() * 10) / 10;
  n.radius_m = std::round(radius * 10) / 10;
  // A moving obstacle keeps its velocity (what moved is its centre at t = 0).
  n.vx_mps = o.vx_mps;
  n.vy_mps = o.vy_mps;
  // An obstacle over the reference path itself would make the mission unflyable.
  if (distanceToPolyline(path, n.centre()) <= n.radius_m &&
      distanceToPolyline(path, c) > o.radius_m) {
    throw std::invalid_argument(
        base_source + ": obstacles[" + std::to_string(i) +
        "] moved for the formation covers the reference path; use fewer UAVs or a smaller "
        "--spacing-m");
  }
  return n;
}

// The base's obstacles moved for `slots`; fills g's obstacle scale and shifts.
std::vector<Obstacle> movedObstacles(const Scenario& base, const std::string& base_source,
                                     const GeneratorOptions& opt,
                                     const std::vector<FormationOffset>& slots,
                                     const std::vector<FormationOffset>& base_slots,
                                     GeneratedScenario& g) {
  const double base_extent = extentOf(base_slots);
  double scale = base_extent > 0 ? g.extent_m / base_extent : 1.0;
  if (scale < 1.01) scale = 1.0;
  // Half-widths of the formation on each side of the reference point, generated and base.
  auto halfWidth = [](const std::vector<FormationOffset>& v, double side) {
    double w = 0;
    for (const FormationOffset& o : v) w = std::max(w, side * o.right_m);
    return w;
  };
  const double shift_right = std::max(0.0, halfWidth(slots, 1) - halfWidth(base_slots, 1));
  const double shift_left = std::max(0.0, halfWidth(slots, -1) - halfWidth(base_slots, -1));
  const std::vector<Position> path = referencePolyline(base);
  std::vector<Obstacle> out;
  for (std::size_t i = 0; i < base.obstacles.size(); ++i)
    out.push_back(movedObstacle(base, base_source, i, path, opt, scale, shift_left, shift_right));
  g.obstacle_scale = opt.obstacles == ObstacleScaling::kScale ? scale : 1.0;
  g.obstacle_shift_left_m = opt.obstacles == ObstacleScaling::kScale ? 0.0 : shift_left;
  g.obstacle_shift_right_m = opt.obstacles == ObstacleScaling::kScale ? 0.0 : shift_right;
  return out;
}

// The start box: this formation's footprint with the base's margins around it (see the top).
RandomInitParams startBox(const Scenario& base, const std::vector<FormationOffset>& slots,
                          const std::vector<FormationOffset>& base_slots, GeneratedScenario& g) {
  const Footprint fp = footprintOf(slots), base_fp = footprintOf(base_slots);
  g.box_margin_behind_m = base.random_init.behind_m - base_fp.rear_m;
  g.box_margin_ahead_m = base.random_init.ahead_m - base_fp.front_m;
  g.box_margin_side_m = base.random_init.half_width_m - base_fp.half_width_m;
  RandomInitParams ri = base.random_init;
  ri.behind_m = std::round(fp.rear_m + g.box_margin_behind_m);
  ri.ahead_m = std::round(fp.front_m + g.box_margin_ahead_m);
  ri.half_width_m = std::max(0.0, std::round(fp.half_width_m + g.box_margin_side_m));
  if (ri.ahead_m < -ri.behind_m) ri.ahead_m = -ri.behind_m;
  return ri;
}

}  // namespace

GeneratedScenario generateScenario(const std::string& base_yaml, const std::string& base_source,
                                   const GeneratorOptions& opt) {
  if (opt.uavs < 1 || opt.uavs > kMaxGeneratedUavs)
    badOption("--uavs", std::to_string(opt.uavs),
              "an integer from 1 to " + std::to_string(kMaxGeneratedUavs));
  if (!(std::isfinite(opt.spacing_m) && opt.spacing_m >= 0))
    badOption("--spacing-m", rounded(opt.spacing_m, 1e-9), "a positive number (0: the base's)");

  const Scenario base = parseScenario(base_yaml, base_source);  // validates the base
  if (base.groups() > 1)
    throw ScenarioError(base_source + ": groups: the generator lays out one formation; a base with " +
                        std::to_string(base.groups() - 1) + " further group(s) is not supported");
  GeneratedScenario g;
  g.spacing_m = slotSpacing(base, opt);
  const std::vector<FormationOffset> slots = formationSlots(opt.uavs, opt.layout, g.spacing_m);
  std::vector<FormationOffset> base_slots;
  for (const UavSpec& u : base.uavs) base_slots.push_back(u.offset);
  g.extent_m = extentOf(slots);

  // The scenario as drawInitialStates needs it.
  Scenario sc = base;
  sc.uavs.clear();
  for (int i = 0; i < opt.uavs; ++i) {
    UavSpec u;
    u.id = i + 1;
    u.offset = slots[static_cast<std::size_t>(i)];
    sc.uavs.push_back(u);
  }
  sc.obstacles = movedObstacles(base, base_source, opt, slots, base_slots, g);
  sc.random_init = startBox(base, slots, base_slots, g);
  const std::vector<VehicleState> init = drawInitialStates(sc, opt.seed);

  sc.name = !opt.name.empty() ? opt.name
                              : base.name + "_" + toString(opt.layout) + "_n" +
                                    std::to_string(opt.uavs) + "_s" + std::to_string(opt.seed);
  g.yaml = scenario_document::text(base_yaml, base_source, opt, g, sc, init);
  g.scenario = parseScenario(g.yaml, opt.name.empty() ? sc.name + ".yaml" : opt.name + ".yaml");
  return g;
}

}  // namespace skein
