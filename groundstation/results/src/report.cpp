// DIR/report.md: the run's facts, its verdict against the paper's claims, its figures.
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "report_parts.hpp"

namespace fs = std::filesystem;

namespace skein::plots {

namespace report {

bool isNum(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number();
}

std::string num(const json& j, const char* key, const char* f) {
  return isNum(j, key) ? fmt(f, j[key].get<double>()) : "-";
}

std::string integer(const json& j, const char* key) {
  return isNum(j, key) ? std::to_string(j[key].get<long long>()) : "-";
}

std::string str(const json& j, const char* key, const std::string& none) {
  if (j.is_object() && j.contains(key) && j[key].is_string()) return j[key].get<std::string>();
  return none;
}

const json& uavsOf(const json& summary) {
  static const json kEmpty = json::array();
  return summary.contains("uavs") && summary["uavs"].is_array() ? summary["uavs"] : kEmpty;
}

std::string verdict(bool pass) { return pass ? "**PASS**" : "**FAIL**"; }

}  // namespace report

namespace {

using namespace report;

// After the scenario's obstacle count, when maps replaced it (--obstacles-at): every map, its
// count and the steps it was in force.
std::string obstacleMapsText(const json& s) {
  const json& maps = s.contains("obstacle_maps") ? s["obstacle_maps"] : json();
  if (!maps.is_array() || maps.size() < 2) return "";
  std::string text = " (the scenario's map); maps in force:";
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const json& m = maps[i];
    const bool flew = isNum(m, "from_step") && isNum(m, "to_step") && m["to_step"] > m["from_step"];
    text += std::string(i ? ";" : "") +
            (flew ? " steps " + integer(m, "from_step") + "-" + std::to_string(m["to_step"].get<long long>() - 1)
                  : " replaced at step " + integer(m, "from_step")) +
            ": " + integer(m, "obstacle_count") + " (" + str(m, "source") + ")";
  }
  return text;
}

// After the obstacle count: every moving obstacle, named as in the figures (O1, O2, ...).
std::string movingObstaclesText(const RunData& d) {
  std::string text;
  for (std::size_t i = 0; i < d.obstacles.size(); ++i) {
    const std::string motion = obstacleMotionText(d.obstacles[i]);
    if (!motion.empty())
      text += (text.empty() ? "; " : ", ") + ("O" + std::to_string(i + 1)) + " " + motion;
  }
  return text.empty() ? text : text + " (its centre at t = 0 plus velocity × t)";
}

// skein-ground --resume: every ground station lost mid-run and where its successor took up.
std::string groundOutagesRow(const json& s) {
  const json& outages = s.contains("ground_outages") ? s["ground_outages"] : json();
  if (!outages.is_array() || outages.empty()) return "";
  std::string text = "| ground station lost |";
  for (std::size_t i = 0; i < outages.size(); ++i) {
    const json& o = outages[i];
    text += std::string(i ? ";" : "") + " before step " + integer(o, "from_step") + ", resumed at step " +
            integer(o, "resumed_at_step") + " after " + num(o, "wall_s", "%.1f") + " s";
    // Realtime: what the agents flew meanwhile, read back from their telemetry history or lost.
    if (isNum(o, "rows_recovered") && o["rows_recovered"].get<long long>() > 0)
      text += ", " + integer(o, "rows_recovered") + " rows read back from the agents' history";
    if (isNum(o, "rows_lost") && o["rows_lost"].get<long long>() > 0) {
      text += ", " + integer(o, "rows_lost") + " rows lost (";
      const json& lost = o.contains("steps_lost") && o["steps_lost"].is_array() ? o["steps_lost"] : json::array();
      for (std::size_t g = 0; g < lost.size(); ++g)
        text += std::string(g ? ", " : "") + "UAV " + integer(lost[g], "id") + " steps " +
                integer(lost[g], "from_step") + "-" + integer(lost[g], "to_step");
      text += ")";
    }
  }
  return text + " (skein-ground --resume; the wall time is the last ground station's) |\n";
}

// The disturbance the simulated vehicles flew in (summary.json's `disturbance`), for people.
std::string disturbanceText(const json& s) {
  if (!s.contains("disturbance") || !s["disturbance"].is_object()) return "-";
  const json& d = s["disturbance"];
  std::string out;
  const auto add = [&](const std::string& part) { out += (out.empty() ? "" : "; ") + part; };
  if (num(d, "wind_mps", "%g") != "0")
    add("wind " + num(d, "wind_mps", "%g") + " m/s from " + num(d, "wind_from_deg", "%g") + "°");
  if (str(d, "turbulence", "none") != "none") add(str(d, "turbulence") + " turbulence (Dryden)");
  if (num(d, "position_noise_m", "%g") != "0" || num(d, "heading_noise_deg", "%g") != "0" ||
      num(d, "speed_noise_mps", "%g") != "0")
    add("measurement noise σ " + num(d, "position_noise_m", "%g") + " m, " +
        num(d, "heading_noise_deg", "%g") + "°, " + num(d, "speed_noise_mps", "%g") + " m/s");
  if (num(d, "tau_v_s", "%g") != "0" || num(d, "tau_gamma_s", "%g") != "0")
    add("plant lags τ_v " + num(d, "tau_v_s", "%g") + " s, τ_γ " + num(d, "tau_gamma_s", "%g") +
        " s (0: the model's)");
  return out.empty() ? "none (the model's perfect plant)" : out;
}

// The table of what was run.
void runTable(std::ostringstream& os, const RunData& d, const json& s) {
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
     << "| disturbance | " << disturbanceText(s) << " |\n"
     << (s.contains("dds") && s["dds"].is_object() && s["dds"].contains("plan_exchange")
             ? "| plan exchange | " + str(s["dds"], "plan_exchange") + " |\n"
             : std::string())
     << "| steps | " << integer(s, "steps") << " × " << num(s, "dt_s", "%g") << " s = "
     << (isNum(s, "steps") ? fmt("%g", s["steps"].get<double>() * d.dt_s) : std::string("-"))
     << " s |\n"
     << "| UAVs | " << d.ids.size() << " |\n"
     << "| obstacles | " << integer(s, "obstacle_count") << obstacleMapsText(s)
     << movingObstaclesText(d) << " |\n"
     << "| formation tolerance | " << fmt("%g", d.formation_tolerance_m) << " m |\n"
     << "| wall time | " << num(s, "wall_s", "%.2f") << " s |\n"
     << groundOutagesRow(s) << "\n";
}

void perUavTable(std::ostringstream& os, const json& s) {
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
}

void safety(std::ostringstream& os, const RunData& d, const json& s) {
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
     << "- Obstacle incursions: " << integer(s, "obstacle_incursions") << " rows"
     << (obstacleMapsText(s).empty() ? "" : " (each row against the map in force at its step)") << "\n"
     << "- Bound violations: " << integer(s, "bound_violations") << " rows\n";
  // The figures above are of the flown path between the samples (a lower bound, summary.json);
  // those of the samples alone follow, named as such.
  if (s.contains("min_separation_sampled_m") || s.contains("collisions_sampled"))
    os << "- Separation, collisions, clearance and incursions above are in continuous time (the "
          "flown path between the samples, a proven lower bound); at the samples of log.csv only: "
       << num(s, "min_separation_sampled_m", "%.2f") << " m, " << integer(s, "collisions_sampled")
       << " steps, " << num(s, "min_obstacle_clearance_sampled_m", "%.2f") << " m, "
       << integer(s, "obstacle_incursions_sampled") << " rows\n";
  os << "\n";
}

// UAVs lost and taken up again by a restarted agent (a distributed run's "outages").
void outagesSection(std::ostringstream& os, const json& s) {
  if (!s.contains("outages") || !s["outages"].is_array() || s["outages"].empty()) return;
  os << "## Outages\n\n";
  for (const json& o : s["outages"]) {
    os << "- UAV " << integer(o, "id") << ": lost at step " << integer(o, "lost_at_step") << " (" << str(o, "cause")
       << "), ";
    if (isNum(o, "rejoined_at_step"))
      os << "back at step " << integer(o, "rejoined_at_step") << " after " << num(o, "outage_s", "%.1f") << " s; "
         << integer(o, "steps_missing") << " steps without its row\n";
    else
      os << "never back\n";
  }
  os << "\n";
}

// Realtime: the UAVs whose slots were held while their telemetry lagged (a link fault).
void heldSlotsSection(std::ostringstream& os, const json& s) {
  if (!s.contains("held_slots") || !s["held_slots"].is_array() || s["held_slots"].empty()) return;
  os << "## Held slots\n\n";
  for (const json& h : s["held_slots"]) {
    os << "- UAV " << integer(h, "id") << ": held for its neighbours at steps " << integer(h, "from_step") << " .. "
       << integer(h, "to_step") << ", ";
    if (isNum(h, "back_at_step"))
      os << "heard again at step " << integer(h, "back_at_step") << "\n";
    else
      os << "never heard again\n";
  }
  os << "\n";
}

struct FigureInfo {
  std::string base, title, paper;
};

void figuresSection(std::ostringstream& os, const RunData& d, const FigureResult& figures) {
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
}

// The run's warnings and the figures that failed.
void notesSection(std::ostringstream& os, const RunData& d, const FigureResult& figures) {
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
}

}  // namespace

std::string reportMarkdown(const RunData& d, const PlotOptions& o, const FigureResult& figures) {
  const json& s = d.summary;
  std::ostringstream os;
  os << "# Run report: " << (d.name.empty() ? "(unnamed scenario)" : d.name) << "\n\n";
  runTable(os, d, s);
  os << "## Verdict against the paper\n\n";
  report::verdicts(os, d, o);
  os << "\n";

  perUavTable(os, s);
  safety(os, d, s);
  communicationSection(os, s);
  outagesSection(os, s);
  heldSlotsSection(os, s);
  figuresSection(os, d, figures);
  notesSection(os, d, figures);
  os << "Data and gnuplot scripts of the figures: plots/data/, plots/gnuplot/ (re-run with "
        "`cd plots && gnuplot gnuplot/NAME.gp`).\n";
  return os.str();
}

}  // namespace skein::plots
