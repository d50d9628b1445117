// Scenario files: parsing (units, defaults, every optional key) and the shipped files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/expect_contains.hpp"
#include "support/scenario_fixture.hpp"

namespace skein::test {
namespace {

// The reference, obstacles and UAVs of the fixture's scenario (yaml_), in SI units.
void expectUnitTestGeometry(const Scenario& s) {
  EXPECT_DOUBLE_EQ(s.reference.x_m, 3000);
  EXPECT_DOUBLE_EQ(s.reference.y_m, 4000);
  EXPECT_DOUBLE_EQ(s.reference.heading_rad, kPi / 2);  // degrees in the file, radians inside
  EXPECT_DOUBLE_EQ(s.reference.speed_mps, 150);
  ASSERT_EQ(s.reference.turns.size(), 1u);
  EXPECT_DOUBLE_EQ(s.reference.turns[0].from_s, 10);
  EXPECT_DOUBLE_EQ(s.reference.turns[0].to_s, 15);
  EXPECT_DOUBLE_EQ(s.reference.turns[0].rate_radps, 0.02);  // already rad/s

  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(s.obstacles[0].x_m, 5000);
  EXPECT_DOUBLE_EQ(s.obstacles[0].y_m, 6000);
  EXPECT_DOUBLE_EQ(s.obstacles[0].radius_m, 1000);
  EXPECT_DOUBLE_EQ(s.obstacles[1].radius_m, 500);

  ASSERT_EQ(s.uavs.size(), 3u);
  EXPECT_EQ(s.uavs[0].id, 1);
  EXPECT_EQ(s.uavs[2].id, 3);
  EXPECT_DOUBLE_EQ(s.uavs[0].offset.right_m, 0);
  EXPECT_DOUBLE_EQ(s.uavs[0].offset.forward_m, 577);
  EXPECT_DOUBLE_EQ(s.uavs[1].offset.right_m, -250);
  EXPECT_DOUBLE_EQ(s.uavs[1].offset.forward_m, 144);
  EXPECT_DOUBLE_EQ(s.uavs[0].initial.heading_rad, kPi / 4);
  EXPECT_DOUBLE_EQ(s.uavs[1].initial.x_m, 1000);
  EXPECT_DOUBLE_EQ(s.uavs[1].initial.speed_mps, 120);
  EXPECT_DOUBLE_EQ(s.uavs[1].initial.roll_rad, degToRad(10));
  EXPECT_DOUBLE_EQ(s.uavs[2].initial.heading_rad, degToRad(-30));
  EXPECT_DOUBLE_EQ(s.uavs[2].initial.roll_rad, degToRad(-5));
}

// Every optional key of a scenario file, none at its default.
const char* const kEveryOptionalKey = R"(
formation_tolerance_m: 30
formation_hold_s: 10
delay: {min_steps: 1, max_steps: 3, drop_probability: 0.25, seed: 99}
random_init:
  behind_m: 1000
  ahead_m: 200
  half_width_m: 900
  heading_spread_deg: 10
  speed_min_mps: 140
  speed_max_mps: 160
  min_obstacle_clearance_m: 50
  max_attempts: 500
controller:
  vehicle: {speed_lag_s: 3.0, roll_lag_s: 0.5, gravity_mps2: 9.8}
  bounds: {speed_min_mps: 110, speed_max_mps: 190, roll_max_deg: 35,
           speed_rate_max_mps2: 10, roll_rate_max_degps: 15}
  weights: {q_position: 1, q_heading: 2, q_speed: 3, qn_position: 4, qn_heading: 5,
            qn_speed: 6, p_speed: 7, p_roll: 8}
  obstacle_penalty: {danger_distance_m: 1500, min_clearance_m: 80, weight_per_m: 0.1}
  inter_uav_penalty: {protection_radius_m: 150, collision_radius_m: 15, weight_per_m: 0.2}
  solver: {max_iterations: 50, max_time_s: 0.1, ftol_rel: 1e-6, xtol_rel: 1e-5,
           model_substeps: 3, plant_substeps: 6, analytic_gradients: false, warm_start: false}
  max_plan_age_steps: 4
)";

// The controller: section of kEveryOptionalKey, read.
void expectEveryControllerKey(const ControllerParams& c) {
  EXPECT_DOUBLE_EQ(c.vehicle.speed_lag_s, 3.0);
  EXPECT_DOUBLE_EQ(c.vehicle.roll_lag_s, 0.5);
  EXPECT_DOUBLE_EQ(c.vehicle.gravity_mps2, 9.8);
  EXPECT_DOUBLE_EQ(c.bounds.speed_min_mps, 110);
  EXPECT_DOUBLE_EQ(c.bounds.speed_max_mps, 190);
  EXPECT_DOUBLE_EQ(c.bounds.roll_max_rad, degToRad(35));
  EXPECT_DOUBLE_EQ(c.bounds.speed_rate_max_mps2, 10);
  EXPECT_DOUBLE_EQ(c.bounds.roll_rate_max_radps, degToRad(15));
  EXPECT_DOUBLE_EQ(c.weights.q_position, 1);
  EXPECT_DOUBLE_EQ(c.weights.q_heading, 2);
  EXPECT_DOUBLE_EQ(c.weights.q_speed, 3);
  EXPECT_DOUBLE_EQ(c.weights.qn_position, 4);
  EXPECT_DOUBLE_EQ(c.weights.qn_heading, 5);
  EXPECT_DOUBLE_EQ(c.weights.qn_speed, 6);
  EXPECT_DOUBLE_EQ(c.weights.p_speed, 7);
  EXPECT_DOUBLE_EQ(c.weights.p_roll, 8);
  EXPECT_DOUBLE_EQ(c.obstacle.danger_distance_m, 1500);
  EXPECT_DOUBLE_EQ(c.obstacle.min_clearance_m, 80);
  EXPECT_DOUBLE_EQ(c.obstacle.weight_per_m, 0.1);
  EXPECT_DOUBLE_EQ(c.inter_uav.protection_radius_m, 150);
  EXPECT_DOUBLE_EQ(c.inter_uav.collision_radius_m, 15);
  EXPECT_DOUBLE_EQ(c.inter_uav.weight_per_m, 0.2);
  EXPECT_EQ(c.solver.max_iterations, 50);
  EXPECT_DOUBLE_EQ(c.solver.max_time_s, 0.1);
  EXPECT_DOUBLE_EQ(c.solver.ftol_rel, 1e-6);
  EXPECT_DOUBLE_EQ(c.solver.xtol_rel, 1e-5);
  EXPECT_EQ(c.solver.model_substeps, 3);
  EXPECT_EQ(c.solver.plant_substeps, 6);
  EXPECT_FALSE(c.solver.analytic_gradients);
  EXPECT_FALSE(c.solver.warm_start);
  EXPECT_EQ(c.max_plan_age_steps, 4);
}

TEST_F(ScenarioTest, ValidScenarioParsesWithUnitsAndDefaults) {
  const Scenario s = parseScenario(yaml_, "test.yaml");
  const ControllerParams defaults;
  EXPECT_EQ(s.name, "unit_test");
  EXPECT_EQ(s.source_file, "test.yaml");
  EXPECT_DOUBLE_EQ(s.duration_s, 20);
  EXPECT_DOUBLE_EQ(s.dt_s, 0.5);
  EXPECT_EQ(s.steps(), 40);
  EXPECT_EQ(s.controller.horizon, 5);
  EXPECT_EQ(s.seed, 7u);

  ASSERT_NO_FATAL_FAILURE(expectUnitTestGeometry(s));

  // Controller: top-level horizon and dt copied in, given keys converted, the rest defaults.
  EXPECT_EQ(s.controller.horizon, 5);
  EXPECT_DOUBLE_EQ(s.controller.dt_s, 0.5);
  EXPECT_DOUBLE_EQ(s.controller.bounds.roll_max_rad, degToRad(25));
  EXPECT_DOUBLE_EQ(s.controller.bounds.speed_min_mps, defaults.bounds.speed_min_mps);
  EXPECT_DOUBLE_EQ(s.controller.bounds.roll_rate_max_radps, defaults.bounds.roll_rate_max_radps);
  EXPECT_DOUBLE_EQ(s.controller.weights.q_heading, 0.7);
  EXPECT_DOUBLE_EQ(s.controller.weights.q_position, defaults.weights.q_position);
  EXPECT_DOUBLE_EQ(s.controller.vehicle.speed_lag_s, defaults.vehicle.speed_lag_s);
  EXPECT_DOUBLE_EQ(s.controller.inter_uav.protection_radius_m,
                   defaults.inter_uav.protection_radius_m);
  EXPECT_EQ(s.controller.solver.max_iterations, defaults.solver.max_iterations);
  EXPECT_EQ(s.controller.solver.analytic_gradients, defaults.solver.analytic_gradients);
  EXPECT_EQ(s.controller.max_plan_age_steps, defaults.max_plan_age_steps);

  // Optional sections.
  EXPECT_EQ(s.delay.max_steps, 2);
  EXPECT_EQ(s.delay.min_steps, 0);
  EXPECT_DOUBLE_EQ(s.delay.drop_probability, 0);
  EXPECT_EQ(s.delay.seed, 7u);  // defaults to the top-level seed
  EXPECT_DOUBLE_EQ(s.formation_tolerance_m, 50);
  EXPECT_DOUBLE_EQ(s.formation_hold_s, 20);
  EXPECT_DOUBLE_EQ(s.random_init.behind_m, RandomInitParams{}.behind_m);
  EXPECT_EQ(s.random_init.max_attempts, RandomInitParams{}.max_attempts);
}

TEST_F(ScenarioTest, EveryOptionalKeyIsRead) {
  const std::string text = with("controller:\n  bounds: {roll_max_deg: 25}\n  weights: {q_heading: 0.7}\n"
                                "delay: {max_steps: 2}\n",
                                kEveryOptionalKey);
  const Scenario s = parseScenario(text, "test.yaml");
  EXPECT_DOUBLE_EQ(s.formation_tolerance_m, 30);
  EXPECT_DOUBLE_EQ(s.formation_hold_s, 10);
  EXPECT_EQ(s.delay.min_steps, 1);
  EXPECT_EQ(s.delay.max_steps, 3);
  EXPECT_DOUBLE_EQ(s.delay.drop_probability, 0.25);
  EXPECT_EQ(s.delay.seed, 99u);
  EXPECT_DOUBLE_EQ(s.random_init.behind_m, 1000);
  EXPECT_DOUBLE_EQ(s.random_init.ahead_m, 200);
  EXPECT_DOUBLE_EQ(s.random_init.half_width_m, 900);
  EXPECT_DOUBLE_EQ(s.random_init.heading_spread_deg, 10);  // stays in degrees, as in the header
  EXPECT_DOUBLE_EQ(s.random_init.speed_min_mps, 140);
  EXPECT_DOUBLE_EQ(s.random_init.speed_max_mps, 160);
  EXPECT_DOUBLE_EQ(s.random_init.min_obstacle_clearance_m, 50);
  EXPECT_EQ(s.random_init.max_attempts, 500);
  expectEveryControllerKey(s.controller);
}

TEST_F(ScenarioTest, EmptyOptionalSectionsMeanDefaults) {
  // An empty (null) `controller:` is allowed.
  const Scenario s = parseScenario(
      with("controller:\n  bounds: {roll_max_deg: 25}\n  weights: {q_heading: 0.7}\n",
           "controller:\n"),
      "test.yaml");
  EXPECT_DOUBLE_EQ(s.controller.bounds.roll_max_rad, ControllerParams{}.bounds.roll_max_rad);
  const Scenario t = parseScenario(with("turns:\n    - {from_s: 10, to_s: 15, rate_radps: 0.02}\n",
                                        "turns: []\n"),
                                   "test.yaml");
  EXPECT_TRUE(t.reference.turns.empty());
}

TEST_F(ScenarioTest, EveryShippedScenarioLoads) {
  if (!std::filesystem::is_directory(kScenarioDir)) GTEST_SKIP() << "no " << kScenarioDir;
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarioDir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++n;
    const std::string path = entry.path().string();
    try {
      const Scenario s = loadScenario(path);
      EXPECT_EQ(s.source_file, path);
      EXPECT_GE(s.steps(), 1);
      // Committed initial states follow the same rules as drawn ones (docs/paper.md: 2 d_D apart).
      for (std::size_t i = 0; i < s.uavs.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          const VehicleState& a = s.uavs[i].initial;
          const VehicleState& b = s.uavs[j].initial;
          EXPECT_GE(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m),
                    2 * s.controller.inter_uav.protection_radius_m)
              << path << ": uavs[" << j << "] and uavs[" << i << "]";
        }
      }
    } catch (const ScenarioError& e) {
      ADD_FAILURE() << e.what();
    }
  }
  if (n == 0) GTEST_SKIP() << "no scenario files yet";
}

TEST_F(ScenarioTest, LoadScenarioReadsAFileAndNamesItInErrors) {
  const std::string missing = "/nonexistent-skein-dir/no_such_scenario.yaml";
  try {
    loadScenario(missing);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(std::string(e.what()), missing);
  }

  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("skein_test_scenario_" + std::to_string(::getpid()) + ".yaml")).string();
  {
    std::ofstream out(path);
    out << with("radius_m: 500", "radius_m: -500");
  }
  try {
    loadScenario(path);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(std::string(e.what()), path + ": key 'obstacles[1].radius_m'");
  }
  {
    std::ofstream out(path);
    out << yaml_;
  }
  const Scenario s = loadScenario(path);
  EXPECT_EQ(s.source_file, path);
  EXPECT_EQ(s.uavs.size(), 3u);
  std::remove(path.c_str());

  // A directory is not a scenario file.
  EXPECT_THROW(loadScenario(std::filesystem::temp_directory_path().string()), ScenarioError);
}

}  // namespace
}  // namespace skein::test
