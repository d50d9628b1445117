// DIR/report.md: the run's facts, its verdict against the paper's claims, its figures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "plot_internal.hpp"

namespace fs = std::filesystem;

namespace skein::plots {

namespace {

using nlohmann::json;

bool isNum(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number();
}

std::string num(const json& j, const char* key, const char* f = "%.1f") {
  return isNum(j, key) ? fmt(f, j[key].get<double>()) : "-";
}

std::string integer(const json& j, const char* key) {
  return isNum(j, key) ? std::to_string(j[key].get<long long>()) : "-";
}

std::string str(const json& j, const char* key, const std::string& none = "-") {
  if (j.is_object() && j.contains(key) && j[key].is_string()) return j[key].get<std::string>();
  return none;
}

const json& uavsOf(const json& summary) {
  static const json kEmpty = json::array();
  return summary.contains("uavs") && summary["uavs"].is_array() ? summary["uavs"] : kEmpty;
}

std::string verdict(bool pass) { return pass ? "**PASS**" : "**FAIL**"; }

// The turn whose roll the paper's sharp-turn claims are about: the largest |w_r|.
const TurnSegment* sharpestTurn(const RunData& d) {
  const TurnSegment* best = nullptr;
  for (const TurnSegment& s : d.turns)
    if (s.rate_radps != 0 && (!best || std::abs(s.rate_radps) > std::abs(best->rate_radps)))
      best = &s;
  return best;
}

bool rollAtBound(const LogRow& r, const InputBounds& b) {
  return std::abs(r.cmd_roll_rad) >= b.roll_max_rad - 0.05 * M_PI / 180.0;
}

// One UAV's commanded roll in the turn.
struct TurnRoll {
  double peak_deg = 0;  // largest |commanded roll|
  int saturated_rows = 0;
  double first_sat_t = 0;
};

struct TurnStats {
  std::map<int, TurnRoll> roll;  // every UAV of the log
  std::vector<int> saturating_ids;
  double max_error = 0, max_error_t = 0;
  int max_error_id = 0;
  double error_before = 0;  // worst error of any UAV in the 10 s before the turn
};

TurnStats turnStats(const RunData& d, double from, double to) {
  TurnStats s;
  for (const auto& [id, rows] : d.by_uav) {
    TurnRoll& roll = s.roll[id];
    for (const LogRow& r : rows) {
      if (r.t_s > from && r.t_s <= to) {
        roll.peak_deg = std::max(roll.peak_deg, std::abs(r.cmd_roll_rad) * 180 / M_PI);
        if (rollAtBound(r, d.bounds)) {
          if (roll.saturated_rows == 0) roll.first_sat_t = r.t_s;
          ++roll.saturated_rows;
        }
      }
      // Errors: the turn and the 25 s after it, where the paper's errors peak and recover.
      if (r.t_s > from && r.t_s <= to + 25 && r.distance_error_m > s.max_error) {
        s.max_error = r.distance_error_m;
        s.max_error_t = r.t_s;
        s.max_error_id = id;
      }
      if (r.t_s > from - 10 && r.t_s <= from) s.error_before = std::max(s.error_before, r.distance_error_m);
    }
    if (roll.saturated_rows > 0) s.saturating_ids.push_back(id);
  }
  return s;
}

std::string idList(const std::vector<int>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? ", " : "") + std::to_string(ids[i]);
  return out;
}

std::string deg(double rad) { return fmt("%.1f", rad * 180 / M_PI) + "°"; }

// The UAVs `ids`, each with its time at the roll bound in the turn:
// "1 (8.0 s, first at t = 100.5 s), 2 (...)", or "none".
std::string saturatingList(const TurnStats& ts, const std::vector<int>& ids, double dt_s) {
  std::string out;
  for (int id : ids) {
    const TurnRoll& r = ts.roll.at(id);
    out += (out.empty() ? "" : ", ") + std::to_string(id) + " (" +
           fmt("%.1f", r.saturated_rows * dt_s) + " s, first at t = " +
           fmt("%.1f", r.first_sat_t) + " s)";
  }
  return out.empty() ? "none" : out;
}

// The paper's sharp-turn figure (Fig. 9) is of UAV 4: its claim is judged on UAV 4, or on the
// figure's UAV when the run has no UAV 4.
constexpr int kPaperTurnUav = 4;

// The reference point in a steady turn at w, heading 0 (so that a heading is one off psi_r).
ReferencePoint steadyTurn(const RunData& d, double w) {
  ReferencePoint ref;
  ref.speed_mps = d.reference ? d.reference->speed_mps : 0;
  ref.turn_rate_radps = w;
  return ref;
}

// How slot `id` moves while the reference turns steadily at w (slotMotion, reference.hpp): its
// speed |(v_r - w x) f + w y r|, its coordinated-turn roll atan(v w / g), and its heading off
// psi_r, the step its heading takes when the turn starts. Unset without the scenario's offsets.
std::optional<SlotMotion> slotInTurn(const RunData& d, int id, double w) {
  const auto it = d.offsets.find(id);
  if (!d.reference || it == d.offsets.end()) return std::nullopt;
  return slotMotion(steadyTurn(d, w), it->second, d.gravity_mps2);
}

// "500 m left of and 288 m behind the reference point".
std::string offsetWords(const FormationOffset& o) {
  std::vector<std::string> parts;
  if (o.right_m != 0)
    parts.push_back(fmt("%g", std::abs(o.right_m)) + " m " + (o.right_m > 0 ? "right" : "left") +
                    " of");
  if (o.forward_m != 0)
    parts.push_back(fmt("%g", std::abs(o.forward_m)) + " m " +
                    (o.forward_m > 0 ? "ahead of" : "behind"));
  if (parts.empty()) return "on the reference point";
  return join(parts, " and ") + " the reference point";
}

// The step of a slot's heading when the turn starts (off psi_r): "3.7° out of the turn".
std::string headingStepWords(const SlotMotion& m, double w) {
  const double step = m.heading_rad;
  if (step == 0) return "0°";
  return deg(std::abs(step)) + (step * w > 0 ? " into the turn" : " out of the turn");
}

// "on the inside of this left turn" (x^dr on the side the turn goes).
std::string sideWords(const FormationOffset& o, double w) {
  const std::string turn = std::string(w < 0 ? "left" : "right") + " turn";
  if (o.right_m == 0) return "on the reference point's track in this " + turn;
  return std::string(w * o.right_m > 0 ? "on the inside" : "on the outside") + " of this " + turn;
}

// Why the paper's UAV does not saturate, from the turn's geometry (every number from the run's
// scenario): the roll its slot needs in the steady turn, the most any slot needs, the speed above
// which a slot would need the bound, the heading step of each slot when the turn starts (slots
// ahead of the reference point step into the turn), and the mirrored turn.
std::string notReproducedWhy(const RunData& d, const TurnStats& ts, int id, double w) {
  const std::optional<SlotMotion> slot = slotInTurn(d, id, w);
  const std::string uav = "UAV " + std::to_string(id);
  if (!slot) return uav + "'s slot is not in the scenario: the roll it needs cannot be computed.";
  const FormationOffset& o = d.offsets.at(id);
  const double bound = d.bounds.roll_max_rad;
  const std::string bound_deg = fmt("%g", bound * 180 / M_PI) + "°";
  std::ostringstream os;
  os << uav << "'s slot (" << offsetWords(o) << ") is " << sideWords(o, w)
     << ": it flies at |(v_r − w_r·x)f + w_r·y·r| = " << fmt("%.1f", slot->speed_mps)
     << " m/s and needs atan(v·w_r / g) = " << deg(std::abs(slot->roll_rad))
     << " of roll in the steady turn";
  if (std::abs(slot->roll_rad) >= bound) {
    os << ", at or beyond the " << bound_deg << " bound, yet its command peaks at "
       << fmt("%.1f", ts.roll.at(id).peak_deg) << "°.";
    return os.str();
  }
  const SlotMotion at_ref = slotMotion(steadyTurn(d, w), FormationOffset{}, d.gravity_mps2);
  double most = 0;
  int most_id = 0;
  for (const auto& [other, offset] : d.offsets) {
    const double r = std::abs(slotInTurn(d, other, w)->roll_rad);
    if (r > most) most = r, most_id = other;
  }
  os << ", below the " << bound_deg << " bound (the reference point needs "
     << deg(std::abs(at_ref.roll_rad)) << "; the most any slot needs is " << deg(most) << ", UAV "
     << most_id << "'s; a slot needs the bound only above g·tan " << bound_deg << " / |w_r| = "
     << fmt("%.1f", d.gravity_mps2 * std::tan(bound) / std::abs(w)) << " m/s).";
  if (most < bound && !ts.saturating_ids.empty()) {
    // Every slot's steady turn is within the bound: who saturates does so in a transient.
    std::vector<std::string> steps;
    std::vector<int> shown = ts.saturating_ids;
    if (std::find(shown.begin(), shown.end(), id) == shown.end()) shown.push_back(id);
    for (int other : shown)
      if (const std::optional<SlotMotion> m = slotInTurn(d, other, w))
        steps.push_back("UAV " + std::to_string(other) + " " + headingStepWords(*m, w));
    os << " Where UAVs reach the bound it is a transient: when the turn starts, a slot's heading "
          "steps by atan(w_r·y / (v_r − w_r·x)), into the turn for slots ahead of the reference "
          "point, out of it for slots behind (" << join(steps, ", ") << ").";
  }
  if (o.right_m != 0) {
    const SlotMotion mirrored = *slotInTurn(d, id, -w);
    os << " In the mirrored turn (w_r = " << fmt("%+g", -w) << " rad/s) " << uav
       << "'s slot would be " << (w * o.right_m > 0 ? "on the outside" : "on the inside")
       << " and need " << deg(std::abs(mirrored.roll_rad))
       << (std::abs(mirrored.roll_rad) < bound ? ", still below the bound" : ", the bound")
       << ".";
  }
  if (id == kPaperTurnUav && most < bound && std::abs(slotInTurn(d, id, -w)->roll_rad) < bound)
    os << " The saturation of UAV 4 in the paper's Fig. 9 does not follow from the geometry of "
          "this turn, on either side (the paper gives no weights).";
  return os.str();
}

void verdicts(std::ostringstream& os, const RunData& d, const PlotOptions& o) {
  const json& s = d.summary;
  const json& uavs = uavsOf(s);
  const double deadline = o.convergence_deadline_s;

  // 1. Convergence.
  {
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

  // 2. No collision.
  {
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

  // 3. Inputs within bounds.
  {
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

  // 4. Obstacles.
  if (!d.obstacles.empty() || (isNum(s, "obstacle_count") && s["obstacle_count"].get<int>() > 0)) {
    const long long inc =
        isNum(s, "obstacle_incursions") ? s["obstacle_incursions"].get<long long>() : -1;
    std::vector<std::string> goers;
    for (const json& u : uavs)
      if (isNum(u, "obstacle_active_steps") && u["obstacle_active_steps"].get<int>() > 0)
        goers.push_back("UAV " + u["id"].dump() + " " +
                        fmt("%.1f", u["obstacle_active_steps"].get<int>() * d.dt_s) + " s");
    os << "- " << verdict(inc == 0) << " Obstacles avoided (paper: UAV 4 goes around obstacles "
       << "while forming up): " << (inc >= 0 ? std::to_string(inc) : "-")
       << " rows inside an obstacle, min clearance " << num(s, "min_obstacle_clearance_m")
       << " m; in obstacle mode: " << (goers.empty() ? "none" : "") ;
    for (std::size_t i = 0; i < goers.size(); ++i) os << (i ? ", " : "") << goers[i];
    os << ".\n";
  }

  // 5. Sharp turn.
  const bool sharp = o.expect_roll_saturation || d.name.find("sharp") != std::string::npos;
  const TurnSegment* turn = sharpestTurn(d);
  if (sharp && !turn) {
    const std::string why = d.have_scenario ? "the scenario has no turn"
                                            : "the turn schedule is unknown (scenario file not "
                                              "available, see the notes)";
    os << "- **N/A** Roll saturates in the sharp turn: cannot be checked, " << why << ".\n"
       << "- **N/A** Errors grow in the sharp turn, then recover: cannot be checked, " << why
       << ".\n";
  } else if (turn) {
    double from = 0, to = d.t_end_s;
    std::string window;
    {
      from = turn->from_s;
      to = turn->to_s;
      window = "the turn (" + fmt("%g", from) + ", " + fmt("%g", to) + "] s, w_r = " +
               fmt("%g", turn->rate_radps) + " rad/s";
    }
    const TurnStats ts = turnStats(d, from, to);
    const std::string bound = "±" + fmt("%g", d.bounds.roll_max_rad * 180 / M_PI) + "°";
    if (sharp) {
      // The paper's claim: the roll of UAV 4 (Fig. 9) saturates. It is judged on that UAV; which
      // others saturate depends on where their slots sit in the turn, and is listed.
      const int judged = d.by_uav.count(kPaperTurnUav) ? kPaperTurnUav : d.uav_id;
      const std::string uav = "UAV " + std::to_string(judged);
      const TurnRoll& roll = ts.roll.at(judged);
      std::vector<int> others;
      for (int other : ts.saturating_ids)
        if (other != judged) others.push_back(other);
      const bool pass = roll.saturated_rows > 0;
      os << "- " << verdict(pass)
         << " Roll saturates in the sharp turn (paper: the roll of UAV 4 reaches its bound, "
            "Fig. 9): "
         << (pass ? "" : "not reproduced for " + uav + ": ")
         << (judged == kPaperTurnUav ? "" : "the run has no UAV 4, judged on " + uav +
                                            ", the inputs figure's; ")
         << "in " << window << ", " << uav;
      if (pass)
        os << "'s commanded roll is at " << bound << " for " << roll.saturated_rows << " steps ("
           << fmt("%.1f", roll.saturated_rows * d.dt_s) << " s, first at t = "
           << fmt("%.1f", roll.first_sat_t) << " s)";
      else
        os << "'s largest |γ^c| is " << fmt("%.1f", roll.peak_deg) << "°, below the " << bound
           << " bound";
      os << "; other UAVs at the bound: " << saturatingList(ts, others, d.dt_s) << ".";
      if (!pass) {
        os << " Why: " << notReproducedWhy(d, ts, judged, turn->rate_radps);
      } else if (const auto slot = slotInTurn(d, judged, turn->rate_radps);
                 slot && std::abs(slot->roll_rad) < d.bounds.roll_max_rad) {
        os << " " << uav << "'s slot (" << offsetWords(d.offsets.at(judged)) << ", "
           << sideWords(d.offsets.at(judged), turn->rate_radps) << ") needs "
           << deg(std::abs(slot->roll_rad))
           << " in the steady turn, below the bound: its saturation is a transient (its slot's "
              "heading steps by "
           << headingStepWords(*slot, turn->rate_radps)
           << " when the turn starts, by as much the other way when it ends).";
      }
      os << "\n";
      double worst_final = 0;
      for (const auto& [id, rows] : d.by_uav)
        worst_final = std::max(worst_final, rows.back().distance_error_m);
      const bool grow = ts.max_error > d.formation_tolerance_m;
      const bool recover = worst_final < d.formation_tolerance_m;
      os << "- " << verdict(grow && recover)
         << " Errors grow in the sharp turn, then recover (paper: the formation cannot be held "
         << "through it): largest distance error " << fmt("%.1f", ts.max_error) << " m (UAV "
         << ts.max_error_id << " at t = " << fmt("%.1f", ts.max_error_t) << " s) in "
         << "the turn and the 25 s after it, against "
         << fmt("%.1f", ts.error_before) << " m just before; worst final error " << fmt("%.2f", worst_final) << " m (tolerance "
         << fmt("%g", d.formation_tolerance_m) << " m).\n";
    } else {
      const TurnRoll& roll = ts.roll.at(d.uav_id);
      os << "- Note: in " << window << ", UAV " << d.uav_id << "'s largest |γ^c| is "
         << fmt("%.1f", roll.peak_deg) << "° (at " << bound << " for " << roll.saturated_rows
         << " steps; UAVs at the bound: "
         << (ts.saturating_ids.empty() ? "none" : idList(ts.saturating_ids))
         << "); largest distance error in it and the 25 s after " << fmt("%.1f", ts.max_error)
         << " m (UAV " << ts.max_error_id << " at t = " << fmt("%.1f", ts.max_error_t) << " s).\n";
    }
  }
}

struct FigureInfo {
  std::string base, title, paper;
};

}  // namespace

std::string reportMarkdown(const RunData& d, const PlotOptions& o, const FigureResult& figures) {
  const json& s = d.summary;
  std::ostringstream os;
  os << "# Run report: " << (d.name.empty() ? "(unnamed scenario)" : d.name) << "\n\n";

  os << "| | |\n|---|---|\n"
     << "| scenario | " << (d.name.empty() ? "-" : d.name) << " |\n"
     << "| source file | " << str(s, "source_file");
  if (!d.scenario_path.empty() && d.scenario_path != str(s, "source_file"))
    os << " (read from " << d.scenario_path << ")";
  if (!d.have_scenario) os << " (not found: see notes)";
  os << " |\n"
     << "| mode | " << str(s, "mode") << " |\n"
     << "| clock | " << str(s, "clock") << " |\n"
     << "| QoS profile | " << str(s, "qos_profile", "none") << " |\n"
     << (s.contains("dds") && s["dds"].is_object() && s["dds"].contains("plan_exchange")
             ? "| plan exchange | " + str(s["dds"], "plan_exchange") + " |\n"
             : std::string())
     << "| steps | " << integer(s, "steps") << " × " << num(s, "dt_s", "%g") << " s = "
     << (isNum(s, "steps") ? fmt("%g", s["steps"].get<double>() * d.dt_s) : std::string("-"))
     << " s |\n"
     << "| UAVs | " << d.ids.size() << " |\n"
     << "| obstacles | " << integer(s, "obstacle_count") << " |\n"
     << "| formation tolerance | " << fmt("%g", d.formation_tolerance_m) << " m |\n"
     << "| wall time | " << num(s, "wall_s", "%.2f") << " s |\n\n";

  os << "## Verdict against the paper\n\n";
  verdicts(os, d, o);
  os << "\n";

  os << "## Per UAV\n\n"
     << "| UAV | formed at [s] | final error [m] | worst error after formation [m] | "
        "max abs roll cmd [deg] | obstacle-mode steps | avoidance steps | solve p50 [µs] | "
        "solve p99 [µs] | solver failures |\n"
     << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const json& u : uavsOf(s)) {
    const json su = u.contains("solve_us") ? u["solve_us"] : json::object();
    os << "| " << integer(u, "id") << " | "
       << (isNum(u, "formation_time_s") ? num(u, "formation_time_s") : std::string("never"))
       << " | " << num(u, "final_distance_error_m", "%.2f") << " | "
       << num(u, "max_distance_error_after_formation_m", "%.2f") << " | "
       << num(u, "max_abs_cmd_roll_deg", "%.2f") << " | " << integer(u, "obstacle_active_steps")
       << " | " << integer(u, "avoidance_steps") << " | " << num(su, "p50", "%.0f") << " | "
       << num(su, "p99", "%.0f") << " | " << integer(u, "solver_failures") << " |\n";
  }
  os << "\n";

  os << "## Safety\n\n";
  os << "- Min separation: ";
  if (isNum(s, "min_separation_m")) {
    os << num(s, "min_separation_m", "%.2f") << " m";
    const json& pair = s["min_separation_pair"];
    if (pair.is_array() && pair.size() == 2)
      os << ", UAV " << pair[0].dump() << " - UAV " << pair[1].dump();
    os << ", at t = " << num(s, "min_separation_t_s") << " s (collision below "
       << fmt("%g", 2 * d.collision_radius_m) << " m, protection zone "
       << fmt("%g", 2 * d.protection_radius_m) << " m)\n";
  } else {
    os << "-\n";
  }
  os << "- Min obstacle clearance: " << num(s, "min_obstacle_clearance_m", "%.2f")
     << (isNum(s, "min_obstacle_clearance_m") ? " m" : "") << " (l_M = "
     << fmt("%g", d.obstacle_min_clearance_m) << " m)\n"
     << "- Collisions: " << integer(s, "collisions") << " steps\n"
     << "- Obstacle incursions: " << integer(s, "obstacle_incursions") << " rows\n"
     << "- Bound violations: " << integer(s, "bound_violations") << " rows\n\n";

  os << "## Figures\n\n";
  const std::vector<std::string> names = figureNames(d.uav_id);
  const std::string uav = "UAV " + std::to_string(d.uav_id);
  const std::vector<FigureInfo> info = {
      {names[0], "Trajectories", "Fig. 4 / 8"},
      {names[1], uav + ": commanded vs actual speed and roll, tracking errors", "Fig. 5 / 9"},
      {names[2], "Distance error of every UAV", "Fig. 6 / 10"},
      {names[3], "Distance between every pair", "Fig. 7 / 11"},
      {names[4], "NMPC solve times and iterations", "-"}};
  for (const FigureInfo& f : info) {
    const fs::path png = d.dir / "plots" / (f.base + ".png");
    const bool made = std::find(figures.pngs.begin(), figures.pngs.end(), png) != figures.pngs.end();
    os << "### " << f.title << " (paper: " << f.paper << ")\n\n";
    if (made)
      os << "![" << f.title << "](plots/" << f.base << ".png)\n\n"
         << "[PNG](plots/" << f.base << ".png) · [SVG](plots/" << f.base << ".svg)\n\n";
    else
      os << "Not drawn: see the notes below.\n\n";
  }

  std::vector<std::string> notes = d.warnings;
  for (const std::string& f : figures.failures) notes.push_back("figure " + f);
  if (!notes.empty()) {
    os << "## Notes\n\n";
    for (const std::string& n : notes) {
      // Multi-line gnuplot errors go into a code block.
      const auto nl = n.find('\n');
      if (nl == std::string::npos) {
        os << "- " << n << "\n";
      } else {
        os << "- " << n.substr(0, nl) << "\n\n```\n" << n.substr(nl + 1) << "\n```\n";
      }
    }
    os << "\n";
  }
  os << "Data and gnuplot scripts of the figures: plots/data/, plots/gnuplot/ (re-run with "
        "`cd plots && gnuplot gnuplot/NAME.gp`).\n";
  return os.str();
}

}  // namespace skein::plots
