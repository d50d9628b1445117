// Scenario files: parsing, validation messages (file, key path, value, expectation), and the
// seeded draw of random initial states.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "skein/scenario.hpp"
#include "support/expect_contains.hpp"

namespace skein {
namespace {

// The shipped scenarios (may not exist yet while the project is being written).
const std::string kScenarioDir = std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios";
const std::string kPaperArrow = kScenarioDir + "/paper_arrow.yaml";

class ScenarioTest : public ::testing::Test {
 protected:
  // A small valid scenario in the geometry of the paper.
  std::string yaml_ = R"(
name: unit_test
duration_s: 20
dt_s: 0.5
horizon: 5
seed: 7
reference:
  x_m: 3000
  y_m: 4000
  heading_deg: 90
  speed_mps: 150
  turns:
    - {from_s: 10, to_s: 15, rate_radps: 0.02}
obstacles:
  - {x_m: 5000, y_m: 6000, radius_m: 1000}
  - {x_m: 3000, y_m: 2000, radius_m: 500}
uavs:
  - id: 1
    offset_m: [0, 577]
    initial: {x_m: 0, y_m: 0, heading_deg: 45, speed_mps: 150, roll_deg: 0}
  - id: 2
    offset_m: [-250, 144]
    initial: {x_m: 1000, y_m: 0, heading_deg: 90, speed_mps: 120, roll_deg: 10}
  - id: 3
    offset_m: [250, 144]
    initial: {x_m: 2000, y_m: 0, heading_deg: -30, speed_mps: 160, roll_deg: -5}
controller:
  bounds: {roll_max_deg: 25}
  weights: {q_heading: 0.7}
delay: {max_steps: 2}
)";

  // The fixture's text with `from` (which must occur) replaced by `to`.
  std::string with(const std::string& from, const std::string& to) const {
    return with(yaml_, from, to);
  }
  static std::string with(std::string text, const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << "fixture text has no '" << from << "'";
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
    return text;
  }

