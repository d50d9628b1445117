// The report's verdicts against the paper's claims: convergence, no collision, inputs within
// bounds, obstacles avoided (the sharp turn's are in report_turn.cpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "report_parts.hpp"

namespace skein::plots::report {

namespace {

void convergence(std::ostringstream& os, const RunData& d, const json& uavs, double deadline) {
  std::vector<std::string> late, never;
  double last = 0;
  int last_id = 0;
  for (const json& u : uavs) {
    const int id = isNum(u, "id") ? u["id"].get<int>() : 0;
    if (!isNum(u, "formation_time_s")) {
      never.push_back("UAV " + std::to_string(id) + " never formed (final error " +
                      num(u, "final_distance_error_m") + " m)");
      continue;
    }
    const double t = u["formation_time_s"];
    if (t >= last) last = t, last_id = id;
    if (t > deadline)
      late.push_back("UAV " + std::to_string(id) + " formed at " + fmt("%.1f", t) + " s, " +
                     fmt("%.1f", t - deadline) + " s late");
  }
  const bool pass = !uavs.empty() && late.empty() && never.empty();
  os << "- " << verdict(pass) << " Convergence (paper: all UAVs in formation within about "
     << fmt("%g", deadline) << " s): ";
  if (uavs.empty()) {
    os << "the summary lists no UAV.\n";
  } else if (pass) {
    os << "all " << uavs.size() << " UAVs in formation by " << fmt("%.1f", last) << " s (UAV "
       << last_id << " last), " << fmt("%.1f", deadline - last) << " s before "
       << fmt("%g", deadline) << " s.\n";
  } else {
    std::vector<std::string> all = late;
    all.insert(all.end(), never.begin(), never.end());
    for (std::size_t i = 0; i < all.size(); ++i) os << (i ? "; " : "") << all[i];
    os << " (in formation: error below " << fmt("%g", d.formation_tolerance_m) << " m held "
       << "for the scenario's hold time).\n";
  }
}

void noCollision(std::ostringstream& os, const RunData& d, const json& s) {
  const double coll = 2 * d.collision_radius_m;
  const bool have = isNum(s, "min_separation_m");
  const double min_sep = have ? s["min_separation_m"].get<double>() : 0;
  const long long collisions = isNum(s, "collisions") ? s["collisions"].get<long long>() : -1;
  const bool pass = collisions == 0 && (!have || min_sep >= coll);
  os << "- " << verdict(pass) << " No collision (paper: inter-UAV distances never reach 2·d_M = "
     << fmt("%g", coll) << " m): ";
  if (have) {
    os << "min separation " << fmt("%.1f", min_sep) << " m";
    const json& pair = s["min_separation_pair"];
    if (pair.is_array() && pair.size() == 2)
      os << " (UAV " << pair[0].dump() << "-" << pair[1].dump() << " at t = "
         << num(s, "min_separation_t_s") << " s)";
    os << ", " << (collisions >= 0 ? std::to_string(collisions) : "-")
       << " steps with a collision.\n";
  } else {
    os << "no pair was ever logged at the same step.\n";
  }
}

void inputsWithinBounds(std::ostringstream& os, const RunData& d, const json& s) {
  const long long violations =
      isNum(s, "bound_violations") ? s["bound_violations"].get<long long>() : -1;
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin, rmax = 0;
  for (const auto& [id, rows] : d.by_uav)
    for (const LogRow& r : rows) {
      vmin = std::min(vmin, r.cmd_speed_mps);
      vmax = std::max(vmax, r.cmd_speed_mps);
      rmax = std::max(rmax, std::abs(r.cmd_roll_rad));
    }
  const bool pass = violations == 0;
  os << "- " << verdict(pass) << " Inputs within bounds (paper: " << fmt("%g", d.bounds.speed_min_mps)
     << " ≤ v^c ≤ " << fmt("%g", d.bounds.speed_max_mps) << " m/s, |γ^c| ≤ "
     << fmt("%g", d.bounds.roll_max_rad * 180 / M_PI) << "°, rate limits): "
     << (violations >= 0 ? std::to_string(violations) : "-")
     << " rows out of bounds; commanded speed " << fmt("%.1f", vmin) << "-" << fmt("%.1f", vmax)
     << " m/s, largest |roll| " << fmt("%.2f", rmax * 180 / M_PI) << "°.\n";
}

void obstaclesAvoided(std::ostringstream& os, const RunData& d, const json& s, const json& uavs) {
  const long long inc =
      isNum(s, "obstacle_incursions") ? s["obstacle_incursions"].get<long long>() : -1;
  std::vector<std::string> goers;
  for (const json& u : uavs)
    if (isNum(u, "obstacle_active_steps") && u["obstacle_active_steps"].get<int>() > 0)
      goers.push_back("UAV " + u["id"].dump() + " " +
                      fmt("%.1f", u["obstacle_active_steps"].get<int>() * d.dt_s) + " s");
  os << "- " << verdict(inc == 0) << " Obstacles avoided (paper: UAV 4 goes around obstacles "
     << "while forming up): " << (inc >= 0 ? std::to_string(inc) : "-")
     << " rows whose flown segment may enter an obstacle, min clearance (continuous time) " << num(s, "min_obstacle_clearance_m")
     << " m; in obstacle mode: " << (goers.empty() ? "none" : "") ;
  for (std::size_t i = 0; i < goers.size(); ++i) os << (i ? ", " : "") << goers[i];
  os << ".\n";
}

}  // namespace

void verdicts(std::ostringstream& os, const RunData& d, const PlotOptions& o) {
  const json& s = d.summary;
  const json& uavs = uavsOf(s);
  convergence(os, d, uavs, o.convergence_deadline_s);
  noCollision(os, d, s);
  inputsWithinBounds(os, d, s);
  if (!d.obstacles.empty() || (isNum(s, "obstacle_count") && s["obstacle_count"].get<int>() > 0))
    obstaclesAvoided(os, d, s, uavs);
  turnVerdicts(os, d, o);
}

}  // namespace skein::plots::report
