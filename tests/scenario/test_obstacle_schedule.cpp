// The obstacle map over a run's steps (--obstacles-at): reading update files and specs, the map
// in force at each step, the summary that judges every row against it, and the in-process run
// that flies it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/eval/simulation.hpp"
#include "support/expect_contains.hpp"
#include "support/metrics_fixture.hpp"
#include "support/scenario_fixture.hpp"

namespace skein::test {
namespace {

const Obstacle kA{0, 5000, 500};
const Obstacle kB{7000, 300, 200};

void expectContains(const std::string& text, std::initializer_list<std::string> parts) {
  for (const std::string& part : parts) EXPECT_CONTAINS(text, part);
}

std::string mapError(const std::string& text) {
  try {
    parseObstacleMap(text, "map.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string tempFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "obstacle_schedule_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ObstacleMapFile, ReadsTheObstaclesOfAMapOrAScenarioFile) {
  const auto map = parseObstacleMap("obstacles:\n  - {x_m: 1, y_m: 2, radius_m: 3}\n", "map.yaml");
  ASSERT_EQ(map.size(), 1u);
  EXPECT_EQ(map[0].x_m, 1);
  EXPECT_EQ(map[0].y_m, 2);
  EXPECT_EQ(map[0].radius_m, 3);
  EXPECT_TRUE(parseObstacleMap("obstacles: []\n", "empty.yaml").empty());
  EXPECT_EQ(parseObstacleMap("name: x\nduration_s: 5\nobstacles:\n  - {x_m: 1, y_m: 2, radius_m: 3}\n", "s.yaml").size(),
            1u);
}

TEST(ObstacleMapFile, RefusesWhatAScenarioRefusesNamingFileKeyAndValue) {
  expectContains(mapError("obstacles:\n  - {x_m: 1, y_m: 2, radius_m: -3}\n"),
                 {"map.yaml", "obstacles[0].radius_m", "-3"});
  expectContains(mapError("obstacles:\n  - {x_m: .nan, y_m: 2, radius_m: 3}\n"), {"map.yaml", "x_m", ".nan"});
  expectContains(mapError("obstacle: []\n"), {"map.yaml", "unknown key 'obstacle'", "did you mean 'obstacles'"});
  expectContains(mapError("name: only\n"), {"map.yaml", "missing key 'obstacles'"});
  expectContains(mapError(""), {"map.yaml", "empty obstacle map"});
  expectContains(mapError("obstacles: [\n"), {"map.yaml", "YAML syntax error"});
}

// A map's entry gives the centre at mission time t = 0 and the velocity, checked as in a scenario.
TEST(ObstacleMapFile, ReadsAndChecksAMovingObstaclesVelocity) {
  const auto map = parseObstacleMap("obstacles:\n  - {x_m: 1, y_m: 2, radius_m: 3, vx_mps: 100, vy_mps: -50}\n",
                                    "map.yaml");
  ASSERT_EQ(map.size(), 1u);
  EXPECT_EQ(map[0].vx_mps, 100);
  EXPECT_EQ(map[0].vy_mps, -50);
  EXPECT_EQ(map[0].centreAt(2.0).x(), 201);
  EXPECT_EQ(map[0].centreAt(2.0).y(), -98);
  expectContains(mapError("obstacles:\n  - {x_m: 1, y_m: 2, radius_m: 3, vx_mps: 400}\n"),
                 {"map.yaml", "obstacles[0].vx_mps", "400"});
  expectContains(mapError("obstacles:\n  - {x_m: 1, y_m: 2, radius_m: 3, vy_mps: -.inf}\n"),
                 {"map.yaml", "obstacles[0].vy_mps", "-.inf"});
  expectContains(mapError("obstacles:\n  - {x_m: 1, y_m: 2, radius_m: 3, vx_mps: -290, vy_mps: 100}\n"),
                 {"map.yaml", "obstacles[0].vy_mps", "hypot(vx_mps, vy_mps) <= 300"});
}

TEST(ObstacleUpdateSpec, ReadsStepAndFile) {
  const std::string path = tempFile("one.yaml", "obstacles:\n  - {x_m: 1, y_m: 2, radius_m: 3}\n");
  const ObstacleUpdate up = parseObstacleUpdate("7:" + path, 10);
  EXPECT_EQ(up.step, 7);
  EXPECT_EQ(up.file, path);
  ASSERT_EQ(up.obstacles.size(), 1u);
  std::remove(path.c_str());
}

TEST(ObstacleUpdateSpec, RefusesABadSpecNamingIt) {
  auto error = [](const std::string& spec) {
    try {
      parseObstacleUpdate(spec, 10);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  expectContains(error("map.yaml"), {"--obstacles-at 'map.yaml'", "expected STEP:FILE"});
  expectContains(error("x:map.yaml"), {"step 'x' is not an integer"});
  expectContains(error("10:map.yaml"), {"step 10 outside [0, 10)"});
  expectContains(error("-1:map.yaml"), {"step -1 outside [0, 10)"});
  expectContains(error("3:/nonexistent/map.yaml"), {"/nonexistent/map.yaml", "cannot open obstacle map file"});
}

TEST(ObstacleSchedule, TheMapInForceIsTheLastUpdateDueByTheStep) {
  // Given out of order; of the two for step 5 the later given wins.
  const ObstacleSchedule s({kA}, {{8, "c.yaml", {}}, {5, "b1.yaml", {kA, kB}}, {5, "b2.yaml", {kB}}});
  EXPECT_EQ(s.at(0).size(), 1u);
  EXPECT_EQ(s.at(4)[0].x_m, kA.x_m);
  ASSERT_EQ(s.at(5).size(), 1u);
  EXPECT_EQ(s.at(5)[0].x_m, kB.x_m);
  EXPECT_EQ(s.at(7)[0].x_m, kB.x_m);
  EXPECT_TRUE(s.at(8).empty());
  EXPECT_TRUE(s.at(1000).empty());
  const auto spans = s.spans(20);
  ASSERT_EQ(spans.size(), 4u);
  EXPECT_EQ(spans[0].source, "scenario");
  EXPECT_EQ(spans[0].from_step, 0);
  EXPECT_EQ(spans[0].to_step, 5);
  EXPECT_EQ(spans[1].source, "b1.yaml");
  EXPECT_EQ(spans[1].from_step, 5);
  EXPECT_EQ(spans[1].to_step, 5);  // replaced before it flew
  EXPECT_EQ(spans[2].source, "b2.yaml");
  EXPECT_EQ(spans[2].to_step, 8);
  EXPECT_EQ(spans[3].from_step, 8);
  EXPECT_EQ(spans[3].to_step, 20);
}

// Hand-computed: obstacle A (centre (0, 5000), R 500) is the scenario's; from step 5 the map is
// only B (centre (7000, 300), R 200). Rows inside A before step 5 count, rows inside A after it
// do not; a row inside B before step 5 does not, one after it does. At the samples (*_sampled):
// the rows jump, and the chords of the jumps would cross A and B in continuous time.
TEST_F(MetricsTest, EachRowIsJudgedAgainstTheMapInForceAtItsStep) {
  scenario_.obstacles = {kA};
  auto rs = quietRun(10);
  auto put = [&](std::int64_t step, int id, double x, double y) {
    for (auto& r : rs)
      if (r.step == step && r.id == id) r.state.x_m = x, r.state.y_m = y;
  };
  put(2, 1, 400, 5000);   // A in force: -100 m, an incursion
  put(7, 1, 0, 5000);     // A removed: no incursion
  put(8, 2, 100, 5000);   // A removed: no incursion
  put(3, 3, 7000, 300);   // B not yet in force: no incursion
  put(6, 3, 7000, 350);   // B in force: -150 m, an incursion
  const auto before = summary(rs);  // the scenario's map throughout
  EXPECT_EQ(before["obstacle_incursions_sampled"].get<int>(), 3);
  EXPECT_NEAR(before["min_obstacle_clearance_sampled_m"].get<double>(), -500.0, 1e-9);

  info_.obstacle_updates = {{5, "b.yaml", {kB}}};
  const auto s = summary(rs);
  EXPECT_EQ(s["obstacle_incursions_sampled"].get<int>(), 2);
  EXPECT_NEAR(s["min_obstacle_clearance_sampled_m"].get<double>(), -150.0, 1e-9);
  EXPECT_EQ(s["obstacle_count"].get<int>(), 1);  // the scenario's
  const auto& maps = s["obstacle_maps"];
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0]["source"], "scenario");
  EXPECT_EQ(maps[0]["from_step"], 0);
  EXPECT_EQ(maps[0]["to_step"], 5);
  EXPECT_EQ(maps[0]["obstacle_count"], 1);
  EXPECT_EQ(maps[0]["obstacle_incursions_sampled"], 1);
  EXPECT_NEAR(maps[0]["min_obstacle_clearance_sampled_m"].get<double>(), -100.0, 1e-9);
  EXPECT_EQ(maps[1]["source"], "b.yaml");
  EXPECT_EQ(maps[1]["from_step"], 5);
  EXPECT_EQ(maps[1]["to_step"], scenario_.steps());
  EXPECT_EQ(maps[1]["obstacle_incursions_sampled"], 1);
  EXPECT_NEAR(maps[1]["min_obstacle_clearance_sampled_m"].get<double>(), -150.0, 1e-9);
  EXPECT_EQ(maps[1]["obstacles"], nlohmann::json::parse(R"([{"x_m": 7000.0, "y_m": 300.0, "radius_m": 200.0}])"));
}

TEST_F(MetricsTest, AMapWithoutObstaclesHasNoClearance) {
  info_.obstacle_updates = {{0, "empty.yaml", {}}};
  const auto s = summary(quietRun(4));
  EXPECT_TRUE(s["min_obstacle_clearance_m"].is_null());
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 0);
  EXPECT_EQ(s["obstacle_maps"][0]["to_step"], 0);
  EXPECT_TRUE(s["obstacle_maps"][1]["min_obstacle_clearance_m"].is_null());
}

// The in-process run flies the map in force: every obstacle removed at step 0 is the run of
// the scenario without obstacles, bit for bit; removed at step k, the run of the scenario until k.
TEST_F(ScenarioTest, TheInProcessRunFliesTheMapInForce) {
  const Scenario with = parseScenario(yaml_, "with.yaml");
  Scenario without = with;
  without.obstacles.clear();
  auto fly = [](const Scenario& sc, std::vector<ObstacleUpdate> updates) {
    InProcessSimulation sim(sc, sc.delay, std::move(updates));
    while (!sim.done()) sim.step();
    return sim.records();
  };
  const auto plain = fly(without, {});
  const auto removed_at_0 = fly(with, {{0, "empty.yaml", {}}});
  const auto original = fly(with, {});
  const auto removed_at_20 = fly(with, {{20, "empty.yaml", {}}});
  ASSERT_EQ(plain.size(), removed_at_0.size());
  for (std::size_t i = 0; i < plain.size(); ++i) {
    EXPECT_EQ(plain[i].state.x_m, removed_at_0[i].state.x_m) << i;
    EXPECT_EQ(plain[i].state.y_m, removed_at_0[i].state.y_m) << i;
  }
  ASSERT_EQ(original.size(), removed_at_20.size());
  for (std::size_t i = 0; i < original.size() && original[i].step < 20; ++i)
    EXPECT_EQ(original[i].state.x_m, removed_at_20[i].state.x_m) << i;
}

}  // namespace
}  // namespace skein::test
