#pragma once
// Sweep families (issue 27): harder worlds than the paper's, drawn per seed from a base scenario
// (paper_arrow), for skein-sweep --family and skein-scenario --family. Pure: no IO; the same seed
// gives the same world on every platform (std::mt19937_64 and the draws of uniform_draw.hpp).
//
// No family rejects a start by the start-feasibility test: the test judges each run's start
// (summary.json's `feasibility`), so a family's rejected share is measured, not hidden. Ranges
// (why: docs/campaigns.md, "Sweep families"):
// - large_obstacles: the base's random_init draw (obstacle-free, so only 2 d_D apart), then 1-4
//   obstacles replacing the base's, radius 0.3-5 km, centred 0-25 km along the reference path;
//   each is on the path (centre within its radius of it) with probability 1/2, else beside it
//   (edge 0-2 km off the path); redrawn (same radius and side) while any start is within
//   random_init.min_obstacle_clearance_m of it.
// - obstacle_field: the same starts; 4-8 obstacles of radius 0.3-1.5 km replacing the base's,
//   the first centred 8-20 km along the path within 1 km of it, each next one 200-800 m (edge to
//   edge) from a drawn earlier one in a drawn direction, no two closer than 200 m, centres within
//   2.5 km of the path, none within the clearance of a start.
// - popup: the base's obstacles and committed start; at a step drawn in 60-150 s a map update
//   adds one obstacle of radius 0.3-2 km, centred 3-5 km ahead of that step's reference point
//   along its heading within +-1 km to the side, or (probability 1/3) at a point drawn in the
//   formation's footprint (its slots' bounding box) at that step.
// - moving: the base's random_init draw with the base's obstacles (as --random-init, without the
//   test), plus 1-3 obstacles of radius 0.3-1.5 km at 20-100 m/s on straight tracks at 30-150 deg
//   to the reference heading (either side), crossing the reference path at a time drawn in
//   20-150 s within +-2 km along the path of that time's reference point; redrawn while one
//   covers a start at t = 0 (within the clearance).
// - tight_start: the base's obstacles; positions uniform in a square about the reference start
//   (sides along and across its heading) of side 2 d_D ceil(sqrt N) 1.2, at least 2 d_D apart
//   and min_obstacle_clearance_m outside every obstacle, headings uniform in [0, 360) deg, speeds
//   in random_init's range (within the bounds), roll 0; assigned to slots as drawInitialStates.
// - head_on: two formations (groups) flying at each other, no obstacles: the base's UAVs, and as
//   many more in the base's slots (group 1, ids after the base's) about a straight reference at
//   the base's speed that passes the base's reference point at a time t_c drawn in 40-130 s,
//   0-500 m to either side, on a heading within +-20 deg of the reverse of the base's there; all
//   starts drawn as random_init's box about each group's reference start (2 d_D apart).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/scenario/scenario_spec.hpp"

namespace skein {

enum class Family { kLargeObstacles, kObstacleField, kPopup, kMoving, kTightStart, kHeadOn };

const std::vector<Family>& allFamilies();
const char* toString(Family family);  // "large_obstacles", ...
// Throws std::invalid_argument naming the value and the families.
Family parseFamily(const std::string& name);

struct FamilyDraw {
  Family family = Family::kLargeObstacles;
  std::uint64_t seed = 0;
  Scenario scenario;  // the base with the drawn obstacles and initial states, named
                      // "<base>_<family>_s<seed>"
  // popup: the map from its step on (file empty: the caller writes it); none otherwise.
  std::optional<ObstacleUpdate> map_update;
  std::vector<std::string> notes;  // what was drawn, one line each (the file's comments)
};

// Throws ScenarioError (naming the base, family and seed) when the base cannot hold the
// family's draw (a start box too small, no placement after many attempts).
FamilyDraw drawFamily(const Scenario& base, Family family, std::uint64_t seed);

// The scenario file of `draw` over the base's text (its keys in its order; uavs and obstacles
// replaced; moving obstacles with vx_mps, vy_mps), and the map update file (its `obstacles:`).
std::string familyScenarioYaml(const std::string& base_yaml, const std::string& base_source,
                               const FamilyDraw& draw);
std::string familyMapYaml(const FamilyDraw& draw);

}  // namespace skein