  // The message of the ScenarioError that parsing `text` throws ("" and a failure if none).
  static std::string errorOf(const std::string& text) {
    try {
      parseScenario(text, "test.yaml");
    } catch (const ScenarioError& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a ScenarioError: " << e.what();
      return e.what();
    }
    ADD_FAILURE() << "parsed without error";
    return "";
  }
};

TEST_F(ScenarioTest, ValidScenarioParsesWithUnitsAndDefaults) {
  const Scenario s = parseScenario(yaml_, "test.yaml");
  const ControllerParams defaults;
  EXPECT_EQ(s.name, "unit_test");
  EXPECT_EQ(s.source_file, "test.yaml");
  EXPECT_DOUBLE_EQ(s.duration_s, 20);
  EXPECT_DOUBLE_EQ(s.dt_s, 0.5);
  EXPECT_EQ(s.steps(), 40);
  EXPECT_EQ(s.horizon, 5);
  EXPECT_EQ(s.seed, 7u);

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
  const std::string text = with("controller:\n  bounds: {roll_max_deg: 25}\n  weights: {q_heading: 0.7}\ndelay: {max_steps: 2}\n", R"(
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
)");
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
  const ControllerParams& c = s.controller;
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

TEST_F(ScenarioTest, MissingKeyNamesTheFullPath) {
  const std::string msg = errorOf(with("  speed_mps: 150\n", ""));
  EXPECT_CONTAINS(msg, "test.yaml: ");
  EXPECT_CONTAINS(msg, "missing key 'reference.speed_mps'");

  EXPECT_CONTAINS(errorOf(with("name: unit_test\n", "")), "missing key 'name'");
  EXPECT_CONTAINS(errorOf(with(", roll_deg: -5}", "}")), "missing key 'uavs[2].initial.roll_deg'");
}

TEST_F(ScenarioTest, WrongTypeIsAnError) {
  std::string msg = errorOf(with("duration_s: 20", "duration_s: twenty"));
  EXPECT_CONTAINS(msg, "test.yaml: key 'duration_s': value 'twenty': expected a number");

  // A quoted number is a string.
  msg = errorOf(with("heading_deg: 90", "heading_deg: \"90\""));
  EXPECT_CONTAINS(msg, "key 'reference.heading_deg'");
  EXPECT_CONTAINS(msg, "expected a number");

  msg = errorOf(with("horizon: 5", "horizon: 5.5"));
  EXPECT_CONTAINS(msg, "key 'horizon': value '5.5': expected an integer in [1, 20]");

  msg = errorOf(with("obstacles:\n  - {x_m: 5000, y_m: 6000, radius_m: 1000}\n"
                     "  - {x_m: 3000, y_m: 2000, radius_m: 500}\n",
                     "obstacles: 3\n"));
  EXPECT_CONTAINS(msg, "key 'obstacles': value '3': expected a list");
  msg = errorOf(with("delay: {max_steps: 2}", "delay: [2]"));
  EXPECT_CONTAINS(msg, "key 'delay': value '[2]': expected a map");
  msg = errorOf(with("offset_m: [0, 577]", "offset_m: 577"));
  EXPECT_CONTAINS(msg, "key 'uavs[0].offset_m': value '577': expected a list");
  msg = errorOf(with("offset_m: [0, 577]", "offset_m: [0, 577, 3]"));
  EXPECT_CONTAINS(msg, "expected a list of exactly 2 numbers");
  msg = errorOf(with("offset_m: [0, 577]", "offset_m: [0, x]"));
  EXPECT_CONTAINS(msg, "key 'uavs[0].offset_m[1]': value 'x': expected a number");
  msg = errorOf(with("delay: {max_steps: 2}", "controller2: 1"));
  EXPECT_CONTAINS(msg, "unknown key 'controller2'");
}

TEST_F(ScenarioTest, NegativeRadiusNamesKeyAndValue) {
  const std::string msg = errorOf(with("radius_m: 1000", "radius_m: -3"));
  EXPECT_CONTAINS(msg, "test.yaml: key 'obstacles[0].radius_m': value '-3'");
  EXPECT_CONTAINS(msg, "expected a number > 0");
}

TEST_F(ScenarioTest, TwoUavsWithOneIdIsAnError) {
  const std::string msg = errorOf(with("  - id: 3\n", "  - id: 1\n"));
  EXPECT_CONTAINS(msg, "key 'uavs[2].id'");
  EXPECT_CONTAINS(msg, "two UAVs with id 1");
  EXPECT_CONTAINS(errorOf(with("  - id: 3\n", "  - id: -1\n")),
              "key 'uavs[2].id': value '-1': expected an integer >= 0");
}

TEST_F(ScenarioTest, UnknownKeyIsAnError) {
  std::string msg = errorOf(with("obstacles:\n", "obstacels:\n"));
  EXPECT_CONTAINS(msg, "test.yaml: unknown key 'obstacels'");
  EXPECT_CONTAINS(msg, "did you mean 'obstacles'");
  msg = errorOf(with("roll_max_deg: 25", "roll_max_dg: 25"));
  EXPECT_CONTAINS(msg, "unknown key 'controller.bounds.roll_max_dg'");
  msg = errorOf(with("rate_radps: 0.02}", "rate_radps: 0.02, rate_degps: 1}"));
  EXPECT_CONTAINS(msg, "unknown key 'reference.turns[0].rate_degps'");
  msg = errorOf(with("duration_s: 20\n", "duration_s: 20\nduration_s: 30\n"));
  EXPECT_CONTAINS(msg, "duplicate key 'duration_s'");
}

TEST_F(ScenarioTest, NonFiniteValuesAreRejected) {
  for (const char* v : {".nan", "nan", ".NaN", ".inf", "-.inf", "inf", "1e999"}) {
    const std::string msg = errorOf(with("  x_m: 3000\n", std::string("  x_m: ") + v + "\n"));
    EXPECT_CONTAINS(msg, "key 'reference.x_m': value '" + std::string(v) + "'") << v;
    EXPECT_CONTAINS(msg, "expected a finite number") << v;
  }
  EXPECT_CONTAINS(errorOf(with("q_heading: 0.7", "q_heading: .nan")),
              "key 'controller.weights.q_heading': value '.nan': expected a finite number");
}

TEST_F(ScenarioTest, InitialStateMustBeFlyable) {
  std::string msg = errorOf(with("speed_mps: 120", "speed_mps: 90"));
  EXPECT_CONTAINS(msg, "key 'uavs[1].initial.speed_mps': value '90': "
                             "expected a number in [100, 200]");
  // The bounds are the controller's, after its overrides.
  msg = errorOf(with("bounds: {roll_max_deg: 25}", "bounds: {roll_max_deg: 25, speed_min_mps: 130}"));
  EXPECT_CONTAINS(msg, "key 'uavs[1].initial.speed_mps': value '120': "
                             "expected a number in [130, 200]");
  msg = errorOf(with("roll_deg: 10", "roll_deg: 26"));
  EXPECT_CONTAINS(msg, "key 'uavs[1].initial.roll_deg': value '26': "
                             "expected a number in [-25, 25]");
  EXPECT_NO_THROW(parseScenario(with("roll_deg: 10", "roll_deg: -25"), "test.yaml"));
  // Inside an obstacle.
  msg = errorOf(with("{x_m: 1000, y_m: 0,", "{x_m: 5100, y_m: 6100,"));
  EXPECT_CONTAINS(msg, "key 'uavs[1].initial'");
  EXPECT_CONTAINS(msg, "inside obstacles[0]");
}

TEST_F(ScenarioTest, TurnsMustBeOrderedIntervalsThatDoNotOverlap) {
  std::string msg = errorOf(with("    - {from_s: 10, to_s: 15, rate_radps: 0.02}\n",
                                 "    - {from_s: 10, to_s: 15, rate_radps: 0.02}\n"
                                 "    - {from_s: 12, to_s: 18, rate_radps: -0.01}\n"));
  EXPECT_CONTAINS(msg, "key 'reference.turns[1].from_s': value '12'");
  EXPECT_CONTAINS(msg, "overlap");
  msg = errorOf(with("to_s: 15", "to_s: 10"));
  EXPECT_CONTAINS(msg, "key 'reference.turns[0].to_s': value '10': expected a number > from_s (10)");
  // Touching segments ((from, to] intervals) are fine, and are stored in time order.
  const Scenario s = parseScenario(with("    - {from_s: 10, to_s: 15, rate_radps: 0.02}\n",
                                        "    - {from_s: 15, to_s: 18, rate_radps: -0.01}\n"
                                        "    - {from_s: 10, to_s: 15, rate_radps: 0.02}\n"),
                                   "test.yaml");
  ASSERT_EQ(s.reference.turns.size(), 2u);
  EXPECT_DOUBLE_EQ(s.reference.turns[0].from_s, 10);
  EXPECT_DOUBLE_EQ(s.reference.turns[1].from_s, 15);
}

TEST_F(ScenarioTest, OtherRangeChecks) {
  EXPECT_CONTAINS(errorOf(with("dt_s: 0.5", "dt_s: 0")), "key 'dt_s': value '0': expected a number > 0");
  EXPECT_CONTAINS(errorOf(with("horizon: 5", "horizon: 21")), "expected an integer in [1, 20]");
  EXPECT_CONTAINS(errorOf(with("duration_s: 20", "duration_s: 20.2")), "key 'duration_s'");
  EXPECT_CONTAINS(errorOf(with("delay: {max_steps: 2}", "delay: {max_steps: 2, min_steps: 3}")),
              "key 'delay.min_steps': value '3': expected an integer >= 0 and <= max_steps (2)");
  EXPECT_CONTAINS(errorOf(with("delay: {max_steps: 2}", "delay: {drop_probability: 1.5}")),
              "expected a number in [0, 1]");
  EXPECT_CONTAINS(errorOf(with("seed: 7", "seed: -7")), "key 'seed': value '-7': expected a non-negative integer");
  EXPECT_CONTAINS(errorOf(with("speed_mps: 150\n", "speed_mps: 250\n")),
              "key 'reference.speed_mps': value '250'");
  EXPECT_CONTAINS(errorOf(with("bounds: {roll_max_deg: 25}", "bounds: {roll_max_deg: 25, speed_max_mps: 90}")),
              "key 'controller.bounds.speed_max_mps': value '90': expected a number > speed_min_mps (100)");
  EXPECT_CONTAINS(errorOf(with("weights: {q_heading: 0.7}", "weights: {q_heading: -0.7}")),
              "key 'controller.weights.q_heading': value '-0.7': expected a number >= 0");
  EXPECT_CONTAINS(errorOf(with("weights: {q_heading: 0.7}", "solver: {warm_start: maybe}")),
              "key 'controller.solver.warm_start': value 'maybe': expected a boolean");
  EXPECT_CONTAINS(errorOf(with("name: unit_test", "name: ''")), "key 'name'");
  EXPECT_CONTAINS(errorOf(with("  - id: 1\n", "  - idd: 1\n")), "unknown key 'uavs[0].idd'");
  EXPECT_CONTAINS(errorOf("uavs: []\n"), "missing key 'name'");
  EXPECT_CONTAINS(errorOf(""), "test.yaml: empty scenario");
  EXPECT_CONTAINS(errorOf("- 1\n- 2\n"), "expected a map");
  EXPECT_CONTAINS(errorOf("name: [unclosed\n"), "test.yaml: YAML syntax error");
}

TEST_F(ScenarioTest, UavCountIsLimited) {
  std::string text = yaml_.substr(0, yaml_.find("uavs:\n")) + "uavs:\n";
  EXPECT_CONTAINS(errorOf(text + "controller: {}\n"), "key 'uavs'");
  // 65 UAVs on a line, 500 m apart.
  for (int i = 0; i < 65; ++i) {
    text += "  - {id: " + std::to_string(i) + ", offset_m: [0, 0], initial: {x_m: " +
            std::to_string(-500 * i) + ", y_m: 0, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n";
  }
  EXPECT_CONTAINS(errorOf(text), "expected a list of 1 to 64 UAVs");
}

void expectValidDraw(const Scenario& s, const std::vector<VehicleState>& states) {
  ASSERT_EQ(states.size(), s.uavs.size());
  const RandomInitParams& ri = s.random_init;
  const double sep = 2 * s.controller.inter_uav.protection_radius_m;
  const double psi = s.reference.heading_rad;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const VehicleState& a = states[i];
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_GE(std::hypot(a.x_m - states[j].x_m, a.y_m - states[j].y_m), sep) << i << "," << j;
    }
    for (const Obstacle& o : s.obstacles) {
      EXPECT_GE(std::hypot(a.x_m - o.x_m, a.y_m - o.y_m) - o.radius_m,
                ri.min_obstacle_clearance_m);
    }
    // Inside the box, in the reference frame (forward f = (sin, cos), right r = (cos, -sin)).
    const double dx = a.x_m - s.reference.x_m, dy = a.y_m - s.reference.y_m;
    const double along = dx * std::sin(psi) + dy * std::cos(psi);
    const double across = dx * std::cos(psi) - dy * std::sin(psi);
    EXPECT_GE(along, -ri.behind_m - 1e-6);
    EXPECT_LE(along, ri.ahead_m + 1e-6);
    EXPECT_LE(std::abs(across), ri.half_width_m + 1e-6);
    EXPECT_LE(std::abs(a.heading_rad - psi), degToRad(ri.heading_spread_deg) + 1e-12);
    EXPECT_GE(a.speed_mps, std::max(ri.speed_min_mps, s.controller.bounds.speed_min_mps));
    EXPECT_LE(a.speed_mps, std::min(ri.speed_max_mps, s.controller.bounds.speed_max_mps));
    EXPECT_EQ(a.roll_rad, 0);
  }
}

