// The files of a sweep family's draw: the scenario over the base's text, and the map update.
#include <locale>
#include <sstream>

#include "scenario_document.hpp"
#include "skein/scenario/scenario_families.hpp"

namespace skein {

std::string familyScenarioYaml(const std::string& base_yaml, const std::string& base_source,
                               const FamilyDraw& d) {
  std::ostringstream doc;
  doc.imbue(std::locale::classic());
  doc << "# " << d.scenario.name << ": sweep family " << toString(d.family) << ", seed " << d.seed
      << ", drawn from " << base_source << " (skein-scenario --family " << toString(d.family)
      << "; ranges: docs/campaigns.md)\n";
  for (const std::string& n : d.notes) doc << "#   " << n << "\n";
  doc << "# Initial states not screened by the start-feasibility test (skein-sim's summary.json\n"
      << "#   judges them: `feasibility`), rounded to 0.1 m, 0.1 deg, 0.1 m/s. Every other key is\n"
      << "#   the base's, verbatim (its comments are not copied), but head_on's `groups`.\n";
  std::vector<VehicleState> init;
  for (const UavSpec& u : d.scenario.uavs) init.push_back(u.initial);
  doc << scenario_document::mergedYaml(base_yaml, d.scenario, init) << "\n";
  return doc.str();
}

std::string familyMapYaml(const FamilyDraw& d) {
  if (!d.map_update) return {};
  std::ostringstream doc;
  doc.imbue(std::locale::classic());
  doc << "# The obstacle map of " << d.scenario.name << " from step " << d.map_update->step
      << " on (skein-sim --obstacles-at " << d.map_update->step
      << ":FILE): the scenario's obstacles and the pop-up one, last.\n"
      << scenario_document::obstaclesYaml(d.map_update->obstacles);
  return doc.str();
}

}  // namespace skein
