#include "skein/eval/feasibility_verdict.hpp"

#include <map>

namespace skein {

namespace {

// The obstacles of a map as they stand at t (a moving one's centre moved on, its velocity kept):
// the test flies its escapes from its own t = 0.
std::vector<Obstacle> obstaclesAt(const std::vector<Obstacle>& map, double t_s) {
  std::vector<Obstacle> out = map;
  for (Obstacle& o : out) {
    const Position c = o.centreAt(t_s);
    o.x_m = c.x();
    o.y_m = c.y();
  }
  return out;
}

nlohmann::json verdict(const std::vector<VehicleState>& states, const std::vector<int>& ids,
                       const std::vector<Obstacle>& obstacles, const ControllerParams& params,
                       bool& feasible) {
  const StartFeasibilityReport report =
      checkStartFeasibility(states, obstacles, params, loaderFeasibilityOptions());
  feasible = report.feasible();
  return describeConflicts(report, ids, obstacles);
}

}  // namespace

nlohmann::json feasibilityVerdict(const Scenario& scenario, const std::vector<StepRecord>& records,
                                  const std::vector<ObstacleUpdate>& obstacle_updates) {
  const ObstacleSchedule schedule(scenario.obstacles, obstacle_updates);
  std::vector<VehicleState> starts;
  std::vector<int> ids;
  for (const UavSpec& u : scenario.uavs) {
    starts.push_back(u.initial);
    ids.push_back(u.id);
  }
  nlohmann::json out;
  bool start_ok = true;
  out["conflicts"] = verdict(starts, ids, schedule.at(0), scenario.controller, start_ok);
  out["start_feasible"] = start_ok;
  bool all_ok = start_ok;

  std::map<std::int64_t, std::map<int, const StepRecord*>> by_step;  // a later record wins
  for (const StepRecord& r : records) by_step[r.step][r.id] = &r;
  nlohmann::json changes = nlohmann::json::array();
  for (const ObstacleMapSpan& span : schedule.spans(scenario.steps())) {
    const auto it = by_step.find(span.from_step);
    if (span.from_step == 0 || span.to_step == span.from_step || it == by_step.end()) continue;
    std::vector<VehicleState> states;
    std::vector<int> step_ids;
    for (const auto& [id, rec] : it->second) {
      states.push_back(rec->state);
      step_ids.push_back(id);
    }
    const double t_s = static_cast<double>(span.from_step) * scenario.dt_s;
    bool ok = true;
    nlohmann::json c = verdict(states, step_ids, obstaclesAt(*span.obstacles, t_s), scenario.controller, ok);
    changes.push_back({{"step", span.from_step}, {"t_s", t_s}, {"source", span.source},
                       {"feasible", ok}, {"conflicts", std::move(c)}});
    all_ok = all_ok && ok;
  }
  out["map_changes"] = std::move(changes);
  out["feasible"] = all_ok;
  const FeasibilityOptions opt = loaderFeasibilityOptions();
  const StartFeasibility test({}, scenario.controller, opt);
  out["separation_m"] = test.separationM();
  out["clearance_margin_m"] = opt.clearance_margin_m;
  out["horizon_s"] = test.horizonS();
  return out;
}

}  // namespace skein
