#pragma once
// The start-feasibility test's verdict beside a run's outcome (summary.json's `feasibility`):
// checkStartFeasibility (start_feasibility.hpp, the loader's 1 m margins) on the start with the
// map of step 0, and on the UAVs' states at each later map change with the new map, so that a
// sweep can count the collisions of the runs the test passed apart from those it rejected.
// Reads the records only: the run itself is not touched.
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/uav/uav.hpp"

namespace skein {

// {"feasible": all of them, "start_feasible", "conflicts": [sentences of describeConflicts],
//  "map_changes": [{"step", "t_s", "source", "feasible", "conflicts"}], "separation_m",
//  "clearance_margin_m", "horizon_s"}. The start is the scenario's initial states (as flown);
// a map change whose step has no records (the run ended before it) is left out. Moving
// obstacles are judged from where they are at the step (centreAt(t), the same velocity).
nlohmann::json feasibilityVerdict(const Scenario& scenario, const std::vector<StepRecord>& records,
                                  const std::vector<ObstacleUpdate>& obstacle_updates);

}  // namespace skein
