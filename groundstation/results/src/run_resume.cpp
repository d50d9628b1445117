#include "skein/results/run_resume.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "skein/eval/log_columns.hpp"
#include "skein/eval/metrics.hpp"
#include "skein/controller/nmpc.hpp"
#include "skein/results/run_output.hpp"

namespace skein {

namespace fs = std::filesystem;

nlohmann::json readResumableStatus(const fs::path& dir) {
  const fs::path file = dir / "run_status.json";
  if (!fs::exists(file)) throw ResumeError(file.string() + ": missing: not a run's --out folder");
  const nlohmann::json status = readJsonFile(file);
  if (!status.is_object()) throw ResumeError(file.string() + ": not a JSON object");
  const std::string state = status.value("state", std::string());
  if (state == "completed") throw ResumeError(file.string() + ": the run is complete: nothing to resume");
  if (state == "failed")
    throw ResumeError(file.string() + ": the run ended (" + status.value("reason", std::string("failed")) +
                      "): its agents were stopped");
  if (state != "starting" && state != "running")
    throw ResumeError(file.string() + ": state '" + state + "': expected 'starting' or 'running'");
  if (!status.contains("resume") || !status["resume"].is_object() || !status.contains("run_id") ||
      !status["run_id"].is_string())
    throw ResumeError(file.string() + ": no \"resume\" settings or \"run_id\": not written by skein-ground");
  return status;
}

namespace {

struct Cells {
  const fs::path& file;
  std::size_t line_no;
  std::vector<std::string> cells;

  ResumeError error(LogColumn c, const std::string& why) const {
    return ResumeError(file.string() + ":" + std::to_string(line_no) + ": column " + columnName(c) + ": " + why);
  }
  const std::string& text(LogColumn c) const { return cells[static_cast<std::size_t>(c)]; }
  double number(LogColumn c) const {
    const std::string& s = text(c);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(v)) throw error(c, "not a finite number: '" + s + "'");
    return v;
  }
  int integer(LogColumn c) const {
    const double v = number(c);
    if (v != std::floor(v) || std::abs(v) > 2e9) throw error(c, "not an integer: '" + text(c) + "'");
    return static_cast<int>(v);
  }
  bool flag(LogColumn c) const {
    if (text(c) != "0" && text(c) != "1") throw error(c, "not 0 or 1: '" + text(c) + "'");
    return text(c) == "1";
  }
  std::vector<int> list(LogColumn c) const {
    std::vector<int> out;
    std::stringstream ss(text(c));
    std::string item;
    while (std::getline(ss, item, ';')) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0') throw error(c, "not a list of integers: '" + text(c) + "'");
      out.push_back(static_cast<int>(v));
    }
    return out;
  }
  SolverStatus status() const {
    for (int s = 0; s <= static_cast<int>(SolverStatus::kForcedFallback); ++s)
      if (text(LogColumn::kSolverStatus) == toString(static_cast<SolverStatus>(s))) return static_cast<SolverStatus>(s);
    throw error(LogColumn::kSolverStatus, "unknown status '" + text(LogColumn::kSolverStatus) + "'");
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',')
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

StepRecord record(const Cells& c) {
  using C = LogColumn;
  StepRecord r;
  r.step = c.integer(C::kStep);
  r.t_s = c.number(C::kTime);
  r.id = c.integer(C::kId);
  r.state.x_m = c.number(C::kX);
  r.state.y_m = c.number(C::kY);
  r.state.heading_rad = c.number(C::kHeading);
  r.state.speed_mps = c.number(C::kSpeed);
  r.state.roll_rad = c.number(C::kRoll);
  r.command(kCmdSpeed) = c.number(C::kCmdSpeed);
  r.command(kCmdRoll) = c.number(C::kCmdRoll);
  r.desired_position = Position(c.number(C::kXDesired), c.number(C::kYDesired));
  r.desired_heading_rad = c.number(C::kHeadingDesired);
  r.distance_error_m = c.number(C::kDistanceError);
  r.priority_rank = c.integer(C::kPriorityRank);
  r.obstacle_active = c.flag(C::kObstacleActive);
  r.avoiding_ids = c.list(C::kAvoidingIds);
  r.plan_ages_steps = c.list(C::kPlanAgeSteps);
  r.neighbours_known = static_cast<int>(r.plan_ages_steps.size());
  r.solve_us = c.number(C::kSolveUs);
  r.iterations = c.integer(C::kIterations);
  r.solver_status = c.status();
  r.cost = c.number(C::kCost);
  r.fallback_used = c.flag(C::kFallback);
  r.safety_rows = c.integer(C::kSafetyRows);
  r.safety_violation_m = c.number(C::kSafetyViolation);
  r.safety_fallback = c.flag(C::kSafetyFallback);
  return r;
}

}  // namespace

