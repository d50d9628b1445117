#pragma once
// The fixture of the scenario unit tests: a small valid scenario in the paper's geometry, edited
// copies of it, and the message its parse throws.
#include <gtest/gtest.h>

#include <string>

#include "skein/scenario/scenario.hpp"

namespace skein::test {

// The shipped scenarios (may not exist yet while the project is being written).
inline const std::string kScenarioDir = std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios";
inline const std::string kPaperArrow = kScenarioDir + "/paper_arrow.yaml";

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

}  // namespace skein::test
