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
  std::vector<NeighbourPrediction> predictions() const {
    std::vector<NeighbourPrediction> out;
    std::stringstream ss(text(LogColumn::kPredictions));
    std::string item;
    while (std::getline(ss, item, ';')) {
      NeighbourPrediction p;
      char* end = nullptr;
      p.id = static_cast<int>(std::strtol(item.c_str(), &end, 10));
      bool ok = end != item.c_str() && *end == ':';
      const double x = ok ? std::strtod(end + 1, &end) : 0;
      ok = ok && *end == ':';
      const double y = ok ? std::strtod(end + 1, &end) : 0;
      if (!ok || *end != '\0' || !std::isfinite(x) || !std::isfinite(y))
        throw error(LogColumn::kPredictions, "not a list of id:x:y: '" + text(LogColumn::kPredictions) + "'");
      p.position = Position(x, y);
      out.push_back(p);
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
  r.predictions = c.predictions();
  r.neighbours_considered = static_cast<int>(r.predictions.size());
  return r;
}

// log.csv's text, its header checked.
std::string readLogText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ResumeError(file.string() + ": cannot be read");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string header = logCsvHeader();
  if (text.compare(0, header.size(), header) != 0)
    throw ResumeError(file.string() + ":1: not the log.csv header of this skein-ground");
  return text;
}

// Gathers log.csv's rows, in the file's order, into whole steps: a step (its rows and the bytes
// up to its end) is taken once it is complete.
class StepReader {
 public:
  StepReader(const std::vector<int>& roster_ids, bool gaps, std::uint64_t header_bytes)
      : roster_ids_(roster_ids), gaps_(gaps) {
    for (std::size_t i = 0; i < roster_ids.size(); ++i) index_[roster_ids[i]] = i;
    out_.bytes = header_bytes;
  }

  // The row of `c`, whose line starts at byte `at` of the file and the next line at `next`.
  void add(const Cells& c, std::uint64_t at, std::uint64_t next) {
    StepRecord r = record(c);
    const auto slot = index_.find(r.id);
    if (slot == index_.end()) throw c.error(LogColumn::kId, "UAV " + std::to_string(r.id) + " is not in the scenario");
    // With gaps (realtime), a row of a later step ends the step being read: the writer wrote it
    // whole (a step goes out once complete, its lost rows named lost), and steps may have no row.
    if (gaps_ && r.step > step_ && !step_rows_.empty()) {
      take(at);
      step_ = r.step;
      next_slot_ = 0;
    } else if (gaps_ && r.step > step_) {
      step_ = r.step;
    }
    checkOrder(c, r, slot->second);
    next_slot_ = slot->second + 1;
    step_rows_.push_back(std::move(r));
    if (step_rows_.size() == roster_ids_.size()) {
      take(next);
      step_ = out_.steps;
      next_slot_ = 0;
    }
  }

  LoggedSteps& steps() { return out_; }

 private:
  // Rows of a step come in roster order; without gaps every roster UAV's, steps from 0 on.
  void checkOrder(const Cells& c, const StepRecord& r, std::size_t slot) const {
    const bool in_order = gaps_ ? r.step == step_ && slot >= next_slot_
                                : r.step == out_.steps && slot == step_rows_.size();
    if (!in_order)
      throw c.error(LogColumn::kStep, "row of step " + std::to_string(r.step) + ", UAV " + std::to_string(r.id) +
                                          (gaps_ ? ": out of step and roster order"
                                                 : ": expected step " + std::to_string(out_.steps) + ", UAV " +
                                                       std::to_string(roster_ids_[step_rows_.size()])));
  }

  void take(std::uint64_t end_bytes) {
    for (StepRecord& r : step_rows_) out_.records.push_back(std::move(r));
    step_rows_.clear();
    out_.steps = step_ + 1;
    out_.bytes = end_bytes;
  }

  const std::vector<int>& roster_ids_;
  const bool gaps_;
  std::map<int, std::size_t> index_;  // UAV id -> its roster index
  LoggedSteps out_;
  std::vector<StepRecord> step_rows_;  // rows of the step being read
  std::int64_t step_ = 0;              // the step being read
  std::size_t next_slot_ = 0;          // the roster index its next row may have, at least
};

}  // namespace

LoggedSteps readLoggedSteps(const fs::path& dir, const std::vector<int>& roster_ids, bool gaps) {
  const fs::path file = dir / "log.csv";
  const std::string text = readLogText(file);
  const std::size_t header_bytes = logCsvHeader().size();
  StepReader reader(roster_ids, gaps, header_bytes);
  std::size_t at = header_bytes, line_no = 1;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) break;  // a row cut by the crash: not a whole one
    ++line_no;
    const Cells c{file, line_no, split(text.substr(at, end - at))};
    if (c.cells.size() != kLogColumnCount)
      throw ResumeError(file.string() + ":" + std::to_string(line_no) + ": " + std::to_string(c.cells.size()) +
                        " columns, expected " + std::to_string(kLogColumnCount));
    reader.add(c, at, end + 1);
    at = end + 1;
  }
  // The file's last step with rows missing may be cut by the crash: it is left out (its rows
  // come again from the agents' telemetry history, or are named lost).
  LoggedSteps out = std::move(reader.steps());
  struct stat st {};
  if (::stat(file.c_str(), &st) == 0)
    out.last_write_unix_s = static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
  return out;
}

}  // namespace skein
