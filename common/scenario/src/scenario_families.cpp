// The sweep families' draws (scenario_families.hpp has the ranges; docs/campaigns.md the why).
#include "skein/scenario/scenario_families.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "scenario_document.hpp"
#include "skein/controller/controller.hpp"  // kMaxNeighbours: the most UAVs of a scenario
#include "skein/model/reference.hpp"
#include "skein/scenario/reference_path.hpp"
#include "skein/scenario/scenario.hpp"
#include "uniform_draw.hpp"

namespace skein {

namespace {

using scenario_document::rounded;
using uniform_draw::uniform;
using uniform_draw::uniform01;
using uniform_draw::uniformInt;

constexpr int kMaxAttempts = 10000;  // per obstacle or UAV, then the draw fails
constexpr double kPi = 3.14159265358979323846;

struct NamedFamily {
  Family family;
  const char* name;
};
constexpr NamedFamily kFamilies[] = {{Family::kLargeObstacles, "large_obstacles"},
                                     {Family::kObstacleField, "obstacle_field"},
                                     {Family::kPopup, "popup"},
                                     {Family::kMoving, "moving"},
                                     {Family::kTightStart, "tight_start"},
                                     {Family::kHeadOn, "head_on"}};

[[noreturn]] void cannotDraw(const FamilyDraw& d, const std::string& what) {
  throw ScenarioError(d.scenario.source_file + ": family " + toString(d.family) + ", seed " +
                      std::to_string(d.seed) + ": " + what);
}

// The reference point at time t with its forward and right unit vectors.
struct PathPoint {
  Position p, forward, right;
};
PathPoint referenceAt(const Scenario& sc, double t_s) {
  const ReferencePoint r = ReferenceTrajectory(sc.reference).at(t_s);
  const Position f(std::sin(r.heading_rad), std::cos(r.heading_rad));
  return {Position(r.x_m, r.y_m), f, Position(f.y(), -f.x())};
}

// Rounded as the scenario file writes it, so that the file loads back to the same obstacle.
Obstacle roundedObstacle(const Position& c, double radius_m, const Position& v = Position::Zero()) {
  Obstacle o;
  o.x_m = std::round(c.x() * 10) / 10;
  o.y_m = std::round(c.y() * 10) / 10;
  o.radius_m = std::round(radius_m * 10) / 10;
  o.vx_mps = std::round(v.x() * 100) / 100;
  o.vy_mps = std::round(v.y() * 100) / 100;
  return o;
}

bool coversAStart(const Obstacle& o, const std::vector<VehicleState>& starts, double clearance_m) {
  for (const VehicleState& s : starts)
    if (obstacleClearance(Position(s.x_m, s.y_m), o) < clearance_m) return true;
  return false;
}

// The base's random_init draw among `obstacles`, without the start-feasibility test.
void drawBoxStarts(FamilyDraw& d, const std::vector<Obstacle>& obstacles) {
  Scenario sc = d.scenario;
  sc.obstacles = obstacles;
  const std::vector<VehicleState> s =
      drawInitialStates(sc, d.seed, nullptr, StartScreening::kCheapChecksOnly);
  for (std::size_t i = 0; i < s.size(); ++i) d.scenario.uavs[i].initial = s[i];
}

std::vector<VehicleState> startsOf(const Scenario& sc) {
  std::vector<VehicleState> out;
  for (const UavSpec& u : sc.uavs) out.push_back(u.initial);
  return out;
}

std::string describe(const Obstacle& o) {
  std::string s = "centre (" + rounded(o.x_m, 0.1) + ", " + rounded(o.y_m, 0.1) + ") m, radius " +
                  rounded(o.radius_m, 0.1) + " m";
  if (o.moving()) s += ", velocity (" + rounded(o.vx_mps, 0.01) + ", " + rounded(o.vy_mps, 0.01) + ") m/s";
  return s;
}

void drawLargeObstacles(FamilyDraw& d, std::mt19937_64& rng) {
  drawBoxStarts(d, {});
  const std::vector<VehicleState> starts = startsOf(d.scenario);
  const double clearance = d.scenario.random_init.min_obstacle_clearance_m;
  const double v_r = d.scenario.reference.speed_mps;
  d.scenario.obstacles.clear();
  const int n = uniformInt(rng, 1, 4);
  for (int i = 0; i < n; ++i) {
    const double r = uniform(rng, 300, 5000);
    const bool on_path = uniform01(rng) < 0.5;
    const double side = uniform01(rng) < 0.5 ? -1 : 1;
    bool placed = false;
    for (int a = 0; a < kMaxAttempts && !placed; ++a) {
      const double along = uniform(rng, 0, 25000);
      const double lateral = on_path ? uniform(rng, -r, r) : side * (r + uniform(rng, 0, 2000));
      const PathPoint pp = referenceAt(d.scenario, along / v_r);
      const Obstacle o = roundedObstacle(pp.p + lateral * pp.right, r);
      if (coversAStart(o, starts, clearance)) continue;
      d.scenario.obstacles.push_back(o);
      d.notes.push_back("obstacles[" + std::to_string(i) + "]: " + describe(o) + ", " +
                        rounded(along, 1) + " m along the path, " + rounded(lateral, 1) +
                        " m to its right (" + (on_path ? "on the path" : "beside it") + ")");
      placed = true;
    }
    if (!placed) cannotDraw(d, "no place for obstacle " + std::to_string(i) + " clear of the starts");
  }
}

// Edge-to-edge distance of two obstacles (negative: they overlap).
double gapM(const Obstacle& a, const Obstacle& b) {
  return (a.centre() - b.centre()).norm() - a.radius_m - b.radius_m;
}

// A candidate of the field: `j` the earlier obstacle it is drawn beside (-1: the first one).
Obstacle fieldCandidate(const FamilyDraw& d, std::mt19937_64& rng, double r, int j) {
  if (j < 0) {
    const PathPoint pp = referenceAt(d.scenario, uniform(rng, 8000, 20000) / d.scenario.reference.speed_mps);
    return roundedObstacle(pp.p + uniform(rng, -1000, 1000) * pp.right, r);
  }
  const Obstacle& o = d.scenario.obstacles[static_cast<std::size_t>(j)];
  const double angle = uniform(rng, 0, 2 * kPi), gap = uniform(rng, 200, 800);
  return roundedObstacle(o.centre() + (o.radius_m + r + gap) * Position(std::sin(angle), std::cos(angle)), r);
}

void drawObstacleField(FamilyDraw& d, std::mt19937_64& rng) {
  drawBoxStarts(d, {});
  const std::vector<VehicleState> starts = startsOf(d.scenario);
  const double clearance = d.scenario.random_init.min_obstacle_clearance_m;
  const std::vector<Position> path = referencePolyline(d.scenario);
  d.scenario.obstacles.clear();
  const int n = uniformInt(rng, 4, 8);
  for (int i = 0; i < n; ++i) {
    const double r = uniform(rng, 300, 1500);
    bool placed = false;
    for (int a = 0; a < kMaxAttempts && !placed; ++a) {
      const int j = i == 0 ? -1 : uniformInt(rng, 0, i - 1);
      const Obstacle o = fieldCandidate(d, rng, r, j);
      bool ok = distanceToPolyline(path, o.centre()) <= 2500 && !coversAStart(o, starts, clearance);
      for (const Obstacle& p : d.scenario.obstacles) ok = ok && gapM(o, p) >= 200;
      if (!ok) continue;
      d.scenario.obstacles.push_back(o);
      d.notes.push_back("obstacles[" + std::to_string(i) + "]: " + describe(o) +
                        (j < 0 ? std::string(", the first")
                               : ", " + rounded(gapM(o, d.scenario.obstacles[static_cast<std::size_t>(j)]), 1) +
                                     " m from obstacles[" + std::to_string(j) + "]"));
      placed = true;
    }
    if (!placed) cannotDraw(d, "no place for obstacle " + std::to_string(i) + " of the field");
  }
}

void drawPopup(FamilyDraw& d, std::mt19937_64& rng) {
  const Scenario& sc = d.scenario;
  const int first = static_cast<int>(std::ceil(60 / sc.dt_s - 1e-9));
  const int last = static_cast<int>(std::floor(150 / sc.dt_s + 1e-9));
  if (last >= sc.steps()) cannotDraw(d, "duration_s " + rounded(sc.duration_s, 0.1) + " is shorter than 150 s");
  const int step = uniformInt(rng, first, last);
  const double r = uniform(rng, 300, 2000);
  const bool inside = uniform01(rng) < 1.0 / 3;
  const PathPoint pp = referenceAt(sc, step * sc.dt_s);
  double right = 0, forward = 0;
  if (inside) {  // a point of the slots' bounding box
    double r0 = 0, r1 = 0, f0 = 0, f1 = 0;
    for (const UavSpec& u : sc.uavs) {
      r0 = std::min(r0, u.offset.right_m), r1 = std::max(r1, u.offset.right_m);
      f0 = std::min(f0, u.offset.forward_m), f1 = std::max(f1, u.offset.forward_m);
    }
    right = uniform(rng, r0, r1);
    forward = uniform(rng, f0, f1);
  } else {
    forward = uniform(rng, 3000, 5000);
    right = uniform(rng, -1000, 1000);
  }
  const Obstacle o = roundedObstacle(pp.p + forward * pp.forward + right * pp.right, r);
  ObstacleUpdate u;
  u.step = step;
  u.obstacles = sc.obstacles;
  u.obstacles.push_back(o);
  d.map_update = u;
  d.notes.push_back("from step " + std::to_string(step) + " (t = " + rounded(step * sc.dt_s, 0.1) +
                    " s) the map adds " + describe(o) + ": " + rounded(forward, 1) + " m ahead of, " +
                    rounded(right, 1) + " m right of that step's reference point (" +
                    (inside ? "inside the formation's footprint" : "ahead of the formation") + ")");
}

void drawMoving(FamilyDraw& d, std::mt19937_64& rng) {
  drawBoxStarts(d, d.scenario.obstacles);
  const std::vector<VehicleState> starts = startsOf(d.scenario);
  const double clearance = d.scenario.random_init.min_obstacle_clearance_m;
  const double v_r = d.scenario.reference.speed_mps;
  const int n = uniformInt(rng, 1, 3);
  for (int i = 0; i < n; ++i) {
    const double r = uniform(rng, 300, 1500), speed = uniform(rng, 20, 100);
    bool placed = false;
    for (int a = 0; a < kMaxAttempts && !placed; ++a) {
      const double t_cross = uniform(rng, 20, 150), along = uniform(rng, -2000, 2000);
      const double side = uniform01(rng) < 0.5 ? -1 : 1;
      const double angle = side * uniform(rng, 30, 150) * kPi / 180;
      const PathPoint pp = referenceAt(d.scenario, t_cross + along / v_r);  // on the path
      const Position dir = std::cos(angle) * pp.forward + std::sin(angle) * pp.right;
      const Obstacle o = roundedObstacle(pp.p - speed * t_cross * dir, r, speed * dir);
      if (coversAStart(o, starts, clearance)) continue;
      d.scenario.obstacles.push_back(o);
      d.notes.push_back("obstacles[" + std::to_string(d.scenario.obstacles.size() - 1) + "]: " +
                        describe(o) + " (" + rounded(speed, 0.1) + " m/s): crosses the path at t = " +
                        rounded(t_cross, 0.1) + " s, " + rounded(along, 1) +
                        " m along it from that time's reference point, at " +
                        rounded(angle * 180 / kPi, 0.1) + " deg to its heading");
      placed = true;
    }
    if (!placed) cannotDraw(d, "no track for moving obstacle " + std::to_string(i) + " clear of the starts");
  }
}

void drawTightStart(FamilyDraw& d, std::mt19937_64& rng) {
  Scenario& sc = d.scenario;
  const double min_sep = 2 * sc.controller.inter_uav.protection_radius_m;
  const double side = min_sep * std::ceil(std::sqrt(static_cast<double>(sc.uavs.size()))) * 1.2;
  const PathPoint pp = referenceAt(sc, 0);
  const RandomInitParams& ri = sc.random_init;
  const InputBounds& b = sc.controller.bounds;
  std::vector<VehicleState> placed;
  for (std::size_t i = 0; i < sc.uavs.size(); ++i) {
    bool ok = false;
    for (int a = 0; a < kMaxAttempts && !ok; ++a) {  // four draws per attempt
      const Position p = pp.p + uniform(rng, -side / 2, side / 2) * pp.forward +
                         uniform(rng, -side / 2, side / 2) * pp.right;
      VehicleState s;
      s.x_m = p.x();
      s.y_m = p.y();
      s.heading_rad = uniform(rng, 0, 2 * kPi);
      s.speed_mps = std::clamp(uniform(rng, ri.speed_min_mps, ri.speed_max_mps), b.speed_min_mps, b.speed_max_mps);
      ok = true;
      for (const VehicleState& q : placed) ok = ok && std::hypot(s.x_m - q.x_m, s.y_m - q.y_m) >= min_sep;
      for (const Obstacle& o : sc.obstacles) ok = ok && obstacleClearance(p, o) >= ri.min_obstacle_clearance_m;
      if (ok) placed.push_back(s);
    }
    if (!ok) cannotDraw(d, "no place for uavs[" + std::to_string(i) + "] in a square of " + rounded(side, 1) + " m");
  }
  assignToSlots(sc, placed);
  for (std::size_t i = 0; i < placed.size(); ++i) sc.uavs[i].initial = placed[i];
  d.notes.push_back("starts: a square of side " + rounded(side, 0.1) + " m about the reference start, " +
                    rounded(min_sep, 0.1) + " m (2 d_D) apart, any heading");
}

// A second formation, the base's slots about a straight reference that meets the base's
// reference point head on: at t_c it passes within `lateral` of it, on a heading off the
// reverse of the base's there by `off`. Ids follow the base's.
void drawHeadOn(FamilyDraw& d, std::mt19937_64& rng) {
  Scenario& sc = d.scenario;
  if (2 * sc.uavs.size() > static_cast<std::size_t>(kMaxNeighbours))
    cannotDraw(d, "head_on doubles the base's " + std::to_string(sc.uavs.size()) + " UAVs: at most " +
                      std::to_string(kMaxNeighbours / 2));
  if (2.0 * static_cast<double>(sc.uavs.size()) * sc.steps() > kMaxUavSteps)
    cannotDraw(d, "head_on doubles the base's UAV-steps beyond " + rounded(kMaxUavSteps, 1));
  sc.obstacles.clear();  // the family is of traffic: each reference clear to fly
  const double t_c = uniform(rng, 40, 130);
  const double off_deg = uniform(rng, -20, 20);
  const double lateral = uniform(rng, -500, 500);
  const PathPoint meet = referenceAt(sc, t_c);
  const double psi_a = std::atan2(meet.forward.x(), meet.forward.y());
  // Rounded as the file writes it (0.1 deg, 0.1 m), so that the file loads to this reference.
  const double heading_deg =
      std::round(std::fmod(radToDeg(psi_a) + 180 + off_deg + 360, 360) * 10) / 10;
  ReferenceDefinition b;
  b.heading_rad = degToRad(heading_deg);
  b.speed_mps = sc.reference.speed_mps;
  const Position fb(std::sin(b.heading_rad), std::cos(b.heading_rad));
  const Position start = meet.p + lateral * meet.right - b.speed_mps * t_c * fb;
  b.x_m = std::round(start.x() * 10) / 10;
  b.y_m = std::round(start.y() * 10) / 10;
  sc.group_references = {b};
  int next_id = 0;
  for (const UavSpec& u : sc.uavs) next_id = std::max(next_id, u.id + 1);
  const std::size_t n = sc.uavs.size();
  for (std::size_t i = 0; i < n; ++i) {
    UavSpec u = sc.uavs[i];
    u.id = next_id + static_cast<int>(i);
    u.group = 1;
    sc.uavs.push_back(u);
  }
  drawBoxStarts(d, {});
  d.notes.push_back("group 1: uavs " + std::to_string(next_id) + ".." +
                    std::to_string(next_id + static_cast<int>(n) - 1) +
                    " in the base's slots about a straight reference from (" + rounded(b.x_m, 0.1) +
                    ", " + rounded(b.y_m, 0.1) + ") m at heading " + rounded(heading_deg, 0.1) +
                    " deg, meeting the base's reference point at t = " + rounded(t_c, 0.1) + " s, " +
                    rounded(lateral, 0.1) + " m to its right, " + rounded(off_deg, 0.1) +
                    " deg off head-on; no obstacles");
}

}  // namespace

const std::vector<Family>& allFamilies() {
  static const std::vector<Family> all = {Family::kLargeObstacles, Family::kObstacleField,
                                          Family::kPopup,          Family::kMoving,
                                          Family::kTightStart,     Family::kHeadOn};
  return all;
}

const char* toString(Family family) {
  for (const NamedFamily& f : kFamilies)
    if (f.family == family) return f.name;
  return "?";
}

Family parseFamily(const std::string& name) {
  std::string names;
  for (const NamedFamily& f : kFamilies) {
    if (name == f.name) return f.family;
    names += std::string(names.empty() ? "" : ", ") + f.name;
  }
  throw std::invalid_argument("family '" + name + "': expected one of " + names);
}

FamilyDraw drawFamily(const Scenario& base, Family family, std::uint64_t seed) {
  FamilyDraw d;
  d.family = family;
  d.seed = seed;
  d.scenario = base;
  d.scenario.name = base.name + "_" + toString(family) + "_s" + std::to_string(seed);
  d.scenario.warnings.clear();
  if (base.groups() > 1) cannotDraw(d, "groups: the families draw about one formation's reference");
  // Its own stream, apart from drawInitialStates' mt19937_64(seed): seed_seq is specified
  // exactly by the standard, so the worlds are the same on every platform.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(family) + 27u};
  std::mt19937_64 rng(seq);
  switch (family) {
    case Family::kLargeObstacles: drawLargeObstacles(d, rng); break;
    case Family::kObstacleField: drawObstacleField(d, rng); break;
    case Family::kPopup: drawPopup(d, rng); break;
    case Family::kMoving: drawMoving(d, rng); break;
    case Family::kTightStart: drawTightStart(d, rng); break;
    case Family::kHeadOn: drawHeadOn(d, rng); break;
  }
  return d;
}

}  // namespace skein
