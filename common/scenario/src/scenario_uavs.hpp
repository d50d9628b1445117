#pragma once
// The scenario's `uavs` list: each UAV's id, slot and initial state against its ranges
// (scenario_ranges.hpp) and the controller's bounds, its group (0 .. groups - 1), and the pairs that cannot fly together:
// two slots, or two starts, closer than the collision distance. Internal to skein_scenario.
#include <vector>

#include "skein/model/obstacle.hpp"
#include "skein/controller/params.hpp"
#include "skein/scenario/scenario_spec.hpp"
#include "skein/scenario/yaml_fields.hpp"

namespace skein::scenario_uavs {

void parseUavs(const yaml_fields::MapView& top, const ControllerParams& c,
               const std::vector<Obstacle>& obstacles, int groups, std::vector<UavSpec>& out);

}  // namespace skein::scenario_uavs
