#pragma once
// What metrics.cpp shares with metrics_clearance.cpp. Internal to skein_eval.
#include <cstdint>
#include <map>

#include <nlohmann/json.hpp>

#include "skein/controller/params.hpp"
#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/uav/uav.hpp"

namespace skein {
struct RunInfo;  // metrics.hpp
}  // namespace skein

namespace skein::metrics {

using RowsByStep = std::map<std::int64_t, std::map<int, const StepRecord*>>;

// One UAV's flight from its row at step k to its row at step k + 1 (metrics_continuous.cpp):
// the chord p0 -> p1 flown linearly over [t0, t1], and deviation_m, a proven bound on how far
// the flown position strays from the chord's point at the same time. Without a row at k + 1
// the segment is the row's point (t1 = t0, deviation 0).
struct Segment {
  Position p0 = Position::Zero(), p1 = Position::Zero();
  double t0 = 0, t1 = 0;
  double deviation_m = 0;
};
using SegmentsByStep = std::map<std::int64_t, std::map<int, Segment>>;

Segment segmentOf(const StepRecord& a, const StepRecord* b, const ControllerParams& c);
SegmentsByStep segmentsOf(const RowsByStep& by_step, const ControllerParams& c);

// A lower bound on the distance of two UAVs over their segments, and when the chords come
// closest.
struct Approach {
  double distance_m = 0;
  double t_s = 0;
};
Approach closestApproach(const Segment& a, const Segment& b);
// A lower bound on the obstacle clearance l^s over a segment (negative: possibly inside).
double clearanceLowerBound(const Segment& s, const Obstacle& o);

// min_separation_m, _pair, _t_s and collisions (steps whose segment may bring a pair below
// 2 d_M) in continuous time, and the same figures at the samples as min_separation_sampled_m,
// ..., collisions_sampled.
void addSeparations(nlohmann::json& out, const Scenario& scenario, const RowsByStep& by_step,
                    const SegmentsByStep& segments);

// min_obstacle_clearance_m and obstacle_incursions (rows whose segment may enter an obstacle)
// in continuous time, and _sampled ones at the rows, every row judged against the map in force
// at its step, and obstacle_maps: each map of a run of `steps` steps, the steps it was in
// force and the same figures over those steps.
void addClearances(nlohmann::json& out, const ObstacleSchedule& maps, const RowsByStep& by_step,
                   const SegmentsByStep& segments, std::int64_t steps);

// summary.json's `communication` (metrics_world.cpp): the plans' ages over all UAVs,
// the plans lost (info.plans_lost; null when not known) and the prediction error of the plans
// in use (samples, p50, p99, max), overall and per UAV.
nlohmann::json communicationSummary(const RowsByStep& by_step, const RunInfo& info);
// summary.json's `steady_formation_error_m`: the RMS of every UAV's distance error over the
// run's last quarter (from_t_s, rows, rms; rms null without rows).
nlohmann::json steadyFormationError(const RowsByStep& by_step, double duration_s);

}  // namespace skein::metrics
