// The physical ranges of the scenario keys (scenario_ranges.hpp, params_table.hpp): values that
// would load and fly `inf` rows are refused when loaded, naming the file, key, value and range;
// names are UTF-8; two UAVs may not share a slot or start on top of each other;
// docs/scenarios.md lists the ranges; every shipped scenario still loads.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "skein/scenario/scenario_ranges.hpp"
#include "support/expect_contains.hpp"
#include "support/doc_section.hpp"
#include "support/scenario_fixture.hpp"

namespace skein::test {
namespace {

using ScenarioRanges = ScenarioTest;

TEST_F(ScenarioRanges, PositionsAndOffsetsAreWithinAThousandKilometres) {
  EXPECT_CONTAINS(errorOf(with("  x_m: 3000\n", "  x_m: 1e300\n")),
                  "test.yaml: key 'reference.x_m': value '1e300': expected a number in "
                  "[-1000000, 1000000] (line 8)");
  EXPECT_CONTAINS(errorOf(with("{x_m: 5000, y_m: 6000", "{x_m: 5000, y_m: -1e300")),
                  "key 'obstacles[0].y_m': value '-1e300': expected a number in [-1000000, 1000000]");
  EXPECT_CONTAINS(errorOf(with("{x_m: 0, y_m: 0,", "{x_m: 1e300, y_m: 0,")),
                  "key 'uavs[0].initial.x_m': value '1e300': expected a number in [-1000000, 1000000]");
  EXPECT_CONTAINS(errorOf(with("offset_m: [0, 577]", "offset_m: [0, 1e300]")),
                  "key 'uavs[0].offset_m[1]': value '1e300': expected a number in [-1000000, 1000000]");
  EXPECT_NO_THROW(parseScenario(with("  x_m: 3000\n", "  x_m: 1e6\n"), "test.yaml"));
}

TEST_F(ScenarioRanges, SpeedsLagsAndGravityArePhysical) {
  EXPECT_CONTAINS(errorOf(with("bounds: {roll_max_deg: 25}", "bounds: {roll_max_deg: 25, speed_max_mps: 1e300}")),
                  "key 'controller.bounds.speed_max_mps': value '1e300': expected a number <= 500");
  EXPECT_CONTAINS(errorOf(with("weights: {q_heading: 0.7}", "vehicle: {roll_lag_s: 1e-300}")),
                  "key 'controller.vehicle.roll_lag_s': value '1e-300': expected a number in [0.01, 100]");
  EXPECT_CONTAINS(errorOf(with("weights: {q_heading: 0.7}", "vehicle: {gravity_mps2: 1e300}")),
                  "key 'controller.vehicle.gravity_mps2': value '1e300': expected a number in [9.7, 9.9]");
  EXPECT_CONTAINS(errorOf(with("rate_radps: 0.02", "rate_radps: 3")),
                  "key 'reference.turns[0].rate_radps': value '3': expected a number in [-1, 1]");
  EXPECT_CONTAINS(errorOf(with("heading_deg: 90", "heading_deg: 1e5")),
                  "key 'reference.heading_deg': value '1e5': expected a number in [-360, 360]");
}

// RK4 on a first-order lag amplifies once the step exceeds 2.785 lags: the prediction model's
// step dt_s / model_substeps must stay within 2.5 lags.
TEST_F(ScenarioRanges, ALagShorterThanTheModelsStepCanResolveIsRefused) {
  const std::string msg = errorOf(with("weights: {q_heading: 0.7}", "vehicle: {roll_lag_s: 0.05}"));
  EXPECT_CONTAINS(msg, "test.yaml: key 'controller.vehicle.roll_lag_s': value '0.05': expected a "
                       "number >= dt_s / model_substeps / 2.5 (0.1)");
  EXPECT_CONTAINS(msg, "RK4's step of 0.25 s");
  // Finer model steps resolve it.
  EXPECT_NO_THROW(parseScenario(with("weights: {q_heading: 0.7}",
                                     "vehicle: {roll_lag_s: 0.05}\n  solver: {model_substeps: 5}"),
                                "test.yaml"));
  ControllerParams p;
  p.vehicle.speed_lag_s = 0.01;
  EXPECT_CONTAINS(validate(p), "key 'controller.vehicle.speed_lag_s': value '0.01'");
}

TEST_F(ScenarioRanges, NamesAreUtf8AndFitTheMission) {
  const std::string msg = errorOf(with("name: unit_test", "name: unit\xFFtest"));
  EXPECT_CONTAINS(msg, "test.yaml: key 'name': value 'unit\\xfftest': expected a string of valid UTF-8");
  EXPECT_TRUE(isValidUtf8(msg)) << "the message itself is printable";
  EXPECT_CONTAINS(errorOf(with("name: unit_test", "name: unit\xC3test")), "key 'name'");
  EXPECT_EQ(parseScenario(with("name: unit_test", "name: Überflug ✈"), "test.yaml").name, "Überflug ✈");
  EXPECT_CONTAINS(errorOf(with("name: unit_test", "name: " + std::string(65, 'n'))),
                  "key 'name': value '" + std::string(65, 'n') + "': expected a name of at most 64 bytes");
}

TEST(Utf8, WellFormedOnly) {
  EXPECT_TRUE(isValidUtf8(""));
  EXPECT_TRUE(isValidUtf8("plain ascii"));
  EXPECT_TRUE(isValidUtf8("\xC3\xBC \xE2\x9C\x88 \xF0\x9F\x9B\xA9"));  // ü ✈ 🛩
  EXPECT_FALSE(isValidUtf8("\xFF"));
  EXPECT_FALSE(isValidUtf8("\x80"));              // a continuation byte first
  EXPECT_FALSE(isValidUtf8("\xC3"));              // truncated
  EXPECT_FALSE(isValidUtf8("\xC0\xAF"));          // overlong '/'
  EXPECT_FALSE(isValidUtf8("\xED\xA0\x80"));      // a UTF-16 surrogate
  EXPECT_FALSE(isValidUtf8("\xF4\x90\x80\x80"));  // above U+10FFFF
}

TEST_F(ScenarioRanges, TwoUavsInOneSlotAreRefusedNamingBoth) {
  const std::string msg = errorOf(with("offset_m: [250, 144]", "offset_m: [-250, 150]"));
  EXPECT_CONTAINS(msg, "test.yaml: key 'uavs[2].offset_m': value '[-250, 150]': expected a slot at "
                       "least (2 collision_radius_m, 40 m) from every other slot: UAV 3 (uavs[2]) and "
                       "UAV 2 (uavs[1]) have slots 6 m apart");
  EXPECT_NO_THROW(parseScenario(with("offset_m: [250, 144]", "offset_m: [-250, 184]"), "test.yaml"));
}

TEST_F(ScenarioRanges, TwoUavsStartingOnTopOfEachOtherAreRefusedNamingBoth) {
  const std::string msg = errorOf(with("{x_m: 2000, y_m: 0,", "{x_m: 1000, y_m: 0,"));
  EXPECT_CONTAINS(msg, "key 'uavs[2].initial'");
  EXPECT_CONTAINS(msg, "expected a start at least (2 collision_radius_m, 40 m) from every other "
                       "start: UAV 3 (uavs[2]) and UAV 2 (uavs[1]) start 0 m apart");
}

TEST(ScenarioRangeTable, ReadmeListsTheTable) {
  EXPECT_EQ(docSection("docs/scenarios.md", "scenario ranges"), scenarioRangeTable())
      << "docs/scenarios.md between the markers should read:\n" << scenarioRangeTable();
}

TEST(ScenarioRangeTable, EveryShippedScenarioStillLoads) {
  int loaded = 0;
  for (const auto& e : std::filesystem::directory_iterator(kScenarioDir)) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(loadScenario(e.path().string())) << e.path();
    ++loaded;
  }
  EXPECT_GE(loaded, 2);
}

}  // namespace
}  // namespace skein::test
