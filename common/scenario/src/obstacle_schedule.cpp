#include "skein/scenario/obstacle_schedule.hpp"

#include <algorithm>
#include <iterator>
#include <utility>

#include "skein/scenario/scenario.hpp"
#include "skein/scenario/yaml_fields.hpp"

namespace skein {

using namespace yaml_fields;

std::vector<Obstacle> parseObstacleMap(const std::string& yaml_text, const std::string& source) {
  const Ctx ctx(source);
  const YAML::Node root = loadDocument(yaml_text, source);
  if (!root.IsDefined() || root.IsNull()) ctx.fail("empty obstacle map: expected a map with the key 'obstacles'");
  try {
    const MapView top(ctx, Field{root, root.Mark(), ""}, scenarioKeys(), false);
    top.require("obstacles");  // an update without the key is a mistake, not an empty map
    std::vector<Obstacle> out;
    parseObstacles(top, out);
    return out;
  } catch (const YAML::Exception& e) {  // not expected: every access is checked first
    throw ScenarioError(source + ": " + e.what());
  }
}

std::vector<Obstacle> loadObstacleMap(const std::string& path) {
  return parseObstacleMap(readDocumentFile(path, "obstacle map file"), path);
}

ObstacleUpdate parseObstacleUpdate(const std::string& spec, int steps) {
  auto bad = [&](const std::string& what) { return ScenarioError("--obstacles-at '" + spec + "': " + what); };
  const auto colon = spec.find(':');
  if (colon == std::string::npos || colon == 0) throw bad("expected STEP:FILE");
  ObstacleUpdate up;
  try {
    std::size_t used = 0;
    up.step = std::stoll(spec.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw bad("step '" + spec.substr(0, colon) + "' is not an integer");
  }
  if (up.step < 0 || up.step >= steps)
    throw bad("step " + std::to_string(up.step) + " outside [0, " + std::to_string(steps) + ")");
  up.file = spec.substr(colon + 1);
  up.obstacles = loadObstacleMap(up.file);
  return up;
}

ObstacleSchedule::ObstacleSchedule(std::vector<Obstacle> initial, std::vector<ObstacleUpdate> updates)
    : initial_(std::move(initial)), updates_(std::move(updates)) {
  std::stable_sort(updates_.begin(), updates_.end(),
                   [](const ObstacleUpdate& a, const ObstacleUpdate& b) { return a.step < b.step; });
}

const std::vector<Obstacle>& ObstacleSchedule::at(std::int64_t step) const {
  // The last update due by `step` (upper_bound: of equal steps, the later one).
  const auto after = std::upper_bound(updates_.begin(), updates_.end(), step,
                                      [](std::int64_t k, const ObstacleUpdate& u) { return k < u.step; });
  return after == updates_.begin() ? initial_ : std::prev(after)->obstacles;
}

std::vector<ObstacleMapSpan> ObstacleSchedule::spans(std::int64_t steps) const {
  std::vector<ObstacleMapSpan> out;
  out.push_back({0, steps, "scenario", &initial_});
  for (const ObstacleUpdate& u : updates_) {
    const std::int64_t from = std::clamp<std::int64_t>(u.step, 0, steps);
    out.back().to_step = std::max(out.back().from_step, from);
    out.push_back({from, steps, u.file, &u.obstacles});
  }
  return out;
}

}  // namespace skein
