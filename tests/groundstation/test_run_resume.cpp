// What skein-ground --resume reads back from a lost ground station's folder (run_resume.hpp):
// log.csv's whole steps, bit for bit, a step cut by the crash left out and written again by the
// appending RunLogWriter; run_status.json of a run that is still going.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "skein/eval/metrics.hpp"
#include "skein/results/run_files.hpp"
#include "skein/results/run_resume.hpp"

namespace skein::test {
namespace {

namespace fs = std::filesystem;

class RunResumeTest : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() /
                 ("skein_run_resume_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                  "_" + std::to_string(::getpid()));
  const std::vector<int> roster = {2, 1};
  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string text(const fs::path& p) const {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // A row with values that only a round-trip exact reader gets back.
  static StepRecord row(std::int64_t step, int id) {
    StepRecord r;
    r.step = step;
    r.t_s = 0.5 * static_cast<double>(step);
    r.id = id;
    r.state.x_m = 0.1 + 0.2 * id;
    r.state.y_m = -1e-300 * static_cast<double>(step);
    r.state.heading_rad = 1.0 / 3.0;
    r.command(kCmdSpeed) = 150.0 + 1e-13;
    r.avoiding_ids = {1, 3};
    r.plan_ages_steps = {1, 2, 4};
    r.solve_us = 123.45;
    r.solver_status = SolverStatus::kMaxIterations;
    r.fallback_used = step % 2 == 1;
    r.safety_rows = 7;
    r.safety_violation_m = 0.0125;
    return r;
  }
  void writeSteps(std::int64_t steps) const {
    RunLogWriter log(dir, roster);
    for (std::int64_t k = 0; k < steps; ++k)
      for (int id : roster) log.add(row(k, id));
    log.writeSteps(steps);
  }
};

TEST_F(RunResumeTest, TheLogsRowsReadBackWriteTheSameTextAgain) {
  writeSteps(3);
  const LoggedSteps logged = readLoggedSteps(dir, roster);
  EXPECT_EQ(logged.steps, 3);
  EXPECT_EQ(logged.bytes, text(dir / "log.csv").size());
  EXPECT_GT(logged.last_write_unix_s, 0);
  std::string again = logCsvHeader();
  for (const StepRecord& r : logged.records) again += logCsvRow(r);
  EXPECT_EQ(again, text(dir / "log.csv"));
}

TEST_F(RunResumeTest, AStepCutByTheCrashIsLeftOutThenAppendedWhole) {
  writeSteps(3);
  const std::string whole = text(dir / "log.csv");
  const std::size_t step2 = whole.find("\n2,") + 1;
  // The lost ground station's last write: step 2's first row and a part of its second.
  std::ofstream(dir / "log.csv", std::ios::binary) << whole.substr(0, whole.size() - 20);
  const LoggedSteps logged = readLoggedSteps(dir, roster);
  EXPECT_EQ(logged.steps, 2);
  EXPECT_EQ(logged.bytes, step2);
  EXPECT_EQ(logged.records.size(), 4u);
  RunLogWriter log(dir, roster, logged.steps, logged.bytes);
  for (int id : roster) log.add(row(2, id));
  log.writeSteps(3);
  EXPECT_EQ(text(dir / "log.csv"), whole);
}

TEST_F(RunResumeTest, RowsOutOfStepOrRosterOrderAreRefusedNamingTheLine) {
  writeSteps(1);
  std::ofstream(dir / "log.csv", std::ios::app) << logCsvRow(row(1, 1));  // UAV 2 comes first
  try {
    readLoggedSteps(dir, roster);
    FAIL() << "accepted";
  } catch (const ResumeError& e) {
    EXPECT_NE(std::string(e.what()).find("log.csv:4: column step: row of step 1, UAV 1: expected step 1, UAV 2"),
              std::string::npos)
        << e.what();
  }
}

// A realtime log: rows lost in outages leave steps with rows missing, or none. A step is taken
// once a later step's row follows it; the file's last step only whole.
TEST_F(RunResumeTest, ARealtimeLogsGapsAreTakenAndItsLastStepOnlyWhole) {
  const std::string through4 = logCsvHeader() + logCsvRow(row(0, 2)) + logCsvRow(row(0, 1)) + logCsvRow(row(1, 2)) +
                               logCsvRow(row(4, 1));
  std::ofstream(dir / "log.csv", std::ios::binary) << through4 << logCsvRow(row(5, 2));
  const LoggedSteps logged = readLoggedSteps(dir, roster, true);
  EXPECT_EQ(logged.steps, 5);  // step 5 may be cut by the crash: left out
  EXPECT_EQ(logged.bytes, through4.size());
  ASSERT_EQ(logged.records.size(), 4u);
  EXPECT_EQ(logged.records[3].step, 4);
  EXPECT_EQ(logged.records[3].id, 1);
  EXPECT_THROW(readLoggedSteps(dir, roster), ResumeError);  // a lockstep log has no gaps

  std::ofstream(dir / "log.csv", std::ios::binary) << through4 << logCsvRow(row(4, 2));  // after UAV 1
  try {
    readLoggedSteps(dir, roster, true);
    FAIL() << "accepted";
  } catch (const ResumeError& e) {
    EXPECT_NE(std::string(e.what()).find("log.csv:6: column step: row of step 4, UAV 2: out of step and roster order"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(RunResumeTest, OnlyARunStillGoingCanBeResumed) {
  std::ofstream(dir / "run_status.json") << R"({"state": "failed", "reason": "lost UAV 3"})";
  EXPECT_THROW(readResumableStatus(dir), ResumeError);
  std::ofstream(dir / "run_status.json") << R"({"state": "running", "run_id": "5"})";
  EXPECT_THROW(readResumableStatus(dir), ResumeError);  // no "resume" settings
  std::ofstream(dir / "run_status.json") << R"({"state": "running", "run_id": "5", "resume": {}})";
  EXPECT_EQ(readResumableStatus(dir)["run_id"], "5");
}

}  // namespace
}  // namespace skein::test
