// The paper's scenarios end to end in the in-process simulator, checked on summary.json's
// figures (issue: "What it must show"), in both avoidance modes; paper mode also bit for bit
// against a recorded run (the paper's figures stay reproducible).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "skein/eval/metrics.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/eval/simulation.hpp"

using namespace skein;

namespace {
std::string scenarioPath(const char* name) {
  return std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml";
}
Scenario load(const char* name, AvoidanceMode mode) {
  Scenario sc = loadScenario(scenarioPath(name));
  sc.controller.avoidance = mode;
  return sc;
}
nlohmann::json run(const Scenario& sc, std::vector<StepRecord>* records = nullptr) {
  InProcessSimulation sim(sc, sc.delay);
  while (!sim.done()) sim.step();
  if (records) *records = sim.records();
  return buildSummary(sc, sim.records(), RunInfo{});
}
std::string modeName(const ::testing::TestParamInfo<AvoidanceMode>& info) {
  return toString(info.param);
}
}  // namespace

class PaperScenarioTest : public ::testing::TestWithParam<AvoidanceMode> {};

TEST_P(PaperScenarioTest, ArrowConvergesAvoidsAndStaysInBounds) {
  const auto s = run(load("paper_arrow", GetParam()));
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
    // Paper mode lags its slot in the gentle turn (the desired heading is psi_r, 2.4,
    // docs/paper.md): UAV 1 by up to ~51 m; safe mode's slot kinematics hold it within the 50 m tolerance.
    EXPECT_LE(u["max_distance_error_after_formation_m"].get<double>(),
              GetParam() == AvoidanceMode::kPaper ? 55.0 : 50.0);
    EXPECT_EQ(u["solver_failures"], 0);
    obstacle_uavs += u["obstacle_active_steps"].get<int>() > 0;
  }
  EXPECT_GT(obstacle_uavs, 0) << "some UAV must go around an obstacle, as UAV 4 in Fig. 4";
}

TEST_P(PaperScenarioTest, SharpTurnSaturatesRollAndRecovers) {
  const auto s = run(load("paper_sharp_turn", GetParam()));
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["obstacle_incursions"], 0);
  EXPECT_EQ(s["bound_violations"], 0);
  double max_roll = 0;
  for (const auto& u : s["uavs"]) {
    max_roll = std::max(max_roll, u["max_abs_cmd_roll_deg"].get<double>());
    EXPECT_LE(u["final_distance_error_m"].get<double>(), 10.0) << "UAV " << u["id"];
  }
  EXPECT_GE(max_roll, 29.9) << "the roll saturates in the sharp turn, as in the paper";
}

INSTANTIATE_TEST_SUITE_P(BothModes, PaperScenarioTest,
                         ::testing::Values(AvoidanceMode::kSafe, AvoidanceMode::kPaper), modeName);

// Safe mode's slot kinematics: in the steady part of the gentle turn (w_r = 0.02 rad/s from
// 100 s to 175 s, less 25 s to settle after its start and the step at its end) every UAV holds
// its slot; with the reference's heading and speed as the desired state (paper mode) UAV 1
// holds ~48 m behind it. (The steps of w_r at 100 s and 175 s cost safe mode ~6 m for a few s.)
TEST(SlotKinematicsTest, GentleTurnSteadyErrorWithinFiveMetres) {
  std::vector<StepRecord> safe, paper;
  run(load("paper_arrow", AvoidanceMode::kSafe), &safe);
  run(load("paper_arrow", AvoidanceMode::kPaper), &paper);
  auto worst = [](const std::vector<StepRecord>& rows) {
    double w = 0;
    for (const StepRecord& r : rows)
      if (r.t_s >= 125 && r.t_s < 175) w = std::max(w, r.distance_error_m);
    return w;
  };
  EXPECT_LE(worst(safe), 5.0);
  EXPECT_GT(worst(paper), 30.0) << "paper mode keeps psi_r as the desired heading";
}

// Paper mode, bit for bit: tests/data/paper_arrow_paper_mode.csv holds what skein-sim flew with
// the paper's method after the (3.2) correction. Any change to paper mode's numbers shows here.
TEST(PaperModeTest, PaperArrowIsBitwiseTheRecordedRun) {
  std::vector<StepRecord> rows;
  run(load("paper_arrow", AvoidanceMode::kPaper), &rows);
  std::ifstream in(std::string(SKEIN_SOURCE_DIR) + "/tests/data/paper_arrow_paper_mode.csv");
  ASSERT_TRUE(in) << "tests/data/paper_arrow_paper_mode.csv";
  std::string line;
  std::size_t i = 0;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      ASSERT_EQ(line, "step,id,x_m,y_m,heading_rad,speed_mps,roll_rad,cmd_speed_mps,cmd_roll_rad,"
                      "distance_error_m");
      continue;
    }
    ASSERT_LT(i, rows.size());
    const StepRecord& r = rows[i++];
    std::istringstream fields(line);
    std::string f;
    std::vector<double> v;
    while (std::getline(fields, f, ',')) v.push_back(std::strtod(f.c_str(), nullptr));
    ASSERT_EQ(v.size(), 10u) << line;
    ASSERT_EQ(static_cast<std::int64_t>(v[0]), r.step);
    ASSERT_EQ(static_cast<int>(v[1]), r.id);
    const double got[] = {r.state.x_m,       r.state.y_m,        r.state.heading_rad,
                          r.state.speed_mps, r.state.roll_rad,   r.command[kCmdSpeed],
                          r.command[kCmdRoll], r.distance_error_m};
    for (int c = 0; c < 8; ++c)
      ASSERT_EQ(std::memcmp(&got[c], &v[static_cast<std::size_t>(c) + 2], sizeof(double)), 0)
          << "step " << r.step << " UAV " << r.id << " column " << c + 2 << ": " << got[c]
          << " vs recorded " << v[static_cast<std::size_t>(c) + 2];
  }
  EXPECT_EQ(i, rows.size());
}
