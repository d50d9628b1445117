// The table of controller parameters (params_table.hpp) against what it drives: the scenario
// loader and validate() enforce one range per parameter, the ranges are the ones the
// system honours, and docs/scenarios.md lists the table.
#include <gtest/gtest.h>

#include <string>

#include "skein/controller/params_table.hpp"
#include "skein/scenario/scenario.hpp"
#include "support/expect_contains.hpp"
#include "support/doc_section.hpp"

namespace skein {
namespace {

class ParamsTableTest : public ::testing::Test {
 protected:
  // A valid scenario without a controller section; `extra` is appended (a controller or
  // delay section).
  static std::string scenario(const std::string& extra, const std::string& horizon = "5",
                              const std::string& dt_s = "0.5") {
    return "name: params\nduration_s: 10\ndt_s: " + dt_s + "\nhorizon: " + horizon + R"(
reference: {x_m: 0, y_m: 0, heading_deg: 0, speed_mps: 150}
uavs:
  - {id: 1, offset_m: [0, 0], initial: {x_m: 0, y_m: 0, heading_deg: 0, speed_mps: 150, roll_deg: 0}}
)" + extra;
  }
  // The scenario with one parameter of the controller section set to `value`.
  static std::string withParam(const ParamSpec& s, const std::string& value) {
    const std::string key = s.key;
    if (key == "horizon") return scenario("", value);
    if (key == "dt_s") return scenario("", "5", value);
    const std::string rest = key.substr(std::string("controller.").size());
    const std::size_t dot = rest.find('.');
    if (dot == std::string::npos) return scenario("controller:\n  " + rest + ": " + value + "\n");
    return scenario("controller:\n  " + rest.substr(0, dot) + ":\n    " + rest.substr(dot + 1) +
                    ": " + value + "\n");
  }
  static std::string errorOf(const std::string& text) {
    try {
      parseScenario(text, "test.yaml");
    } catch (const ScenarioError& e) {
      return e.what();
    }
    ADD_FAILURE() << "parsed without error:\n" << text;
    return "";
  }
};

TEST_F(ParamsTableTest, EveryParameterHasOneEntryAndItsKeyLoads) {
  for (const ParamSpec& s : kControllerParams) {
    EXPECT_EQ(findParam(s.key), &s) << s.key;
    if (s.floor.key != nullptr) EXPECT_NE(findParam(s.floor.key), nullptr) << s.key;
    EXPECT_EQ(s.choices != nullptr, s.kind == ParamKind::kChoice) << s.key;
  }
  // The defaults written out load as the defaults (same keys, same units).
  const ControllerParams defaults;
  for (const ParamSpec& s : kControllerParams) {
    std::string text;
    if (s.kind == ParamKind::kChoice) text = s.choices[static_cast<int>(s.get(defaults))];
    else if (s.kind == ParamKind::kBoolean) text = s.get(defaults) != 0 ? "true" : "false";
    else text = formatNumber(s.fileValue(defaults));
    const Scenario sc = parseScenario(withParam(s, text), "test.yaml");
    EXPECT_NEAR(s.get(sc.controller), s.get(defaults), 1e-12 * std::abs(s.get(defaults))) << s.key;
  }
}

// For every bound of every parameter: a value just outside is rejected by the loader (at its
// line) and by validate(), both naming the key and the same range.
TEST_F(ParamsTableTest, LoaderAndValidateEnforceTheSameRange) {
  int checked = 0;
  for (const ParamSpec& s : kControllerParams) {
    if (s.kind == ParamKind::kBoolean || s.kind == ParamKind::kChoice) continue;
    const double step = s.kind == ParamKind::kInteger ? 1 : 0.5;
    for (const bool upper : {false, true}) {
      const double bound = upper ? s.range.hi : s.range.lo;
      if (!std::isfinite(bound)) continue;
      const bool open = upper ? s.range.hi_open : s.range.lo_open;
      const double outside = open ? bound : bound + (upper ? step : -step);
      const std::string value = formatNumber(outside);
      const std::string range = s.range.describe(s.kind == ParamKind::kInteger ? "an integer" : "a number");
      const std::string loaded = errorOf(withParam(s, value));
      EXPECT_CONTAINS(loaded, std::string("key '") + s.key + "': value '" + value + "': " + range);
      EXPECT_CONTAINS(loaded, "(line");
      ControllerParams p;
      s.set(p, s.kind == ParamKind::kDegrees ? degToRad(outside) : outside);
      EXPECT_CONTAINS(validate(p), std::string("key '") + s.key + "': value '" + value + "': " + range);
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
}

TEST_F(ParamsTableTest, RollBoundIsBelowEightyDegrees) {
  // tan(roll) in the turn rate grows without bound towards 90 deg: 80 for the loader too.
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  bounds: {roll_max_deg: 85}\n")),
                  "test.yaml: key 'controller.bounds.roll_max_deg': value '85': expected a number "
                  "in (0, 80) (line 9)");
  EXPECT_NO_THROW(parseScenario(scenario("controller:\n  bounds: {roll_max_deg: 79.5}\n"), "t"));
}

TEST_F(ParamsTableTest, ModelSubstepsAreBoundedByTheAdjointTape) {
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  solver: {model_substeps: 51, plant_substeps: 60}\n")),
                  "key 'controller.solver.model_substeps': value '51': expected an integer in [1, 50] (line 9)");
  EXPECT_NO_THROW(parseScenario(scenario("controller:\n  solver: {model_substeps: 50, plant_substeps: 50}\n"), "t"));
}

TEST_F(ParamsTableTest, PlantSubstepsAreAtMostTwoHundredAndAtLeastTheModels) {
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  solver: {plant_substeps: 201}\n")),
                  "key 'controller.solver.plant_substeps': value '201': expected an integer in [1, 200] (line 9)");
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  solver: {plant_substeps: 1}\n")),
                  "key 'controller.solver.plant_substeps': value '1': expected an integer >= "
                  "model_substeps (2) and <= 200 (line 9)");
  // A model finer than the default plant is reported at the key that was written.
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  solver: {model_substeps: 9}\n")),
                  "key 'controller.solver.model_substeps': value '9': expected an integer <= "
                  "plant_substeps (default 8) (line 9)");
}