bool sameStates(const std::vector<VehicleState>& a, const std::vector<VehicleState>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].x_m != b[i].x_m || a[i].y_m != b[i].y_m || a[i].heading_rad != b[i].heading_rad ||
        a[i].speed_mps != b[i].speed_mps || a[i].roll_rad != b[i].roll_rad) {
      return false;
    }
  }
  return true;
}

TEST_F(ScenarioTest, DrawInitialStatesIsDeterministicAndValid) {
  const Scenario s = parseScenario(yaml_, "test.yaml");
  const auto a = drawInitialStates(s, 42);
  const auto b = drawInitialStates(s, 42);
  const auto c = drawInitialStates(s, 43);
  EXPECT_TRUE(sameStates(a, b));
  EXPECT_FALSE(sameStates(a, c));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    expectValidDraw(s, drawInitialStates(s, seed));
  }
}

TEST_F(ScenarioTest, DrawInitialStatesIsPlatformIndependent) {
  // The draw uses mt19937_64 (fully specified by the standard) and the 53-bit mapping, never
  // std::uniform_real_distribution. Seed 1, first UAV, first attempt: the position it gives is
  // recomputed here from the raw generator, so a change of the algorithm is noticed.
  const Scenario s = parseScenario(yaml_, "test.yaml");
  std::mt19937_64 rng(1);
  const double u0 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double u1 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double along = -s.random_init.behind_m + (s.random_init.ahead_m + s.random_init.behind_m) * u0;
  const double across = -s.random_init.half_width_m + 2 * s.random_init.half_width_m * u1;
  const auto states = drawInitialStates(s, 1);
  // heading 90 deg: forward is +x, right is -y.
  const double x = s.reference.x_m + along, y = s.reference.y_m - across;
  const bool clear = std::hypot(x - 5000, y - 6000) - 1000 >= s.random_init.min_obstacle_clearance_m &&
                     std::hypot(x - 3000, y - 2000) - 500 >= s.random_init.min_obstacle_clearance_m;
  if (clear) {  // the first attempt was accepted; slot assignment may give it to any UAV
    bool found = false;
    for (const auto& st : states)
      found = found || (std::abs(st.x_m - x) < 1e-9 && std::abs(st.y_m - y) < 1e-9);
    EXPECT_TRUE(found) << "first draw (" << x << ", " << y << ") not among the states";
  }
  // The standard pins the 10000th output of mt19937_64 seeded with the default seed.
  std::mt19937_64 ref;
  ref.discard(9999);
  EXPECT_EQ(ref(), 9981545732273789042ull);
}

TEST_F(ScenarioTest, DrawInitialStatesFailsWhenTheBoxIsTooSmall) {
  const std::string text = with("delay: {max_steps: 2}\n",
                                "random_init: {behind_m: 100, ahead_m: 100, half_width_m: 100, "
                                "max_attempts: 50}\n");
  const Scenario s = parseScenario(text, "small.yaml");
  try {
    drawInitialStates(s, 1);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "small.yaml");
    EXPECT_CONTAINS(std::string(e.what()), "50 attempts");
  }
}

TEST_F(ScenarioTest, DrawInitialStatesOnShippedPaperArrow) {
  if (!std::filesystem::exists(kPaperArrow)) GTEST_SKIP() << kPaperArrow << " not shipped yet";
  const Scenario s = loadScenario(kPaperArrow);
  EXPECT_EQ(s.uavs.size(), 5u);
  EXPECT_TRUE(sameStates(drawInitialStates(s, 5), drawInitialStates(s, 5)));
  EXPECT_FALSE(sameStates(drawInitialStates(s, 5), drawInitialStates(s, 6)));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    expectValidDraw(s, drawInitialStates(s, seed));
  }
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
      // Committed initial states follow the same rules as drawn ones (SPEC: 2 d_D apart).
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
}  // namespace skein
