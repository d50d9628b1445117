#include "skein/scenario/generated_scenario.hpp"

namespace skein {

const char* toString(FormationLayout layout) {
  return layout == FormationLayout::kV ? "v" : "grid";
}

const char* toString(ObstacleScaling mode) {
  return mode == ObstacleScaling::kShift ? "shift" : "scale";
}

}  // namespace skein
