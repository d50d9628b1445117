#pragma once
// Run metrics: the log.csv rows and the summary.json of a run, from its step records.
// Produces text; the caller writes the files.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/eval/log_columns.hpp"
#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/model/percentile.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/uav/uav.hpp"

namespace skein {

struct RunInfo {
  std::string mode = "inprocess";  // "inprocess" | "dds"
  std::string clock = "lockstep";  // "lockstep" | "realtime"
  std::optional<std::string> qos_profile;
  double wall_s = 0;
  // The maps that replaced the scenario's obstacles from their step on (--obstacles-at): the
  // clearance of each row is judged against the map in force at its step.
  std::vector<ObstacleUpdate> obstacle_updates;
  // Plans each UAV's communication model lost (UavCounters::dropped_plans); empty: not known.
  std::map<int, std::int64_t> plans_lost;
};

// percentile() (percentile.hpp) as summary.json writes it: null when there are no values.
template <typename T>
nlohmann::json nearestRank(std::vector<T> values, double p) {
  const std::optional<T> v = percentile(std::move(values), p);
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// summary.json's `disturbance`: the section the simulated vehicles flew in (scenarios.md).
nlohmann::json disturbanceJson(const DisturbanceParams& d);

// log.csv: the header and one row per record, in the columns of log_columns.hpp.
std::string logCsvHeader();
std::string logCsvRow(const StepRecord& r);

// The summary of the schema. Records may come in any order.
nlohmann::json buildSummary(const Scenario& scenario, const std::vector<StepRecord>& records,
                            const RunInfo& info);

// A few lines for a terminal: one row per UAV and the run's safety figures.
std::string formatResultTable(const nlohmann::json& summary);

}  // namespace skein
