// Reading a run folder for the figures and the report: log.csv, summary.json, the scenario.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_map>

#include "plot_internal.hpp"
#include "skein/eval/log_columns.hpp"

namespace fs = std::filesystem;

namespace skein::plots {

double wrapAngle(double a) {
  const double two_pi = 2.0 * M_PI;
  a = std::fmod(a + M_PI, two_pi);
  if (a <= 0) a += two_pi;
  return a - M_PI;
}

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

double toDouble(const std::string& s, const fs::path& file, std::size_t line_no, const char* col) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0')
    throw PlotError(file.string() + ":" + std::to_string(line_no) + ": column " + col +
                    ": not a number: '" + s + "'");
  return v;
}

// log.csv's header: where each column is (the optional ones -1 when absent).
struct LogHeader {
  std::size_t size = 0;
  std::unordered_map<std::string, std::size_t> col;
  long obstacle = -1, avoiding = -1, solve = -1, iterations = -1, fallback = -1;
};

LogHeader readHeader(const fs::path& file, const std::string& line) {
  LogHeader h;
  const std::vector<std::string> header = splitCsv(line);
  h.size = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) h.col[header[i]] = i;
  using C = LogColumn;
  static constexpr LogColumn kRequired[] = {
      C::kStep, C::kTime, C::kId, C::kX, C::kY, C::kHeading, C::kSpeed, C::kRoll, C::kCmdSpeed,
      C::kCmdRoll, C::kXDesired, C::kYDesired, C::kHeadingDesired, C::kDistanceError};
  std::string missing;
  for (const LogColumn c : kRequired)
    if (!h.col.count(columnName(c))) missing += std::string(missing.empty() ? "" : ", ") + columnName(c);
  if (!missing.empty())
    throw PlotError(file.string() + ": header lacks column(s) " + missing);
  auto optional = [&](LogColumn c) -> long {
    const auto it = h.col.find(columnName(c));
    return it == h.col.end() ? -1 : static_cast<long>(it->second);
  };
  h.obstacle = optional(C::kObstacleActive);
  h.avoiding = optional(C::kAvoidingIds);
  h.solve = optional(C::kSolveUs);
  h.iterations = optional(C::kIterations);
  h.fallback = optional(C::kFallback);
  return h;
}

// One row of log.csv (line line_no), with at least the header's cells.
LogRow readRow(const fs::path& file, std::size_t line_no, const LogHeader& h,
               const std::vector<std::string>& cells) {
  using C = LogColumn;
  auto num = [&](LogColumn c) {
    return toDouble(cells[h.col.at(columnName(c))], file, line_no, columnName(c));
  };
  LogRow r;
  r.step = static_cast<std::int64_t>(num(C::kStep));
  r.t_s = num(C::kTime);
  r.id = static_cast<int>(num(C::kId));
  r.x_m = num(C::kX);
  r.y_m = num(C::kY);
  r.heading_rad = num(C::kHeading);
  r.speed_mps = num(C::kSpeed);
  r.roll_rad = num(C::kRoll);
  r.cmd_speed_mps = num(C::kCmdSpeed);
  r.cmd_roll_rad = num(C::kCmdRoll);
  r.x_des_m = num(C::kXDesired);
  r.y_des_m = num(C::kYDesired);
  r.heading_des_rad = num(C::kHeadingDesired);
  r.distance_error_m = num(C::kDistanceError);
  if (h.obstacle >= 0) r.obstacle_active = cells[h.obstacle] == "1";
  if (h.avoiding >= 0) r.avoiding = !cells[h.avoiding].empty();
  if (h.solve >= 0 && !cells[h.solve].empty())
    r.solve_us = toDouble(cells[h.solve], file, line_no, columnName(C::kSolveUs));
  if (h.iterations >= 0 && !cells[h.iterations].empty())
    r.iterations =
        static_cast<int>(toDouble(cells[h.iterations], file, line_no, columnName(C::kIterations)));
  if (h.fallback >= 0) r.fallback = cells[h.fallback] == "1";
  return r;
}

// Every UAV's rows by step, a (step, id) logged twice counting once, the later row winning (as in
// buildSummary); the ids and the end time.
void orderRows(RunData& data) {
  for (auto& [id, rows] : data.by_uav) {
    std::stable_sort(rows.begin(), rows.end(),
                     [](const LogRow& a, const LogRow& b) { return a.step < b.step; });
    std::vector<LogRow> unique;
    for (const LogRow& r : rows) {
      if (!unique.empty() && unique.back().step == r.step)
        unique.back() = r;
      else
        unique.push_back(r);
    }
    rows.swap(unique);
    data.ids.push_back(id);
    data.t_end_s = std::max(data.t_end_s, rows.back().t_s);
  }
}

