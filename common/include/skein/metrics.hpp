#pragma once
// Run metrics: the log.csv rows and the summary.json of a run, from its step records.
// Produces text; the caller writes the files.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/log_columns.hpp"
#include "skein/scenario.hpp"
#include "skein/uav.hpp"

namespace skein {

struct RunInfo {
  std::string mode = "inprocess";  // "inprocess" | "dds"
  std::string clock = "lockstep";  // "lockstep" | "realtime"
  std::optional<std::string> qos_profile;
  double wall_s = 0;
};

// Nearest-rank percentile: with the n values sorted ascending, the p-th percentile (0 < p <= 100)
// is the value of rank r = ceil(p/100 * n), 1-based, clamped to [1, n]. So p50 of [1,2,3,4] is 2
// (r = 2), p99 of [1..100] is 99, p99 of fewer than 100 values is the maximum. Empty: null.
template <typename T>
nlohmann::json nearestRank(std::vector<T> values, double p) {
  if (values.empty()) return nullptr;
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  // Guard against p/100*n landing a hair above an integer through rounding (e.g. 0.29*100).
  auto rank = static_cast<long long>(std::ceil(p / 100.0 * n - 1e-9));
  rank = std::clamp<long long>(rank, 1, static_cast<long long>(values.size()));
  return values[static_cast<std::size_t>(rank - 1)];
}

// log.csv: the header and one row per record, in the columns of log_columns.hpp.
std::string logCsvHeader();
std::string logCsvRow(const StepRecord& r);

// The summary of the schema. Records may come in any order.
nlohmann::json buildSummary(const Scenario& scenario, const std::vector<StepRecord>& records,
                            const RunInfo& info);

// A few lines for a terminal: one row per UAV and the run's safety figures.
std::string formatResultTable(const nlohmann::json& summary);

}  // namespace skein