LoggedSteps readLoggedSteps(const fs::path& dir, const std::vector<int>& roster_ids, bool gaps) {
  const fs::path file = dir / "log.csv";
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ResumeError(file.string() + ": cannot be read");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string header = logCsvHeader();
  if (text.compare(0, header.size(), header) != 0)
    throw ResumeError(file.string() + ":1: not the log.csv header of this skein-ground");
  std::map<int, std::size_t> index;
  for (std::size_t i = 0; i < roster_ids.size(); ++i) index[roster_ids[i]] = i;

  LoggedSteps out;
  out.bytes = header.size();
  std::vector<StepRecord> step_rows;  // rows of the step being read
  std::int64_t step = 0;              // the step being read
  std::size_t next_slot = 0;          // the roster index its next row may have, at least
  auto take = [&](std::uint64_t end_bytes) {
    for (StepRecord& r : step_rows) out.records.push_back(std::move(r));
    step_rows.clear();
    out.steps = step + 1;
    out.bytes = end_bytes;
  };
  std::size_t at = header.size(), line_no = 1;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) break;  // a row cut by the crash: not a whole one
    ++line_no;
    const Cells c{file, line_no, split(text.substr(at, end - at))};
    if (c.cells.size() != kLogColumnCount)
      throw ResumeError(file.string() + ":" + std::to_string(line_no) + ": " + std::to_string(c.cells.size()) +
                        " columns, expected " + std::to_string(kLogColumnCount));
    StepRecord r = record(c);
    const auto slot = index.find(r.id);
    if (slot == index.end()) throw c.error(LogColumn::kId, "UAV " + std::to_string(r.id) + " is not in the scenario");
    // With gaps (realtime), a row of a later step ends the step being read: the writer wrote it
    // whole (a step goes out once complete, its lost rows named lost), and steps may have no row.
    if (gaps && r.step > step && !step_rows.empty()) {
      take(at);
      step = r.step;
      next_slot = 0;
    } else if (gaps && r.step > step) {
      step = r.step;
    }
    // Rows of a step come in roster order; without gaps every roster UAV's, steps from 0 on.
    const bool in_order = gaps ? r.step == step && slot->second >= next_slot
                               : r.step == out.steps && slot->second == step_rows.size();
    if (!in_order)
      throw c.error(LogColumn::kStep, "row of step " + std::to_string(r.step) + ", UAV " + std::to_string(r.id) +
                                          (gaps ? ": out of step and roster order"
                                                : ": expected step " + std::to_string(out.steps) + ", UAV " +
                                                      std::to_string(roster_ids[step_rows.size()])));
    next_slot = slot->second + 1;
    step_rows.push_back(std::move(r));
    at = end + 1;
    if (step_rows.size() == roster_ids.size()) {
      take(at);
      step = out.steps;
      next_slot = 0;
    }
  }
  // The file's last step with rows missing may be cut by the crash: it is left out (its rows
  // come again from the agents' telemetry history, or are named lost).
  struct stat st {};
  if (::stat(file.c_str(), &st) == 0)
    out.last_write_unix_s = static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
  return out;
}

}  // namespace skein