TEST_F(ParamsTableTest, DelayIsBoundedAsTheDdsAgentsBoundIt) {
  EXPECT_CONTAINS(errorOf(scenario("delay: {max_steps: 21}\n")),
                  "key 'delay.max_steps': value '21': expected an integer in [0, 20] (line 8)");
  EXPECT_EQ(parseScenario(scenario("delay: {max_steps: 20}\n"), "t").delay.max_steps, kMaxDelaySteps);
}

TEST_F(ParamsTableTest, SafetyMarginAndPlanAgeHaveTheirUpperBoundsInTheLoader) {
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  safety: {obstacle_margin_m: 10001}\n")),
                  "key 'controller.safety.obstacle_margin_m': value '10001': expected a number in "
                  "[0, 10000] (line 9)");
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  max_plan_age_steps: 101\n")),
                  "key 'controller.max_plan_age_steps': value '101': expected an integer in [1, 100] (line 9)");
}

TEST_F(ParamsTableTest, LookaheadIsAtLeastTheHorizon) {
  EXPECT_CONTAINS(errorOf(scenario("controller:\n  safety: {lookahead_steps: 4}\n")),
                  "key 'controller.safety.lookahead_steps': value '4': expected an integer >= "
                  "horizon (5) and <= 31 (line 9)");
  EXPECT_CONTAINS(errorOf(scenario("", "20") + "controller:\n  safety: {lookahead_steps: 19}\n"),
                  "key 'controller.safety.lookahead_steps': value '19'");
}

TEST_F(ParamsTableTest, ReadmeListsTheTable) {
  EXPECT_EQ(test::docSection("docs/scenarios.md", "controller parameters"), controllerParameterTable())
      << "docs/scenarios.md between the markers should read:\n" << controllerParameterTable();
}

}  // namespace
}  // namespace skein
