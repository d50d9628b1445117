// The words of start feasibility: each escape manoeuvre and each conflict, as the generators
// and the simulator report them.
#include <cmath>
#include <locale>
#include <sstream>
#include <string>
#include <vector>

#include "skein/safety/start_feasibility.hpp"

namespace skein {

namespace {

std::string fmt(double v, int decimals) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << (std::abs(v) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : v);
  return os.str();
}

std::string speedWords(EscapeManoeuvre::Speed s) {
  switch (s) {
    case EscapeManoeuvre::Speed::kMin: return "at min speed";
    case EscapeManoeuvre::Speed::kMax: return "at max speed";
    case EscapeManoeuvre::Speed::kHold: break;
  }
  return "at the held speed";
}

std::string uavName(const std::vector<int>& ids, int index) {
  const int id = index < static_cast<int>(ids.size()) ? ids[static_cast<std::size_t>(index)]
                                                      : index + 1;
  return "UAV " + std::to_string(id);
}

std::string obstacleName(const std::vector<Obstacle>& obstacles, int j) {
  std::string s = "obstacles[" + std::to_string(j) + "]";
  if (j >= 0 && j < static_cast<int>(obstacles.size())) {
    const Obstacle& o = obstacles[static_cast<std::size_t>(j)];
    s += " (centre (" + fmt(o.x_m, 1) + ", " + fmt(o.y_m, 1) + "), radius " + fmt(o.radius_m, 1) +
         " m";
    // A moving one: its centre is where it stands at the test's start, and it goes on at this.
    if (o.moving()) s += ", moving at (" + fmt(o.vx_mps, 1) + ", " + fmt(o.vy_mps, 1) + ") m/s";
    s += ")";
  }
  return s;
}

}  // namespace

std::string EscapeManoeuvre::describe() const {
  if (turn == 0) return "level " + speedWords(speed);
  std::string s = std::string("hard ") + (turn < 0 ? "left" : "right") + " turn";
  s += std::isfinite(turn_s) ? " for " + fmt(turn_s, 0) + " s, then level," : " throughout";
  return s + " " + speedWords(speed);
}

std::vector<std::string> describeConflicts(const StartFeasibilityReport& r,
                                           const std::vector<int>& ids,
                                           const std::vector<Obstacle>& obstacles) {
  const std::vector<EscapeManoeuvre>& family = escapeFamily();
  auto man = [&](int m) { return family[static_cast<std::size_t>(m)].describe(); };
  const std::string over = " over " + fmt(r.horizon_s, 1) + " s";
  std::vector<std::string> out;
  for (const ObstacleConflict& c : r.obstacle_conflicts) {
    std::string names;
    for (std::size_t k = 0; k < c.obstacles.size(); ++k)
      names += (k == 0 ? "" : ", ") + obstacleName(obstacles, c.obstacles[k]);
    const bool one = c.obstacles.size() == 1;
    out.push_back(uavName(ids, c.uav) + " and " + names + ": every escape manoeuvre" + over +
                  " enters " + (one ? "it" : "one of them") + " (or comes within " +
                  fmt(r.clearance_margin_m, 1) + " m of its edge) within " + fmt(c.within_s, 1) +
                  " s (the one that stays out longest: " + man(c.best_manoeuvre) +
                  (one ? "" : ", into obstacles[" + std::to_string(c.best_obstacle) + "]") + ")");
  }
  for (const PairConflict& c : r.pair_conflicts) {
    const std::string a = uavName(ids, c.a), b = uavName(ids, c.b);
    out.push_back(a + " and " + b + ": every combination of their escape manoeuvres" + over +
                  (c.apart_only_through_obstacles ? " that keeps both clear of the obstacles" : "") +
                  " brings them closer than " + fmt(r.separation_m, 1) + " m within " +
                  fmt(c.within_s, 1) + " s (the one that keeps them apart longest: " + a + " " +
                  man(c.best_a) + ", " + b + " " + man(c.best_b) + ")" +
                  (c.apart_only_through_obstacles
                       ? "; only flying into an obstacle keeps them apart"
                       : ""));
  }
  return out;
}

}  // namespace skein
