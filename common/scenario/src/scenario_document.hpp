#pragma once
// The text of a generated scenario (scenario_generator.cpp): the base's keys in the base's
// order, verbatim but for the generated ones, under a comment that says how it was made.
// Internal to skein_scenario.
#include <string>
#include <vector>

#include "skein/model/obstacle.hpp"
#include "skein/model/vehicle.hpp"
#include "skein/scenario/generated_scenario.hpp"

namespace skein::scenario_document {

// v rounded to a multiple of `quantum`, as the scenario file writes it (no "-0", C locale).
std::string rounded(double v, double quantum);

// The YAML document of `generated` (its spacing, extent, obstacle moves and box margins filled
// in): `scenario`'s name, uavs (initial states `initial`), obstacles and random_init box over
// the base's text.
std::string text(const std::string& base_yaml, const std::string& base_source,
                 const GeneratorOptions& options, const GeneratedScenario& generated,
                 const Scenario& scenario, const std::vector<VehicleState>& initial);

// The base's keys in the base's order, verbatim, but for name, uavs (initial states `initial`),
// obstacles (moving ones with vx_mps, vy_mps) and the random_init box, which are `scenario`'s.
std::string mergedYaml(const std::string& base_yaml, const Scenario& scenario,
                       const std::vector<VehicleState>& initial);

// An obstacle map file: `obstacles:` and the list, as a scenario file writes it.
std::string obstaclesYaml(const std::vector<Obstacle>& obstacles);

}  // namespace skein::scenario_document
