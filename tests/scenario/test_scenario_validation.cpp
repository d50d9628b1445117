// Scenario validation: each message names the file, the key path, the value and what was
// expected.
#include <gtest/gtest.h>

#include <string>

#include "support/expect_contains.hpp"
#include "support/scenario_fixture.hpp"

namespace skein::test {
namespace {

using ScenarioValidation = ScenarioTest;

TEST_F(ScenarioValidation, MissingKeyNamesTheFullPath) {
  const std::string msg = errorOf(with("  speed_mps: 150\n", ""));
  EXPECT_CONTAINS(msg, "test.yaml: ");
  EXPECT_CONTAINS(msg, "missing key 'reference.speed_mps'");

  EXPECT_CONTAINS(errorOf(with("name: unit_test\n", "")), "missing key 'name'");
  EXPECT_CONTAINS(errorOf(with(", roll_deg: -5}", "}")), "missing key 'uavs[2].initial.roll_deg'");
}

TEST_F(ScenarioValidation, ARunTooLongToHoldIsRefusedBeforeItFlies) {
  // 2e7 s of 0.5 s periods for 3 UAVs: 1.2e8 UAV-steps, which aborted with bad_alloc.
  const std::string msg = errorOf(with("duration_s: 20", "duration_s: 2e7"));
  EXPECT_CONTAINS(msg, "test.yaml: key 'duration_s': value '2e7': expected at most 2000000 UAV-steps");
  EXPECT_CONTAINS(msg, "times 3 UAVs");
  // At the bound it loads: 666 666 periods (333 333 s) of 3 UAVs.
  EXPECT_EQ(parseScenario(with("duration_s: 20", "duration_s: 333333"), "test.yaml").steps(), 666666);
  EXPECT_CONTAINS(errorOf(with("duration_s: 20", "duration_s: 333334")), "UAV-steps");
}

TEST_F(ScenarioValidation, WrongTypeIsAnError) {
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

// vx_mps, vy_mps: optional (0), finite, each within 300 m/s and so the speed.
TEST_F(ScenarioValidation, ObstacleVelocityIsReadAndChecked) {
  const std::string entry = "{x_m: 3000, y_m: 2000, radius_m: 500}";
  EXPECT_FALSE(parseScenario(yaml_, "test.yaml").obstacles[1].moving());
  const Scenario s = parseScenario(with(entry, "{x_m: 3000, y_m: 2000, radius_m: 500, vx_mps: -100, vy_mps: 12.5}"),
                                   "test.yaml");
  EXPECT_EQ(s.obstacles[1].x_m, 3000);  // the centre at t = 0
  EXPECT_EQ(s.obstacles[1].vx_mps, -100);
  EXPECT_EQ(s.obstacles[1].vy_mps, 12.5);
  EXPECT_EQ(s.obstacles[0].vx_mps, 0);
  EXPECT_EQ(parseScenario(with(entry, "{x_m: 3000, y_m: 2000, radius_m: 500, vy_mps: 300}"), "test.yaml")
                .obstacles[1].vy_mps, 300);
  struct Case {
    const char* entry;
    const char* expected;
  };
  const Case cases[] = {
      {"{x_m: 3000, y_m: 2000, radius_m: 500, vx_mps: 301}", "key 'obstacles[1].vx_mps': value '301'"},
      {"{x_m: 3000, y_m: 2000, radius_m: 500, vy_mps: -1e9}", "key 'obstacles[1].vy_mps': value '-1e9'"},
      {"{x_m: 3000, y_m: 2000, radius_m: 500, vx_mps: .nan}", "key 'obstacles[1].vx_mps': value '.nan'"},
      {"{x_m: 3000, y_m: 2000, radius_m: 500, vy_mps: .inf}", "key 'obstacles[1].vy_mps': value '.inf'"},
      {"{x_m: 3000, y_m: 2000, radius_m: 500, vx_mps: fast}", "key 'obstacles[1].vx_mps': value 'fast'"},
      {"{x_m: 3000, y_m: 2000, radius_m: 500, vx_mps: 250, vy_mps: 250}",
       "key 'obstacles[1].vy_mps': value '250': expected a speed hypot(vx_mps, vy_mps) <= 300 m/s"},
      {"{x_m: 3000, y_m: 2000, radius_m: 500, v_mps: 3}", "unknown key 'obstacles[1].v_mps'"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorOf(with(entry, c.entry));
    EXPECT_CONTAINS(msg, "test.yaml: ");
    EXPECT_CONTAINS(msg, c.expected);
  }
}

TEST_F(ScenarioValidation, DisturbanceIsReadAndChecked) {
  EXPECT_FALSE(parseScenario(yaml_, "test.yaml").disturbance.any());
  const Scenario s = parseScenario(
      yaml_ + "disturbance: {wind_mps: 15, wind_from_deg: 270, turbulence: moderate, "
              "position_noise_m: 2, heading_noise_deg: 0.5, speed_noise_mps: 0.3, tau_v_s: 4, "
              "tau_gamma_s: 0.9}\n",
      "test.yaml");
  const DisturbanceParams& d = s.disturbance;
  EXPECT_EQ(d.wind_mps, 15);
  EXPECT_EQ(d.wind_from_deg, 270);
  EXPECT_EQ(d.turbulence, Turbulence::kModerate);
  EXPECT_EQ(d.position_noise_m, 2);
  EXPECT_EQ(d.tau_gamma_s, 0.9);
  EXPECT_EQ(d.seed, s.seed);  // the scenario's seed unless given
  struct Case {
    const char* section;
    const char* expected;
  };
  const Case cases[] = {
      {"{turbulence: gusty}",
       "key 'disturbance.turbulence': value 'gusty': expected one of none, light, moderate, severe"},
      {"{wind_mps: 80}", "key 'disturbance.wind_mps': value '80'"},
      {"{wind_mps: .nan}", "key 'disturbance.wind_mps': value '.nan'"},
      {"{position_noise_m: -1}", "key 'disturbance.position_noise_m': value '-1'"},
      {"{tau_v_s: 100}", "key 'disturbance.tau_v_s': value '100'"},
      {"{gusts: 3}", "unknown key 'disturbance.gusts'"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorOf(yaml_ + "disturbance: " + c.section + "\n");
    EXPECT_CONTAINS(msg, "test.yaml: ");
    EXPECT_CONTAINS(msg, c.expected);
  }
}

TEST_F(ScenarioValidation, NegativeRadiusNamesKeyAndValue) {
  const std::string msg = errorOf(with("radius_m: 1000", "radius_m: -3"));
  EXPECT_CONTAINS(msg, "test.yaml: key 'obstacles[0].radius_m': value '-3'");
  EXPECT_CONTAINS(msg, "expected a number in (0, 100000]");
}

TEST_F(ScenarioValidation, TwoUavsWithOneIdIsAnError) {
  const std::string msg = errorOf(with("  - id: 3\n", "  - id: 1\n"));
  EXPECT_CONTAINS(msg, "key 'uavs[2].id'");
  EXPECT_CONTAINS(msg, "two UAVs with id 1");
  EXPECT_CONTAINS(errorOf(with("  - id: 3\n", "  - id: -1\n")),
              "key 'uavs[2].id': value '-1': expected an integer >= 0");
}

// Further formations: `groups` entries each with a reference (read like `reference`), and a
// UAV's `group` naming one of them; slots of two groups are in two frames, so they may coincide.
TEST_F(ScenarioValidation, FormationGroupsAreReadAndAGroupOutOfRangeIsNamed) {
  const std::string groups =
      "groups:\n  - reference: {x_m: 20000, y_m: 4000, heading_deg: 270, speed_mps: 150}\nuavs:\n";
  const std::string two = with("uavs:\n", groups);
  const Scenario sc = parseScenario(with(two, "  - id: 3\n    offset_m: [250, 144]\n",
                                         "  - id: 3\n    group: 1\n    offset_m: [0, 577]\n"),
                                    "test.yaml");
  ASSERT_EQ(sc.groups(), 2);
  EXPECT_DOUBLE_EQ(sc.referenceOf(1).x_m, 20000);
  EXPECT_DOUBLE_EQ(sc.referenceOf(1).heading_rad, 3 * kPi / 2);
  EXPECT_EQ(sc.uavs[2].group, 1);
  EXPECT_EQ(sc.uavs[0].group, 0);  // the default
  EXPECT_CONTAINS(errorOf(with(two, "  - id: 3\n", "  - id: 3\n    group: 2\n")),
                  "key 'uavs[2].group': value '2': expected an integer in [0, 1]");
  EXPECT_CONTAINS(errorOf(with("  - id: 3\n", "  - id: 3\n    group: 1\n")),
                  "key 'uavs[2].group': value '1': expected an integer in [0, 0]");
  EXPECT_CONTAINS(errorOf(with(two, "heading_deg: 270, speed_mps: 150", "heading_deg: 270")),
                  "missing key 'groups[0].reference.speed_mps'");
  EXPECT_CONTAINS(errorOf(with(two, "  - reference:", "  - referense:")), "unknown key 'groups[0].referense'");
  // One group's slots must still be apart.
  EXPECT_CONTAINS(errorOf(with("offset_m: [250, 144]", "offset_m: [0, 577]")), "key 'uavs[2].offset_m'");
}

TEST_F(ScenarioValidation, UnknownKeyIsAnError) {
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

TEST_F(ScenarioValidation, NonFiniteValuesAreRejected) {
  for (const char* v : {".nan", "nan", ".NaN", ".inf", "-.inf", "inf", "1e999"}) {
    const std::string msg = errorOf(with("  x_m: 3000\n", std::string("  x_m: ") + v + "\n"));
    EXPECT_CONTAINS(msg, "key 'reference.x_m': value '" + std::string(v) + "'") << v;
    EXPECT_CONTAINS(msg, "expected a finite number") << v;
  }
  EXPECT_CONTAINS(errorOf(with("q_heading: 0.7", "q_heading: .nan")),
              "key 'controller.weights.q_heading': value '.nan': expected a finite number");
}

TEST_F(ScenarioValidation, InitialStateMustBeFlyable) {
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

TEST_F(ScenarioValidation, TurnsMustBeOrderedIntervalsThatDoNotOverlap) {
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

TEST_F(ScenarioValidation, OtherRangeChecks) {
  EXPECT_CONTAINS(errorOf(with("dt_s: 0.5", "dt_s: 0")), "key 'dt_s': value '0': expected a number in [0.01, 10]");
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
              "key 'controller.weights.q_heading': value '-0.7': expected a number in [0, 1000000]");
  EXPECT_CONTAINS(errorOf(with("weights: {q_heading: 0.7}", "solver: {warm_start: maybe}")),
              "key 'controller.solver.warm_start': value 'maybe': expected a boolean");
  EXPECT_CONTAINS(errorOf(with("name: unit_test", "name: ''")), "key 'name'");
  EXPECT_CONTAINS(errorOf(with("  - id: 1\n", "  - idd: 1\n")), "unknown key 'uavs[0].idd'");
  EXPECT_CONTAINS(errorOf("uavs: []\n"), "missing key 'name'");
  EXPECT_CONTAINS(errorOf(""), "test.yaml: empty scenario");
  EXPECT_CONTAINS(errorOf("- 1\n- 2\n"), "expected a map");
  EXPECT_CONTAINS(errorOf("name: [unclosed\n"), "test.yaml: YAML syntax error");
}

TEST_F(ScenarioValidation, UavCountIsLimited) {
  std::string text = yaml_.substr(0, yaml_.find("uavs:\n")) + "uavs:\n";
  EXPECT_CONTAINS(errorOf(text + "controller: {}\n"), "key 'uavs'");
  // 129 UAVs on a line, 500 m apart.
  for (int i = 0; i < 129; ++i) {
    text += "  - {id: " + std::to_string(i) + ", offset_m: [0, 0], initial: {x_m: " +
            std::to_string(-500 * i) + ", y_m: 0, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n";
  }
  EXPECT_CONTAINS(errorOf(text), "expected a list of 1 to 128 UAVs");
}

// Issue 32: what a scenario file is. One YAML document, no tags outside YAML's core schema, and
// at most 16 MB: /dev/zero is refused at once, not read into memory whole.
TEST_F(ScenarioValidation, OneDocumentNoUnknownTagsAndABoundedSize) {
  EXPECT_CONTAINS(errorOf(yaml_ + "---\nname: second\n"), "test.yaml: 2 YAML documents (separated by ---): expected one");
  EXPECT_CONTAINS(errorOf(with("delay: {max_steps: 2}", "delay: !include delay.yaml")),
                  "test.yaml: unknown YAML tag '!include'");
  EXPECT_CONTAINS(errorOf(with("delay: {max_steps: 2}", "delay: {max_steps: !!python/int 2}")),
                  "unknown YAML tag 'tag:yaml.org,2002:python/int'");
  EXPECT_NO_THROW(parseScenario(with("delay: {max_steps: 2}", "delay: {max_steps: !!int 2}"), "test.yaml"));
  try {
    loadScenario("/dev/zero");
    ADD_FAILURE() << "/dev/zero loaded";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(e.what(), "/dev/zero: more than 16 MB: not a scenario file");
  }
}

}  // namespace
}  // namespace skein::test
