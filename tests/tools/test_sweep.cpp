// skein-sweep as a user meets it: --help, bad options, a 3-seed sweep of paper_arrow whose rows are
// its runs' summaries, generated scenarios, and (with a stand-in skein-sim) failed and unsafe runs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/results/run_output.hpp"
#include "support/run_command.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using skein::test::runCommand;
using Args = std::vector<std::string>;

namespace {

Args operator+(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::string kArrow = std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// sweep.csv as one map column -> text per row.
std::vector<std::map<std::string, std::string>> readCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

// A number of summary.json as sweep.csv must write it: empty for null, else the same double.
void expectNumber(const std::string& cell, const json& v, const std::string& what) {
  if (v.is_null()) {
    EXPECT_EQ(cell, "") << what;
  } else {
    ASSERT_FALSE(cell.empty()) << what;
    EXPECT_EQ(std::stod(cell), v.get<double>()) << what;
  }
}

}  // namespace

class SweepCliTest : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("skein_sweep_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
           std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  static Args sweep() { return {SKEIN_SWEEP_BIN}; }

  // A stand-in for skein-sim: seed 2 fails, seed 3 collides, seed 4 leaves no summary.
  fs::path fakeSim() {
    const fs::path p = dir / "fake-sim";
    std::ofstream(p) << R"(#!/bin/sh
out=""; seed=""
while [ $# -gt 0 ]; do
  case "$1" in --out) out="$2"; shift;; --random-init) seed="$2"; shift;; esac
  shift
done
mkdir -p "$out"
case "$seed" in
  2) echo "fake-sim: boom" >&2; exit 1;;
  3) coll=1;;
  4) exit 0;;
  *) coll=0;;
esac
cat > "$out/summary.json" <<EOF
{"collisions": $coll, "obstacle_incursions": 0, "min_separation_m": 12.5,
 "min_obstacle_clearance_m": null, "bound_violations": 0, "collisions_sampled": 0,
 "obstacle_incursions_sampled": 0, "min_separation_sampled_m": 13, "min_obstacle_clearance_sampled_m": null,
 "feasibility": {"feasible": true},
 "uavs": [{"formation_time_s": 10.5, "solver_failures": 1, "solve_us": {"p99": 7}},
          {"formation_time_s": null, "solver_failures": 2, "solve_us": {"p99": 9.5}}]}
EOF
)";
    fs::permissions(p, fs::perms::owner_all);
    return p;
  }
};

