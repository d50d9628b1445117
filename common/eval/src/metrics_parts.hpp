#pragma once
// What metrics.cpp shares with metrics_clearance.cpp. Internal to skein_eval.
#include <cstdint>
#include <map>

#include <nlohmann/json.hpp>

#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/uav/uav.hpp"

namespace skein::metrics {

using RowsByStep = std::map<std::int64_t, std::map<int, const StepRecord*>>;

// min_obstacle_clearance_m and obstacle_incursions (rows inside an obstacle), every row judged
// against the map in force at its step, and obstacle_maps: each map of a run of `steps` steps,
// the steps it was in force and the same two figures over those steps.
void addClearances(nlohmann::json& out, const ObstacleSchedule& maps, const RowsByStep& by_step,
                   std::int64_t steps);

}  // namespace skein::metrics
