#pragma once
// What the scenario generator takes and gives (scenario_generator.hpp).
#include <cstdint>
#include <string>

#include "skein/scenario/scenario_spec.hpp"

namespace skein {

enum class FormationLayout { kV, kGrid };
enum class ObstacleScaling { kShift, kScale };
const char* toString(FormationLayout layout);  // "v" / "grid"
const char* toString(ObstacleScaling mode);    // "shift" / "scale"

struct GeneratorOptions {
  int uavs = 5;                      // 1 .. 128 (kMaxNeighbours)
  FormationLayout layout = FormationLayout::kV;
  std::uint64_t seed = 1;            // of drawInitialStates
  double spacing_m = 0;              // slot spacing; 0: the base's smallest slot distance to 10 m
  ObstacleScaling obstacles = ObstacleScaling::kShift;
  std::string name;                  // scenario name; empty: "<base>_<layout>_n<N>_s<seed>"
};

struct GeneratedScenario {
  Scenario scenario;         // as loadScenario reads `yaml` back
  std::string yaml;          // the scenario file
  double spacing_m = 0;      // slot spacing used
  double obstacle_scale = 1; // kScale: factor of obstacle offsets and radii (1 for kShift)
  double obstacle_shift_left_m = 0, obstacle_shift_right_m = 0;  // kShift: outward moves
  // The random_init box: the base's box beyond the base's formation (rearmost, foremost,
  // outermost slot), kept around this formation (paper_arrow: 2712, -77, 2000 m).
  double box_margin_behind_m = 0, box_margin_ahead_m = 0, box_margin_side_m = 0;
  double extent_m = 0;       // E_N
};

}  // namespace skein