TEST_F(SweepCliTest, HelpExitsZeroAndListsOptionsAndExitCodes) {
  const auto r = runCommand(sweep() + Args{"--help"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* opt : {"--scenario", "--seeds", "--seed-from", "--seed-to", "--jobs", "--out", "--generate",
                          "--uavs", "--qos", "--delay-seed", "--sim", "--keep-runs", "--no-plots",
                          "--formed-by", "--require-safe", "Exit codes"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

TEST_F(SweepCliTest, BadOptionsExitTwoNamingOptionAndValue) {
  const Args out = {"--out", (dir / "out").string()};
  const Args arrow = {"--scenario", kArrow};
  const Args seeds = arrow + Args{"--seeds", "1..2"};
  const std::vector<std::pair<Args, std::string>> cases = {
      {arrow + Args{"--seeds", "5..2"}, "--seeds 5..2"},
      {arrow + Args{"--seeds", "1..x"}, "--seeds 1..x"},
      {arrow + Args{"--seed-from", "3"}, "--seed-from 3"},
      {seeds + Args{"--seed-from", "1", "--seed-to", "2"}, "--seeds 1..2"},
      {arrow, "no seeds"},
      {Args{"--scenario", (dir / "missing.yaml").string(), "--seeds", "1..2"}, "missing.yaml"},
      {seeds + Args{"--generate", "v"}, "--generate v"},
      {seeds + Args{"--generate", "hex", "--uavs", "3"}, "--generate hex"},
      {seeds + Args{"--generate", "v", "--uavs", "129"}, "--uavs 129"},
      {seeds + Args{"--uavs", "3"}, "--uavs 3"},
      {seeds + Args{"--jobs", "0"}, "--jobs 0"},
      {seeds + Args{"--sim", (dir / "no-sim").string()}, "no-sim"},
      {seeds + Args{"--qos", (dir / "no-qos.xml").string()}, "no-qos.xml"},
  };
  for (const auto& [args_v, expected] : cases) {
    const std::string args = skein::process::commandLine(args_v);
    const auto r = runCommand(sweep() + args_v + out);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "sweep.csv"));
}

TEST_F(SweepCliTest, ThreeSeedsOfPaperArrowAreTheirRunsSummaries) {
  const fs::path out = dir / "out";
  const auto r = runCommand(sweep() + Args{"--scenario", kArrow, "--seeds", "1..3", "--jobs", "2", "--no-plots",
                                             "--keep-runs", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 runs, 0 failed"), std::string::npos) << r.output;

  const auto rows = readCsv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    const std::string seed = std::to_string(i + 1);
    ASSERT_EQ(row.at("seed"), seed) << "sorted by seed";
    EXPECT_EQ(row.at("exit_code"), "0");
    const json s = skein::readJsonFile(out / "runs" / seed / "summary.json");
    EXPECT_EQ(row.at("collisions"), std::to_string(s["collisions"].get<long long>()));
    EXPECT_EQ(row.at("incursions"), std::to_string(s["obstacle_incursions"].get<long long>()));
    EXPECT_EQ(row.at("bound_violations"), std::to_string(s["bound_violations"].get<long long>()));
    expectNumber(row.at("min_separation_m"), s["min_separation_m"], "min_separation_m of seed " + seed);
    expectNumber(row.at("min_clearance_m"), s["min_obstacle_clearance_m"], "min_clearance_m of seed " + seed);
    int formed = 0;
    long long failures = 0, time_bound = 0;
    double last_formed = 0, p99 = 0;
    for (const json& u : s["uavs"]) {
      if (!u["formation_time_s"].is_null()) {
        ++formed;
        last_formed = std::max(last_formed, u["formation_time_s"].get<double>());
      }
      failures += u["solver_failures"].get<long long>();
      time_bound += u["time_bound_hits"].get<long long>();
      p99 = std::max(p99, u["solve_us"]["p99"].get<double>());
    }
    EXPECT_EQ(row.at("uavs"), std::to_string(s["uavs"].size()));
    EXPECT_EQ(row.at("uavs_formed"), std::to_string(formed));
    expectNumber(row.at("formation_time_s"),
                 formed == static_cast<int>(s["uavs"].size()) ? json(last_formed) : json(nullptr),
                 "formation_time_s of seed " + seed);
    EXPECT_EQ(row.at("solver_failures"), std::to_string(failures));
    EXPECT_EQ(row.at("time_bound_hits"), std::to_string(time_bound));
    EXPECT_EQ(std::stod(row.at("solve_p99_us")), p99);
    EXPECT_GT(std::stod(row.at("wall_s")), 0);
  }

  // Seed 2 is skein-sim --random-init 2.
  const auto direct = runCommand({SKEIN_SIM_BIN, "-q", "--no-plots", "--scenario", kArrow, "--random-init", "2", "--out",
                                  (dir / "direct").string()});
  ASSERT_EQ(direct.exit_code, 0) << direct.output;
  EXPECT_EQ(skein::readJsonFile(dir / "direct" / "summary.json")["min_separation_m"],
            skein::readJsonFile(out / "runs" / "2" / "summary.json")["min_separation_m"]);

  const json t = skein::readJsonFile(out / "sweep.json");
  EXPECT_EQ(t["runs"], 3);
  EXPECT_EQ(t["failed_runs"], 0);
  EXPECT_EQ(t["worst_by_min_separation"].size(), 3u);
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_FALSE(fs::exists(out / "plots" / "min_separation_cdf.png")) << "--no-plots";
}

TEST_F(SweepCliTest, GeneratedScenariosAreWrittenAndFlown) {
  const fs::path out = dir / "out";
  const auto r = runCommand(sweep() + Args{"-q", "--scenario", kArrow, "--generate", "v", "--uavs", "3", "--seed-from",
                                             "4", "--seed-to", "5", "--jobs", "2", "--keep-runs", "--out",
                                             out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = readCsv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("uavs"), "3");
    const fs::path run = out / "runs" / row.at("seed");
    EXPECT_TRUE(fs::exists(run / "scenario.yaml"));
    EXPECT_EQ(skein::readJsonFile(run / "summary.json")["source_file"], (run / "scenario.yaml").string());
  }
  // The figures and the report that shows them.
  for (const char* f : {"plots/min_separation_cdf.png", "plots/formation_time_cdf.png", "report.md"})
    EXPECT_GT(fs::file_size(out / f), 0u) << f;
  std::ifstream report(out / "report.md");
  std::stringstream text;
  text << report.rdbuf();
  EXPECT_NE(text.str().find("(plots/min_separation_cdf.png)"), std::string::npos);
}

TEST_F(SweepCliTest, FailedAndUnsafeRunsAreRowsAndKeepTheirFolders) {
  const fs::path out = dir / "out";
  const Args base = sweep() + Args{"-q", "--no-plots", "--scenario", kArrow, "--sim", fakeSim().string()};
  const auto r = runCommand(base + Args{"--seeds", "1..4", "--jobs", "2", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const auto rows = readCsv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_EQ(rows[0].at("min_separation_m"), "12.5");
  EXPECT_EQ(rows[0].at("min_clearance_m"), "");
  EXPECT_EQ(rows[0].at("formation_time_s"), "") << "a UAV never formed";
  EXPECT_EQ(rows[0].at("uavs_formed"), "1");
  EXPECT_EQ(rows[0].at("solver_failures"), "3");
  EXPECT_EQ(rows[0].at("solve_p99_us"), "9.5");
  EXPECT_EQ(rows[1].at("exit_code"), "1");
  EXPECT_EQ(rows[1].at("status"), "failed");
  EXPECT_EQ(rows[2].at("status"), "unsafe");
  EXPECT_EQ(rows[3].at("exit_code"), "0");
  EXPECT_EQ(rows[3].at("status"), "failed") << "no summary";
  EXPECT_FALSE(fs::exists(out / "runs" / "1")) << "a safe run's folder is deleted";
  for (const char* kept : {"2", "3", "4"}) EXPECT_TRUE(fs::exists(out / "runs" / kept)) << kept;
  const json t = skein::readJsonFile(out / "sweep.json");
  EXPECT_EQ(t["failed_seeds"], json::array({2, 4}));
  EXPECT_EQ(t["collision_seeds"], json::array({3}));

  // Every run completed: 0, or 3 when --require-safe meets the collision of seed 3.
  EXPECT_EQ(runCommand(base + Args{"--seeds", "3", "--out", (dir / "b").string()}).exit_code, 0);
  EXPECT_EQ(runCommand(base + Args{"--seeds", "3", "--require-safe", "--out", (dir / "c").string()}).exit_code, 3);
  EXPECT_EQ(runCommand(base + Args{"--seeds", "1", "--require-safe", "--out", (dir / "d").string()}).exit_code, 0);
}

// Several --qos files: one sweep per model in DIR/<model>/, and the study comparing them, whose
// rows are those sweeps' totals; the degraded link loses plans and ages them, the ideal one not.
TEST_F(SweepCliTest, SeveralQosFilesMakeAStudyOfOneSweepPerModel) {
  const fs::path out = dir / "study";
  const std::string qos = std::string(SKEIN_SOURCE_DIR) + "/deploy/qos/";
  const auto r = runCommand(sweep() + Args{"--scenario", kArrow, "--seeds", "1..2", "--jobs", "2", "--out",
                                             out.string(), "--disturbance", "{wind_mps: 10, turbulence: light}",
                                             "--qos", qos + "ideal.xml", qos + "degraded.xml"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json study = skein::readJsonFile(out / "study.json");
  ASSERT_EQ(study["models"].size(), 2u);
  for (const json& m : study["models"]) {
    const std::string model = m["model"];
    SCOPED_TRACE(model);
    const json t = skein::readJsonFile(out / model / "sweep.json");
    EXPECT_EQ(m["runs"], t["runs"]);
    EXPECT_EQ(m["runs_with_collisions"], t["runs_with_collisions"]);
    EXPECT_EQ(m["steady_error_p50_m"], t["steady_formation_error_rms_m"]["p50"]);
    EXPECT_EQ(t["qos"], qos + model + ".xml");
    const auto rows = readCsv(out / model / "sweep.csv");
    ASSERT_EQ(rows.size(), 2u);
    for (const auto& row : rows) EXPECT_FALSE(row.at("formation_error_rms_m").empty());
  }
  EXPECT_EQ(study["models"][0]["plans_lost_per_run"], 0.0);
  EXPECT_GT(study["models"][1]["plans_lost_per_run"].get<double>(), 0.0);
  EXPECT_GT(study["models"][1]["prediction_error_p50_m"].get<double>(),
            study["models"][0]["prediction_error_p50_m"].get<double>());
  std::ifstream in(out / "report.md");
  const std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("[degraded](degraded/report.md)"), std::string::npos) << report;
  EXPECT_TRUE(fs::exists(out / "study.csv"));
  EXPECT_TRUE(fs::exists(out / "plots" / "degradation.png")) << r.output;
}
