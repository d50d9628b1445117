#pragma once
// Scenario files (YAML): loading with validation that names the file, key and value.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/neighbour.hpp"
#include "skein/obstacle.hpp"
#include "skein/params.hpp"
#include "skein/reference.hpp"
#include "skein/start_feasibility.hpp"
#include "skein/vehicle.hpp"

namespace skein {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct UavSpec {
  int id = 0;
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
  int horizon = 5;
  std::uint64_t seed = 1;
  ReferenceDefinition reference;
  std::vector<Obstacle> obstacles;
  std::vector<UavSpec> uavs;
  DelayModelParams delay;
  double formation_tolerance_m = 50;
  double formation_hold_s = 20;
  RandomInitParams random_init;
  ControllerParams controller;  // horizon and dt_s copied in from the top level
  // What the loader found questionable but not wrong: today, UAVs whose hand-written initial
  // states are in unavoidable conflict (checkStartFeasibility, start_feasibility.hpp), one
  // sentence each naming the file and the UAVs. common/ does not log: programs print them.
  std::vector<std::string> warnings;

  int steps() const;
};

Scenario loadScenario(const std::string& path);
// `source` names the text in error messages (a file name).
Scenario parseScenario(const std::string& yaml_text, const std::string& source);

// The start-feasibility test (start_feasibility.hpp) as the loader applies it to the initial
// states of a file (its default 1 m margins: a warning for each conflict), and as
// drawInitialStates applies it to a candidate: with 10 m margins, which cover skein-scenario's
// rounding of the drawn states to 0.1 m, 0.1 deg and 0.1 m/s (so that a generated file loads
// without warnings; 0.05 deg of heading moves a UAV 1.5 m sideways in 10 s).
FeasibilityOptions loaderFeasibilityOptions();
FeasibilityOptions drawFeasibilityOptions();

// Seeded draw of initial states inside the random_init box: at least 2 d_D apart and at least
// min_obstacle_clearance_m outside every obstacle, not already in obstacle-avoidance mode (3.3)
// at t = 0, and never a start that fails the start-feasibility test (drawFeasibilityOptions: no UAV
// in unavoidable conflict with an obstacle or another UAV; a candidate that fails is redrawn),
// then assigned to the slots so that their straight ways do not cross. Deterministic on every
// platform. `stats`, if given, counts the candidates redrawn, by the first rule they broke.
struct InitialStateDraw {
  int rejected_separation = 0;  // closer than 2 d_D to a UAV placed before
  int rejected_obstacle = 0;    // too close to an obstacle, or in obstacle mode at t = 0
  int rejected_infeasible = 0;  // in unavoidable conflict (the start-feasibility test)
};
std::vector<VehicleState> drawInitialStates(const Scenario& scenario, std::uint64_t seed,
                                            InitialStateDraw* stats = nullptr);

}  // namespace skein
