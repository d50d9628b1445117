// Obstacle map updates (--obstacles-at) in the results: skein-ground's summary judges every row
// against the map in force at its step, and skein-sim flies the same updates, bit for bit the
// lockstep distributed run.
#include "dds_run_fixture.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein::test {
namespace {

// Rows of `log` at step `from_step` or later inside one of `obstacles`.
int rowsInside(const Log& log, const std::vector<Obstacle>& obstacles, long from_step) {
  int n = 0;
  for (const auto& [key, row] : log) {
    if (key.first < from_step) continue;
    const Position p(std::stod(cell(row, LogColumn::kX)), std::stod(cell(row, LogColumn::kY)));
    for (const Obstacle& o : obstacles)
      if (obstacleClearance(p, o) < 0) {
        ++n;
        break;
      }
  }
  return n;
}

}  // namespace

// paper_arrow with every obstacle removed from step 5: the UAVs then fly straight across where
// they were. None of those rows is an incursion (the summary judged them against the
// scenario's obstacles before), and the summary, the report and the figure name both maps.
TEST_F(DdsRun, SummaryJudgesClearanceAgainstTheMapInForce) {
  const auto empty = write("empty.yaml", "obstacles: []\n").string();
  ASSERT_EQ(run(ground(58, "out", {"--spawn", "--quiet", "--plots", "--obstacles-at", "5:" + empty}), "ground"), 0);
  const Log rows = readLog(dir / "out/log.csv");
  ASSERT_EQ(rows.size(), 2000u);
  const Scenario sc = loadScenario(kArrow);
  ASSERT_GT(rowsInside(rows, sc.obstacles, 5), 0) << "no UAV crossed a removed obstacle: the test tests nothing";
  EXPECT_EQ(rowsInside(rows, sc.obstacles, 0) - rowsInside(rows, sc.obstacles, 5), 0);

  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["obstacle_incursions"], 0);
  ASSERT_TRUE(s.contains("obstacle_maps")) << s.dump(2);
  const auto& maps = s["obstacle_maps"];
  ASSERT_EQ(maps.size(), 2u) << s.dump(2);
  EXPECT_EQ(maps[0]["source"], "scenario");
  EXPECT_EQ(maps[0]["to_step"], 5);
  EXPECT_EQ(maps[0]["obstacle_count"], sc.obstacles.size());
  EXPECT_EQ(maps[1]["source"], empty);
  EXPECT_EQ(maps[1]["from_step"], 5);
  EXPECT_EQ(maps[1]["to_step"], 400);
  EXPECT_EQ(maps[1]["obstacle_count"], 0);
  EXPECT_TRUE(maps[1]["min_obstacle_clearance_m"].is_null());
  EXPECT_EQ(s["min_obstacle_clearance_m"], maps[0]["min_obstacle_clearance_m"]);  // steps 0-4 only
  std::ifstream report(dir / "out/report.md");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("steps 5-399: 0 (" + empty + ")"), std::string::npos) << text;
  // The trajectories still draw the removed obstacles, labelled with when they were in force.
  std::ifstream gp(dir / "out/plots/gnuplot/trajectories.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("t 0-2.5 s"), std::string::npos) << script;
}

// An obstacle added in the formation's way at step 100 (50 s), and one moving north at 100 m/s
// across its path (its centre at t = 0 is (13000, -2500): 1.5 km south of the path when the map
// comes, on it at 65 s), under paper_delay: skein-sim with the same --obstacles-at flies the
// lockstep distributed run bit for bit (the velocity goes over the wire), and both summaries
// judge it from step 100 on.
TEST_F(DdsRun, SkeinSimFliesTheSameObstacleUpdateBitwise) {
  const auto ahead = write("ahead.yaml", "obstacles:\n  - {x_m: 14000, y_m: 4300, radius_m: 300}\n"
                                         "  - {x_m: 13000, y_m: -2500, radius_m: 300, vy_mps: 100}\n")
                         .string();
  const std::vector<std::string> update = {"--obstacles-at", "100:" + ahead};
  std::vector<std::string> sim = {bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--out",
                                  (dir / "sim").string(), "--quiet", "--no-plots"};
  sim.insert(sim.end(), update.begin(), update.end());
  ASSERT_EQ(run(sim, "sim"), 0);
  std::vector<std::string> extra = {"--spawn", "--quiet", "--qos", qos("paper_delay")};
  extra.insert(extra.end(), update.begin(), update.end());
  ASSERT_EQ(run(ground(59, "dds", extra), "ground"), 0);
  const Log a = readLog(dir / "sim/log.csv"), b = readLog(dir / "dds/log.csv");
  ASSERT_EQ(a.size(), 2000u);
  EXPECT_EQ(bitwiseDifferences(a, b), 0);
  int avoiding = 0;  // rows in obstacle mode after the update: the new map was flown
  for (const auto& [key, row] : a)
    if (key.first >= 100 && cell(row, LogColumn::kObstacleActive) == "1") ++avoiding;
  EXPECT_GT(avoiding, 0);
  const auto sa = readJsonFile(dir / "sim/summary.json"), sb = readJsonFile(dir / "dds/summary.json");
  ASSERT_TRUE(sa.contains("obstacle_maps") && sb.contains("obstacle_maps"));
  ASSERT_EQ(sa["obstacle_maps"].size(), 2u);
  EXPECT_EQ(sa["obstacle_maps"][1]["from_step"], 100);
  EXPECT_EQ(sa["obstacle_maps"], sb["obstacle_maps"]);
  EXPECT_EQ(sb["obstacle_maps"][1]["obstacles"][1]["vy_mps"], 100.0);
  EXPECT_EQ(sa["obstacle_incursions"], sb["obstacle_incursions"]);
}

}  // namespace skein::test
