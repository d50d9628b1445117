// skein-sweep --family end to end: two seeds of each family flown, their files written beside
// the runs, the feasibility verdict in the rows and totals; the moving family is skipped while
// the loader rejects vx_mps (the moving-obstacles branch adds it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/results/run_output.hpp"
#include "support/run_command.hpp"

namespace fs = std::filesystem;
using skein::test::runCommand;
using Args = std::vector<std::string>;

namespace {

const std::string kArrow = std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml";

class SweepFamilyTest : public ::testing::TestWithParam<const char*> {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("skein_sweep_family_" + std::string(GetParam()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
};

// Whether this build's loader reads moving obstacles (vx_mps in an obstacle entry).
bool loaderReadsMovingObstacles(const fs::path& dir) {
  const fs::path f = dir / "probe.yaml";
  const auto r = runCommand({SKEIN_SCENARIO_BIN, "-q", "--base", kArrow, "--family", "moving", "--seed", "1", "--out",
                             f.string()});
  return r.exit_code == 0;
}

TEST_P(SweepFamilyTest, TwoSeedsAreDrawnFlownAndJudged) {
  const std::string family = GetParam();
  if (family == "moving" && !loaderReadsMovingObstacles(dir))
    GTEST_SKIP() << "SKIPPED until the moving-obstacles branch is merged: this loader rejects vx_mps";
  const fs::path out = dir / "out";
  const auto r = runCommand({SKEIN_SWEEP_BIN, "-q", "--no-plots", "--keep-runs", "--scenario", kArrow, "--family",
                             family, "--seeds", "1..2", "--jobs", "2", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json totals = skein::readJsonFile(out / "sweep.json");
  EXPECT_EQ(totals["family"], family);
  EXPECT_EQ(totals["feasibility"]["runs_judged"], 2);
  const std::size_t rejected = totals["feasibility"]["runs_rejected"].get<std::size_t>();
  EXPECT_EQ(totals["feasibility"]["passed"]["runs"].get<std::size_t>(), 2 - rejected);
  for (const char* seed : {"1", "2"}) {
    const fs::path run = out / "runs" / seed;
    ASSERT_TRUE(fs::exists(run / "scenario.yaml")) << seed;
    const nlohmann::json summary = skein::readJsonFile(run / "summary.json");
    ASSERT_TRUE(summary.contains("feasibility")) << seed;
    bool has_map = false;
    for (const auto& e : fs::directory_iterator(run)) has_map |= e.path().filename().string().rfind("obstacles_at_", 0) == 0;
    EXPECT_EQ(has_map, family == "popup") << seed;
    EXPECT_EQ(summary["feasibility"]["map_changes"].size(), family == "popup" ? 1u : 0u) << seed;
  }
  std::ifstream report(out / "report.md");
  std::stringstream text;
  text << report.rdbuf();
  EXPECT_NE(text.str().find("## Start feasibility"), std::string::npos);
  EXPECT_NE(text.str().find("continuous time"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Families, SweepFamilyTest,
                         ::testing::Values("large_obstacles", "obstacle_field", "popup", "moving", "tight_start"));

TEST(SweepFamilyCli, ABadFamilyOrOneWithGenerateExitsTwoNamingIt) {
  const fs::path out = fs::temp_directory_path() / ("skein_sweep_family_bad_" + std::to_string(::getpid()));
  auto r = runCommand({SKEIN_SWEEP_BIN, "--scenario", kArrow, "--family", "head-on", "--seeds", "1", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--family head-on"), std::string::npos) << r.output;
  r = runCommand({SKEIN_SWEEP_BIN, "--scenario", kArrow, "--family", "popup", "--generate", "v", "--uavs", "3", "--seeds",
                  "1", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--family popup"), std::string::npos) << r.output;
  fs::remove_all(out);
}

}  // namespace
