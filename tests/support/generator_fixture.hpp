#pragma once
// What the scenario generator's tests share: the base they generate from (paper_arrow) and a
// generated scenario of N UAVs from it.
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "skein/scenario/scenario_generator.hpp"

namespace skein::test {

inline std::string basePath() { return std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml"; }

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline GeneratedScenario gen(int n, FormationLayout layout, std::uint64_t seed = 1,
                             ObstacleScaling obstacles = ObstacleScaling::kShift) {
  GeneratorOptions o;
  o.obstacles = obstacles;
  o.uavs = n;
  o.layout = layout;
  o.seed = seed;
  return generateScenario(readFile(basePath()), basePath(), o);
}

}  // namespace skein::test
