#pragma once
// A scenario as loaded: the mission, the UAVs and their slots, the controller's parameters.
#include "skein/model/disturbance.hpp"
#include <cstdint>
#include <string>
#include <vector>

#include "skein/controller/neighbour.hpp"
#include "skein/controller/params.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/model/reference.hpp"
#include "skein/model/vehicle.hpp"

namespace skein {

struct UavSpec {
  int id = 0;
  int group = 0;  // which formation's reference its slot is in: 0 `reference`, g `groups[g-1]`
  FormationOffset offset;
  VehicleState initial;
};

// Box, relative to the reference start and heading, from which --random-init draws.
struct RandomInitParams {
  double behind_m = 3000;   // how far behind the reference start the box reaches
  double ahead_m = 500;     // how far ahead
  double half_width_m = 2500;  // to each side
  double heading_spread_deg = 30;  // around the reference heading
  double speed_min_mps = 130, speed_max_mps = 170;
  double min_obstacle_clearance_m = 300;  // start at least this far outside every obstacle
  int max_attempts = 100000;
};

// The most UAV-steps (duration_s / dt_s periods times UAVs) one run may have: every step's
// record of every UAV is held until the run ends (~0.3 kB each, so ~0.6 GB at the bound). A
// scenario above it is refused when loaded, before anything is allocated for it.
constexpr double kMaxUavSteps = 2e6;

struct Scenario {
  std::string name;
  std::string source_file;
  double duration_s = 200;
  double dt_s = 0.5;
  std::uint64_t seed = 1;
  ReferenceDefinition reference;  // group 0's
  std::vector<ReferenceDefinition> group_references;  // groups 1.. (key `groups`), often none
  std::vector<Obstacle> obstacles;
  std::vector<UavSpec> uavs;
  DelayModelParams delay;
  DisturbanceParams disturbance;  // the simulated vehicles' world (none: the perfect plant)
  double formation_tolerance_m = 50;
  double formation_hold_s = 20;
  RandomInitParams random_init;
  ControllerParams controller;  // its horizon N and dt_s are the top-level keys
  // What the loader found questionable but not wrong: today, UAVs whose hand-written initial
  // states are in unavoidable conflict (checkStartFeasibility, start_feasibility.hpp), one
  // sentence each naming the file and the UAVs. common/ does not log: programs print them.
  std::vector<std::string> warnings;
  // Slots no UAV can hold through a reference turn within the bounds (slot_flyability.hpp), one
  // sentence per turn: formation is not possible there. Printed like `warnings`.
  std::vector<std::string> formation_warnings;

  int steps() const;
  int groups() const { return 1 + static_cast<int>(group_references.size()); }
  // The reference of `group` (0 .. groups() - 1).
  const ReferenceDefinition& referenceOf(int group) const {
    return group == 0 ? reference : group_references.at(static_cast<std::size_t>(group - 1));
  }
};

}  // namespace skein