// Separations of every pair at every step where both are logged.
void pairSeparations(RunData& data) {
  std::map<std::int64_t, std::vector<const LogRow*>> by_step;
  for (const auto& [id, rows] : data.by_uav)
    for (const LogRow& r : rows) by_step[r.step].push_back(&r);
  std::map<std::pair<int, int>, PairSeries> pairs;
  for (const auto& [step, rows] : by_step) {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t j = i + 1; j < rows.size(); ++j) {
        const LogRow* a = rows[i];
        const LogRow* b = rows[j];
        if (a->id > b->id) std::swap(a, b);
        PairSeries& s = pairs[{a->id, b->id}];
        s.a = a->id;
        s.b = b->id;
        s.t_d.emplace_back(a->t_s, std::hypot(a->x_m - b->x_m, a->y_m - b->y_m));
      }
    }
  }
  for (auto& [key, s] : pairs) data.pairs.push_back(std::move(s));
}

void readLog(const fs::path& file, RunData& data) {
  std::ifstream in(file);
  if (!in) throw PlotError("cannot read " + file.string());
  std::string line;
  if (!std::getline(in, line))
    throw PlotError(file.string() + " is empty: expected the log.csv header and rows");
  const LogHeader header = readHeader(file, line);
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = splitCsv(line);
    if (cells.size() < header.size)
      throw PlotError(file.string() + ":" + std::to_string(line_no) + ": " +
                      std::to_string(cells.size()) + " columns, the header has " +
                      std::to_string(header.size));
    const LogRow r = readRow(file, line_no, header, cells);
    data.by_uav[r.id].push_back(r);
  }
  if (data.by_uav.empty()) throw PlotError(file.string() + " has a header but no rows");
  orderRows(data);
  pairSeparations(data);
}

void readSummary(const fs::path& file, RunData& data) {
  std::ifstream in(file);
  if (!in) throw PlotError("cannot read " + file.string());
  try {
    data.summary = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw PlotError(file.string() + ": not valid JSON: " + e.what());
  }
  if (!data.summary.is_object()) throw PlotError(file.string() + ": not a JSON object");
  const auto& s = data.summary;
  if (s.contains("scenario") && s["scenario"].is_string()) data.name = s["scenario"];
  if (s.contains("dt_s") && s["dt_s"].is_number()) data.dt_s = s["dt_s"];
  if (s.contains("formation_tolerance_m") && s["formation_tolerance_m"].is_number())
    data.formation_tolerance_m = s["formation_tolerance_m"];
}

void useScenario(const Scenario& sc, RunData& data) {
  data.have_scenario = true;
  data.obstacles = sc.obstacles;
  data.reference = sc.reference;
  data.group_references = sc.group_references;
  data.turns = sc.reference.turns;
  data.bounds = sc.controller.bounds;
  data.collision_radius_m = sc.controller.inter_uav.collision_radius_m;
  data.protection_radius_m = sc.controller.inter_uav.protection_radius_m;
  data.obstacle_min_clearance_m = sc.controller.obstacle.min_clearance_m;
  if (!data.summary.contains("formation_tolerance_m"))
    data.formation_tolerance_m = sc.formation_tolerance_m;
  if (data.name.empty()) data.name = sc.name;
  for (const UavSpec& u : sc.uavs) {
    if (u.group != 0) {  // the turn's analysis and the labels beside the reference: group 0's
      data.other_group_ids.insert(u.id);
      continue;
    }
    data.formation_right_extent_m = std::max(data.formation_right_extent_m, std::abs(u.offset.right_m));
    data.offsets[u.id] = u.offset;
  }
  data.gravity_mps2 = sc.controller.vehicle.gravity_mps2;
  data.solver_max_time_s = sc.controller.solver.max_time_s;
}

// Where the summary's source_file may be now: as written (absolute, or relative to the current
// folder), then relative to the run folder and each of its parents.
std::vector<fs::path> scenarioCandidates(const fs::path& dir, const std::string& source) {
  std::vector<fs::path> out;
  const fs::path src(source);
  out.push_back(src);
  if (src.is_relative()) {
    std::error_code ec;
    fs::path d = fs::absolute(dir, ec);
    for (int depth = 0; depth < 8 && !d.empty(); ++depth) {
      out.push_back(d / src);
      if (d == d.parent_path()) break;
      d = d.parent_path();
    }
  }
  return out;
}

void loadScenarioFor(RunData& data, const PlotOptions& options) {
  if (options.scenario != nullptr) {
    useScenario(*options.scenario, data);
    data.scenario_path = options.scenario->source_file;
    return;
  }
  std::vector<fs::path> candidates;
  bool explicit_file = false;
  if (options.scenario_file) {
    candidates.push_back(*options.scenario_file);
    explicit_file = true;
  } else if (data.summary.contains("source_file") && data.summary["source_file"].is_string() &&
             !data.summary["source_file"].get<std::string>().empty()) {
    candidates = scenarioCandidates(data.dir, data.summary["source_file"].get<std::string>());
  }
  std::string why;
  for (const fs::path& c : candidates) {
    std::error_code ec;
    if (!fs::is_regular_file(c, ec)) continue;
    try {
      Scenario sc = loadScenario(c.string());
      if (!explicit_file && !data.name.empty() && sc.name != data.name) {
        why = c.string() + " is scenario '" + sc.name + "', not '" + data.name + "'";
        continue;
      }
      useScenario(sc, data);
      data.scenario_path = c.string();
      return;
    } catch (const std::exception& e) {
      why = e.what();
      if (explicit_file) break;
    }
  }
  if (explicit_file && why.empty()) why = options.scenario_file->string() + " does not exist";
  std::string msg = "scenario file ";
  if (candidates.empty())
    msg = "summary.json names no source_file";
  else
    msg += "'" + candidates.front().string() + "' not usable" + (why.empty() ? " (not found)" : ": " + why);
  msg += "; obstacles and the reference path are not drawn, bounds are the paper's defaults "
         "(speed 100-200 m/s, roll +-30 deg, d_M 20 m, d_D 200 m)";
  data.warnings.push_back(msg);
}

