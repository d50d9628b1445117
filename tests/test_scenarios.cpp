// The paper's scenarios end to end in the in-process simulator, checked on summary.json's
// figures (issue: "What it must show").
#include <gtest/gtest.h>

#include <string>

#include "skein/metrics.hpp"
#include "skein/scenario.hpp"
#include "skein/simulation.hpp"

using namespace skein;

namespace {
std::string scenarioPath(const char* name) {
  return std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml";
}
nlohmann::json run(const Scenario& sc) {
  InProcessSimulation sim(sc, sc.delay);
  while (!sim.done()) sim.step();
  return buildSummary(sc, sim.records(), RunInfo{});
}
}  // namespace

class PaperScenarioTest : public ::testing::Test {};

TEST_F(PaperScenarioTest, ArrowConvergesAvoidsAndStaysInBounds) {
  const Scenario sc = loadScenario(scenarioPath("paper_arrow"));
  const auto s = run(sc);
  EXPECT_EQ(s["steps"], 400);
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["obstacle_incursions"], 0);
  EXPECT_EQ(s["bound_violations"], 0);
  EXPECT_GT(s["min_obstacle_clearance_m"].get<double>(), 0.0);
  int obstacle_uavs = 0;
  for (const auto& u : s["uavs"]) {
    SCOPED_TRACE("UAV " + std::to_string(u["id"].get<int>()));
    ASSERT_FALSE(u["formation_time_s"].is_null());
    EXPECT_LE(u["formation_time_s"].get<double>(), 110.0);
    EXPECT_LE(u["final_distance_error_m"].get<double>(), 10.0);
    EXPECT_LE(u["max_distance_error_after_formation_m"].get<double>(), 50.0);
    EXPECT_EQ(u["solver_failures"], 0);
    obstacle_uavs += u["obstacle_active_steps"].get<int>() > 0;
  }
  EXPECT_GT(obstacle_uavs, 0) << "some UAV must go around an obstacle, as UAV 4 in Fig. 4";
}

TEST_F(PaperScenarioTest, SharpTurnSaturatesRollAndRecovers) {
  const Scenario sc = loadScenario(scenarioPath("paper_sharp_turn"));
  const auto s = run(sc);
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["obstacle_incursions"], 0);
  EXPECT_EQ(s["bound_violations"], 0);
  double max_roll = 0;
  for (const auto& u : s["uavs"]) {
    max_roll = std::max(max_roll, u["max_abs_cmd_roll_deg"].get<double>());
    EXPECT_LE(u["final_distance_error_m"].get<double>(), 50.0) << "UAV " << u["id"];
  }
  EXPECT_GE(max_roll, 29.9) << "the roll saturates in the sharp turn, as in the paper";
}

TEST_F(PaperScenarioTest, RandomInitialStatesSeeds1To20) {
  const Scenario base = loadScenario(scenarioPath("paper_arrow"));
  int all_formed = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Scenario sc = base;
    const auto states = drawInitialStates(sc, seed);
    for (std::size_t i = 0; i < states.size(); ++i) sc.uavs[i].initial = states[i];
    const auto s = run(sc);
    EXPECT_EQ(s["collisions"], 0) << "seed " << seed;
    EXPECT_EQ(s["obstacle_incursions"], 0) << "seed " << seed;
    EXPECT_EQ(s["bound_violations"], 0) << "seed " << seed;
    bool formed = true;
    for (const auto& u : s["uavs"])
      formed = formed && !u["formation_time_s"].is_null() &&
               u["formation_time_s"].get<double>() <= 150.0;
    all_formed += formed;
    if (!formed) std::printf("seed %llu: some UAV not in formation by 150 s\n",
                             static_cast<unsigned long long>(seed));
  }
  EXPECT_GE(all_formed, 18);
}
