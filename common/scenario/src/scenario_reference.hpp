#pragma once
// The scenario's references: `reference` (group 0's) and the further formations of `groups`
// (each `groups[i].reference`, the same keys and ranges). Internal to skein_scenario.
#include "skein/controller/params.hpp"
#include "skein/scenario/scenario_spec.hpp"
#include "skein/scenario/yaml_fields.hpp"

namespace skein::scenario_reference {

void parseReferences(const yaml_fields::MapView& top, const ControllerParams& c, Scenario& sc);

}  // namespace skein::scenario_reference