bool sameObstacle(const Obstacle& a, const Obstacle& b) {
  return a.x_m == b.x_m && a.y_m == b.y_m && a.radius_m == b.radius_m && a.vx_mps == b.vx_mps &&
         a.vy_mps == b.vy_mps;
}

// The summary's obstacle_maps (buildSummary), when it has them: every obstacle that was in force
// at some step, and when ("t FROM-TO s", spans that follow each other joined).
void useObstacleMaps(RunData& data) {
  using json = nlohmann::json;
  const json& maps = data.summary.contains("obstacle_maps") ? data.summary["obstacle_maps"] : json();
  data.obstacle_span_s.assign(data.obstacles.size(), {0.0, data.t_end_s});
  if (!maps.is_array() || maps.empty()) {
    data.obstacle_in_force.assign(data.obstacles.size(), "");
    return;
  }
  std::vector<Obstacle> all;
  std::vector<std::vector<std::pair<double, double>>> when;  // per obstacle: [t_from, t_to) spans
  double end_s = 0;  // of the last map
  for (const json& m : maps) {
    if (!m.is_object() || !m.value("to_step", json()).is_number() || !m.value("from_step", json()).is_number() ||
        !m.value("obstacles", json()).is_array())
      continue;
    const double from_s = m["from_step"].get<double>() * data.dt_s, to_s = m["to_step"].get<double>() * data.dt_s;
    if (to_s <= from_s) continue;  // replaced before it flew
    end_s = std::max(end_s, to_s);
    for (const json& o : m["obstacles"]) {
      // vx_mps, vy_mps only for a moving obstacle (metrics_clearance.cpp)
      const Obstacle ob{o.value("x_m", 0.0), o.value("y_m", 0.0), o.value("radius_m", 0.0),
                        o.value("vx_mps", 0.0), o.value("vy_mps", 0.0)};
      std::size_t i = 0;
      while (i < all.size() && !sameObstacle(all[i], ob)) ++i;
      if (i == all.size()) {
        all.push_back(ob);
        when.emplace_back();
      }
      if (!when[i].empty() && when[i].back().second == from_s)
        when[i].back().second = to_s;
      else
        when[i].emplace_back(from_s, to_s);
    }
  }
  if (end_s == 0) return;
  data.obstacles = all;
  data.obstacle_in_force.clear();
  data.obstacle_span_s.clear();
  for (const auto& w : when) {
    data.obstacle_span_s.emplace_back(w.front().first, w.back().second);
    const bool throughout = w.size() == 1 && w[0].first == 0 && w[0].second == end_s;
    std::string text;
    for (const auto& [from, to] : w)
      text += (text.empty() ? "t " : ", ") + fmt("%g", from) + "-" + fmt("%g", to) + " s";
    data.obstacle_in_force.push_back(throughout ? "" : text);
  }
}

}  // namespace

RunData loadRunData(const fs::path& dir, const PlotOptions& options) {
  RunData data;
  data.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw PlotError("run folder " + dir.string() + " does not exist");
  const fs::path log = dir / "log.csv";
  const fs::path summary = dir / "summary.json";
  if (!fs::is_regular_file(log, ec))
    throw PlotError("no run log in " + dir.string() + ": " + log.string() +
                    " is missing (is this a skein-sim / skein-ground --out folder?)");
  if (!fs::is_regular_file(summary, ec))
    throw PlotError("no run summary in " + dir.string() + ": " + summary.string() + " is missing");
  readSummary(summary, data);
  readLog(log, data);
  loadScenarioFor(data, options);
  useObstacleMaps(data);

  if (options.uav_id) {
    if (!data.by_uav.count(*options.uav_id)) {
      std::string have;
      for (int id : data.ids) have += (have.empty() ? "" : ", ") + std::to_string(id);
      throw PlotError(log.string() + " has no rows of UAV " + std::to_string(*options.uav_id) +
                      " (UAVs: " + have + ")");
    }
    data.uav_id = *options.uav_id;
  } else if (data.by_uav.count(4)) {
    data.uav_id = 4;
  } else {
    data.uav_id = data.ids.back();
  }
  if (data.dt_s <= 0) data.dt_s = 0.5;
  return data;
}

}  // namespace skein::plots
