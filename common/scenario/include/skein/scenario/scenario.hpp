#pragma once
// Scenario files (YAML): loading with validation that names the file, key and value.
#include <cstdint>
#include <string>
#include <vector>

#include "skein/safety/start_feasibility.hpp"
#include "skein/scenario/scenario_error.hpp"
#include "skein/scenario/scenario_spec.hpp"

namespace skein {

Scenario loadScenario(const std::string& path);
// A `disturbance:` section given as a YAML flow map ("{wind_mps: 15, turbulence: light}"), read
// and checked as the loader reads the scenario's (errors name `source`, e.g. "--disturbance").
DisturbanceParams parseDisturbanceSection(const std::string& flow_map, std::uint64_t default_seed,
                                          const std::string& source);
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
// kCheapChecksOnly draws as kFeasibilityTest but keeps a candidate that fails the test (the
// sweep families: the test is to judge their starts, not to pick them); the same seed gives the
// same states as kFeasibilityTest wherever that rejected none.
enum class StartScreening { kFeasibilityTest, kCheapChecksOnly };
std::vector<VehicleState> drawInitialStates(
    const Scenario& scenario, std::uint64_t seed, InitialStateDraw* stats = nullptr,
    StartScreening screening = StartScreening::kFeasibilityTest);

// Which state flies to which slot (the UAVs are identical): pairwise swaps of `states` until no
// swap lowers the sum of squared distances to the slots at t = 0, as drawInitialStates does.
void assignToSlots(const Scenario& scenario, std::vector<VehicleState>& states);

}  // namespace skein
