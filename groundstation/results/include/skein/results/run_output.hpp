#pragma once
// Writing a run's summary.json and printing its table: shared by skein-sim and skein-ground so
// that both produce the same schema (log.csv and run_status.json are streamed as the run goes,
// run_files.hpp); reading its JSON files back.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/eval/metrics.hpp"

namespace skein {

// Writes DIR/summary.json (atomically) and returns the summary; `extra`'s keys are added to the
// summary as they are (skein-ground's "dds" timings), so that it is written once. Throws
// OutputError (run_files.hpp) naming the file and the reason when it cannot be written.
nlohmann::json writeSummary(const std::filesystem::path& dir, const Scenario& scenario,
                               const std::vector<StepRecord>& records, const RunInfo& info,
                               const nlohmann::json& extra = nlohmann::json::object());

// The JSON document in `path`; null when the file is missing or not valid JSON (a run that
// stopped before writing it, or while writing it).
nlohmann::json readJsonFile(const std::filesystem::path& path);

// Prints a single-line progress bar to stderr at most every ~0.5 s unless quiet:
// "LABEL: UNIT done/total (pct%) elapsed s" and the note, if any.
class ProgressLine {
 public:
  ProgressLine(const char* label, bool quiet, const char* unit = "step");
  void update(std::int64_t done, std::int64_t total, const std::string& note = {});
  void finish();

 private:
  const char* label_;
  bool quiet_;
  const char* unit_;
  double last_print_s_ = -1;
  double start_s_;
  bool printed_ = false;
};

}  // namespace skein
