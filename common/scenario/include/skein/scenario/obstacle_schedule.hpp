#pragma once
// The obstacle map of a run over its steps: the scenario's from step 0, then each update
// (--obstacles-at STEP:FILE of skein-ground and skein-sim) from its step on. The UAVs fly step k
// with the map in force at k (lockstep: exactly; realtime: the update is published half a period
// ahead), and the summary judges the clearance of step k against that map.
#include <cstdint>
#include <string>
#include <vector>

#include "skein/model/obstacle.hpp"

namespace skein {

struct ObstacleUpdate {
  std::int64_t step = 0;  // the map applies from this step on
  std::string file;
  std::vector<Obstacle> obstacles;
};

// The `obstacles:` of an obstacle map file, read as a scenario's (the same keys and checks; the
// other keys of a scenario are allowed, so a scenario file works too; the list may be empty).
// Throws ScenarioError naming the file, key and value.
std::vector<Obstacle> parseObstacleMap(const std::string& yaml_text, const std::string& source);
std::vector<Obstacle> loadObstacleMap(const std::string& path);

// --obstacles-at "STEP:FILE" for a run of `steps` steps (0 <= STEP < steps), FILE loaded.
// Throws ScenarioError naming the option, and the file, key and value.
ObstacleUpdate parseObstacleUpdate(const std::string& spec, int steps);

// One map and the steps [from_step, to_step) it is in force (to_step == from_step: replaced by
// a later update of the same step before it flew).
struct ObstacleMapSpan {
  std::int64_t from_step = 0, to_step = 0;
  std::string source;  // "scenario", or the update's file
  const std::vector<Obstacle>* obstacles = nullptr;
};

class ObstacleSchedule {
 public:
  // `updates` in any order; of two for the same step the later one given wins: it is published
  // last, so its revision is the one the agents hold.
  ObstacleSchedule(std::vector<Obstacle> initial, std::vector<ObstacleUpdate> updates);
  // The map in force at `step`.
  const std::vector<Obstacle>& at(std::int64_t step) const;
  // Every map of a run of `steps` steps, in the order they come into force.
  std::vector<ObstacleMapSpan> spans(std::int64_t steps) const;
  const std::vector<ObstacleUpdate>& updates() const { return updates_; }  // ascending step

 private:
  std::vector<Obstacle> initial_;
  std::vector<ObstacleUpdate> updates_;
};

}  // namespace skein
