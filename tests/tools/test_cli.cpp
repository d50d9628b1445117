// The skein-sim executable as a user meets it: --help, a bad scenario, a short run's files.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "skein/eval/log_columns.hpp"
#include "support/run_command.hpp"

namespace fs = std::filesystem;

using skein::test::runCommand;

class SimCliTest : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("skein_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
           "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path writeScenario(const std::string& body) {
    const fs::path p = dir / "scenario.yaml";
    std::ofstream(p) << body;
    return p;
  }
  static std::string sim() { return SKEIN_SIM_BIN; }
  static std::string smallScenario() {
    return "name: small\nduration_s: 10\ndt_s: 0.5\nhorizon: 5\n"
           "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
           "obstacles: [{x_m: 3000, y_m: 1500, radius_m: 300}]\n"
           "delay: {max_steps: 2}\n"
           "uavs:\n"
           "  - {id: 1, offset_m: [0, 300], initial: {x_m: -200, y_m: 100, heading_deg: 80, speed_mps: 150, roll_deg: 0}}\n"
           "  - {id: 2, offset_m: [300, 0], initial: {x_m: -600, y_m: -400, heading_deg: 95, speed_mps: 140, roll_deg: 0}}\n";
  }
};

TEST_F(SimCliTest, HelpListsEveryOption) {
  const auto r = runCommand({sim(), "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* opt : {"--scenario", "--out", "--random-init", "--delay-seed", "--obstacles-at", "--quiet"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

TEST_F(SimCliTest, BadObstacleUpdateFailsBeforeTheRunNamingIt) {
  const auto path = writeScenario(smallScenario());
  const fs::path map = dir / "map.yaml";
  std::ofstream(map) << "obstacles:\n  - {x_m: 1, y_m: 2, radius_m: 0}\n";
  const auto r = runCommand({sim(), "--scenario", path.string(), "--out", (dir / "out").string(), "--obstacles-at",
                             "3:" + map.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(map.string() + ": key 'obstacles[0].radius_m': value '0'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "log.csv"));
  const auto late = runCommand({sim(), "--scenario", path.string(), "--out", (dir / "out").string(),
                                "--obstacles-at", "100000:" + map.string()});
  EXPECT_EQ(late.exit_code, 2) << late.output;
  EXPECT_NE(late.output.find("--obstacles-at '100000:"), std::string::npos) << late.output;
}

TEST_F(SimCliTest, InvalidScenarioFailsNamingFileKeyAndValue) {
  std::string body = smallScenario();
  body.replace(body.find("radius_m: 300"), 13, "radius_m: -5");
  const auto path = writeScenario(body);
  const auto r = runCommand({sim(), "--scenario", path.string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("scenario.yaml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("obstacles[0].radius_m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("-5"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

// The loader's start-feasibility warnings reach the user (also with --quiet), naming the UAVs;
// with --random-init the file's start is not flown, so it is not warned about.
TEST_F(SimCliTest, AStartInUnavoidableConflictIsWarnedAbout) {
  std::string body = smallScenario();
  body.replace(body.find("duration_s: 10"), 14, "duration_s: 2");
  // UAV 2 400 m ahead of UAV 1 (heading 80 deg), head-on at 170 m/s: within 41 m after 1.1 s.
  body.replace(body.find("x_m: -600, y_m: -400, heading_deg: 95, speed_mps: 140"), 53,
               "x_m: 193.9, y_m: 169.5, heading_deg: 260, speed_mps: 170");
  const auto path = writeScenario(body);
  const auto r = runCommand({sim(), "--quiet", "--no-plots", "--scenario", path.string(), "--out",
                             (dir / "out").string()});
  EXPECT_NE(r.output.find("warn"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("scenario.yaml: initial states in unavoidable conflict: UAV 1 and UAV 2"),
            std::string::npos) << r.output;
  const auto drawn = runCommand({sim(), "--quiet", "--no-plots", "--random-init", "1", "--scenario", path.string(),
                                 "--out", (dir / "drawn").string()});
  EXPECT_EQ(drawn.output.find("unavoidable conflict"), std::string::npos) << drawn.output;
}

TEST_F(SimCliTest, ShortRunWritesLogAndSummary) {
  const auto path = writeScenario(smallScenario());
  const fs::path out = dir / "out";
  const auto r = runCommand({sim(), "--scenario", path.string(), "--out", out.string(), "--delay-seed", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("min separation"), std::string::npos) << "the result table is printed";

  std::ifstream log(out / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header.rfind("step,t_s,id,x_m,y_m,heading_rad,speed_mps,roll_rad,cmd_speed_mps,cmd_roll_rad,"
                         "x_des_m,y_des_m,heading_des_rad,distance_error_m,priority_rank,obstacle_active,"
                         "avoiding_ids,plan_age_steps,solve_us,iterations,solver_status,cost", 0),
            0u);
  int rows = 0;
  for (std::string line; std::getline(log, line);) ++rows;
  EXPECT_EQ(rows, 20 * 2);  // 20 steps, 2 UAVs

  std::ifstream js(out / "summary.json");
  const auto s = nlohmann::json::parse(js);
  EXPECT_EQ(s["scenario"], "small");
  EXPECT_EQ(s["mode"], "inprocess");
  EXPECT_EQ(s["clock"], "lockstep");
  EXPECT_TRUE(s["qos_profile"].is_null());
  EXPECT_EQ(s["steps"], 20);
  EXPECT_EQ(s["uavs"].size(), 2u);
  for (const char* key : {"dt_s", "wall_s", "formation_tolerance_m", "min_separation_m", "min_separation_pair",
                          "min_separation_t_s", "collisions", "min_obstacle_clearance_m",
                          "obstacle_incursions", "bound_violations"})
    EXPECT_TRUE(s.contains(key)) << key;
  for (const auto& u : s["uavs"])
    for (const char* key : {"id", "formation_time_s", "final_distance_error_m",
                            "max_distance_error_after_formation_m", "max_abs_cmd_roll_deg",
                            "obstacle_active_steps", "avoidance_steps", "solver_failures",
                            "iterations_p50", "solve_us", "plan_age_steps"})
      EXPECT_TRUE(u.contains(key)) << key;
  // d in 0..2: ages 1..3 only, and the first steps have no plan yet.
  for (const auto& u : s["uavs"])
    for (const auto& [age, count] : u["plan_age_steps"].items()) {
      EXPECT_GE(std::stoi(age), 1);
      EXPECT_LE(std::stoi(age), 3);
      EXPECT_GT(count.get<int>(), 0);
    }
}

TEST_F(SimCliTest, SameSeedsGiveTheSameRun) {
  const auto path = writeScenario(smallScenario());
  for (const char* name : {"a", "b"})
    ASSERT_EQ(runCommand({sim(), "-q", "--scenario", path.string(), "--out", (dir / name).string(), "--delay-seed",
                          "9"}).exit_code, 0);
  auto slurp = [](const fs::path& p) { std::ifstream f(p); std::stringstream ss; ss << f.rdbuf(); return ss.str(); };
  // solve_us differs run to run; compare the columns before it.
  auto trajectories = [&](const fs::path& p) {
    std::stringstream in(slurp(p)), out;
    for (std::string line; std::getline(in, line);) {
      std::size_t pos = 0;
      const auto before = static_cast<std::size_t>(skein::LogColumn::kSolveUs);
      for (std::size_t c = 0; c < before && pos != std::string::npos; ++c) pos = line.find(',', pos + 1);
      out << line.substr(0, pos) << "\n";
    }
    return out.str();
  };
  EXPECT_EQ(trajectories(dir / "a" / "log.csv"), trajectories(dir / "b" / "log.csv"));
}

// --- The run's files: streamed, refused early, write errors named -----------------------------

TEST_F(SimCliTest, AFinishedRunSaysSoInRunStatus) {
  const auto path = writeScenario(smallScenario());
  const auto r = runCommand({sim(), "-q", "--no-plots", "--scenario", path.string(), "--out", (dir / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir / "out" / "run_status.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["completed"], true);
  EXPECT_EQ(s["state"], "completed");
  EXPECT_EQ(s["steps_complete"], 20);
  EXPECT_EQ(s["exit_code"], 0);
}

// --out under a regular file (ENOTDIR; root cannot write there either): refused before flying.
TEST_F(SimCliTest, AnOutFolderThatCannotBeWrittenIsRefusedBeforeFlying) {
  const auto path = writeScenario(smallScenario());
  std::ofstream(dir / "file") << "x";
  const fs::path out = dir / "file" / "out";
  const auto r = runCommand({sim(), "--no-plots", "--scenario", path.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--out: output folder " + out.string() + ": Not a directory"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("scenario 'small'"), std::string::npos) << "it flew:\n" << r.output;
}

// log.csv on a full device (/dev/full: every write fails with ENOSPC).
TEST_F(SimCliTest, AFullDeviceIsNamedWithItsReason) {
  const auto path = writeScenario(smallScenario());
  fs::create_directories(dir / "out");
  fs::create_symlink("/dev/full", dir / "out" / "log.csv");
  const auto r = runCommand({sim(), "--no-plots", "--scenario", path.string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.exit_code, 5) << r.output;  // kExitOutputFailed
  EXPECT_NE(r.output.find((dir / "out" / "log.csv").string() + ": No space left on device"), std::string::npos)
      << r.output;
  std::ifstream in(dir / "out" / "run_status.json");
  const auto s = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s["completed"], false);
  EXPECT_EQ(s["exit_code"], 5);
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

// A SIGKILL mid-run leaves a log.csv of whole steps and a run_status.json that says it was running.
TEST_F(SimCliTest, ASigkillMidRunLeavesFilesThatParse) {
  std::string body = smallScenario();
  body.replace(body.find("duration_s: 10"), 14, "duration_s: 20000");  // 40000 steps
  const auto path = writeScenario(body);
  const fs::path out = dir / "out";
  skein::process::SpawnOptions o;
  o.output_file = (dir / "sim.log").string();
  skein::process::Child sim_run =
      skein::process::spawn({sim(), "-q", "--no-plots", "--scenario", path.string(), "--out", out.string()}, o);
  auto rows = [&] {
    std::ifstream in(out / "log.csv");
    int n = -1;  // the header
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (rows() < 20 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(sim_run.running()) << "the run ended before the kill";
  sim_run.signal(SIGKILL);
  sim_run.wait();

  std::ifstream in(out / "log.csv", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "log.csv ends on a partial row";
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);
  const auto columns = std::count(line.begin(), line.end(), ',');
  long n = 0;
  for (; std::getline(ss, line); ++n) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << "row " << n;
    EXPECT_EQ(std::stol(line.substr(0, line.find(','))), n / 2) << "row " << n;  // 2 UAVs a step
  }
  EXPECT_GE(n, 20);
  EXPECT_EQ(n % 2, 0) << "a step's rows are written together";
  std::ifstream st(out / "run_status.json");
  const auto s = nlohmann::json::parse(st, nullptr, false);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s["completed"], false);
  EXPECT_EQ(s["state"], "running");
  EXPECT_EQ(s["steps_total"], 40000);
}
