// summary.json's `feasibility` (feasibility_verdict.hpp): the start-feasibility test's verdict on
// a start built to be in conflict, on paper_arrow's committed start, and at a map change.
#include <gtest/gtest.h>

#include <string>

#include "skein/eval/feasibility_verdict.hpp"
#include "skein/eval/metrics.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein {
namespace {

const std::string kArrow = std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml";

TEST(FeasibilityVerdict, PaperArrowsCommittedStartPasses) {
  const Scenario sc = loadScenario(kArrow);
  const nlohmann::json v = feasibilityVerdict(sc, {}, {});
  EXPECT_TRUE(v["start_feasible"].get<bool>());
  EXPECT_TRUE(v["feasible"].get<bool>());
  EXPECT_TRUE(v["conflicts"].empty());
  EXPECT_TRUE(v["map_changes"].empty());
  EXPECT_EQ(buildSummary(sc, {}, RunInfo{})["feasibility"], v);  // the summary carries it
}

TEST(FeasibilityVerdict, TwoUavsFiftyMetresApartHeadOnFail) {
  Scenario sc = loadScenario(kArrow);
  sc.uavs.resize(2);
  sc.uavs[0].initial = {};
  sc.uavs[0].initial.x_m = 3000, sc.uavs[0].initial.y_m = 4000;
  sc.uavs[0].initial.heading_rad = M_PI / 2, sc.uavs[0].initial.speed_mps = 150;
  sc.uavs[1].initial = sc.uavs[0].initial;
  sc.uavs[1].initial.x_m = 3050;
  sc.uavs[1].initial.heading_rad = -M_PI / 2;
  const nlohmann::json v = feasibilityVerdict(sc, {}, {});
  EXPECT_FALSE(v["start_feasible"].get<bool>());
  EXPECT_FALSE(v["feasible"].get<bool>());
  ASSERT_EQ(v["conflicts"].size(), 1u) << v.dump(1);
  EXPECT_NE(v["conflicts"][0].get<std::string>().find("UAV 1 and UAV 2"), std::string::npos) << v.dump(1);
}

TEST(FeasibilityVerdict, AMapChangeIsJudgedOnTheStatesOfItsStep) {
  const Scenario sc = loadScenario(kArrow);
  std::vector<StepRecord> records;
  for (const UavSpec& u : sc.uavs) {  // step 10: every UAV where it started
    StepRecord r;
    r.step = 10;
    r.id = u.id;
    r.state = u.initial;
    records.push_back(r);
  }
  ObstacleUpdate onto, away;
  onto.step = 10;
  onto.file = "onto.yaml";
  onto.obstacles = {Obstacle{sc.uavs[0].initial.x_m, sc.uavs[0].initial.y_m, 800}};  // over UAV 1
  away = onto;
  away.step = 20;  // no records at step 20: left out
  away.file = "away.yaml";
  const nlohmann::json v = feasibilityVerdict(sc, records, {onto, away});
  EXPECT_TRUE(v["start_feasible"].get<bool>());
  EXPECT_FALSE(v["feasible"].get<bool>());
  ASSERT_EQ(v["map_changes"].size(), 1u) << v.dump(1);
  EXPECT_EQ(v["map_changes"][0]["step"], 10);
  EXPECT_EQ(v["map_changes"][0]["source"], "onto.yaml");
  EXPECT_FALSE(v["map_changes"][0]["feasible"].get<bool>());
  EXPECT_NE(v["map_changes"][0]["conflicts"][0].get<std::string>().find("UAV 1 and obstacles[0]"), std::string::npos);
}

}  // namespace
}  // namespace skein
