// The run's files as the run goes (run_files.hpp): log.csv streamed a whole step at a time,
// run_status.json replaced atomically, the output folder checked. Write errors are produced
// honestly, as root too: /dev/full (ENOSPC) and a file size limit (EFBIG).
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "skein/results/run_files.hpp"
#include "skein/results/run_output.hpp"

namespace skein::test {
namespace {

namespace fs = std::filesystem;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const fs::path& p) {
  std::vector<std::string> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

StepRecord row(std::int64_t step, int id) {
  StepRecord r;
  r.step = step;
  r.t_s = 0.5 * static_cast<double>(step);
  r.id = id;
  return r;
}

// Writes beyond `bytes` fail with EFBIG in this process while it lives (SIGXFSZ ignored).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    ::getrlimit(RLIMIT_FSIZE, &old_);
    rlimit r = old_;
    r.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &r);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

class RunFilesTest : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("skein_run_files_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
           std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  // Files in dir other than `keep` (temporary or probe files left behind).
  std::vector<std::string> strays(const std::set<std::string>& keep) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir))
      if (!keep.count(e.path().filename().string())) out.push_back(e.path().filename().string());
    return out;
  }
};

TEST_F(RunFilesTest, TheLogGetsWholeStepsInStepAndRosterOrder) {
  RunLogWriter log(dir, {3, 1, 2});
  EXPECT_EQ(lines(dir / "log.csv").size(), 1u);  // the header, at once
  for (const auto& [k, id] : std::vector<std::pair<int, int>>{{1, 2}, {0, 2}, {0, 1}, {0, 3}}) log.add(row(k, id));
  log.writeSteps(1);
  EXPECT_EQ(log.stepsWritten(), 1);
  std::vector<std::string> l = lines(dir / "log.csv");
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[0] + "\n", logCsvHeader());
  EXPECT_EQ(l[1] + "\n", logCsvRow(row(0, 3)));
  EXPECT_EQ(l[2] + "\n", logCsvRow(row(0, 1)));
  EXPECT_EQ(l[3] + "\n", logCsvRow(row(0, 2)));
  log.writeAll();  // step 1 is incomplete: written at the end all the same
  l = lines(dir / "log.csv");
  ASSERT_EQ(l.size(), 5u);
  EXPECT_EQ(l[4] + "\n", logCsvRow(row(1, 2)));
}

TEST_F(RunFilesTest, ALogOnAFullDeviceNamesTheFileAndTheReason) {
  fs::create_symlink("/dev/full", dir / "log.csv");
  try {
    RunLogWriter log(dir, {1});
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "log.csv").string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
}

TEST_F(RunFilesTest, AFailedStepIsCutBackAndEveryLaterWriteFails) {
  RunLogWriter log(dir, {1, 2});
  log.add(row(0, 1));
  log.add(row(0, 2));
  log.writeSteps(1);
  const auto whole = fs::file_size(dir / "log.csv");
  for (int id : {1, 2}) {
    StepRecord r = row(1, id);
    r.avoiding_ids.assign(200, 7);  // a long row: the limit falls inside the step
    log.add(r);
  }
  {
    FileSizeLimit limit(whole + 300);
    EXPECT_THROW(log.writeSteps(2), OutputError);
  }
  EXPECT_EQ(fs::file_size(dir / "log.csv"), whole);  // ends on step 0's last row
  EXPECT_EQ(log.stepsWritten(), 1);
  try {
    log.writeAll();
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(std::strerror(EFBIG)), std::string::npos) << e.what();
  }
}

TEST_F(RunFilesTest, AnAtomicWriteReplacesTheFileAndLeavesNothingElse) {
  writeFileAtomically(dir / "a.json", "{\"v\": 1}\n");
  writeFileAtomically(dir / "a.json", "{\"v\": 2}\n");
  EXPECT_EQ(readText(dir / "a.json"), "{\"v\": 2}\n");
  EXPECT_TRUE(strays({"a.json"}).empty());
}

TEST_F(RunFilesTest, AFailedAtomicWriteLeavesTheOldFile) {
  writeFileAtomically(dir / "a.json", "old\n");
  {
    FileSizeLimit limit(100);
    try {
      writeFileAtomically(dir / "a.json", std::string(1000, 'x'));
      FAIL() << "no error";
    } catch (const OutputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / "a.json").string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(std::strerror(EFBIG)), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(readText(dir / "a.json"), "old\n");
  EXPECT_TRUE(strays({"a.json"}).empty());
}

TEST_F(RunFilesTest, TheOutputFolderIsCreatedAndProbed) {
  checkOutputFolder(dir / "a" / "b");
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  EXPECT_TRUE(fs::is_empty(dir / "a" / "b"));  // the probe is gone
}

TEST_F(RunFilesTest, AnOutputFolderUnderAFileIsRefusedNamingIt) {
  std::ofstream(dir / "file") << "x";
  try {
    checkOutputFolder(dir / "file" / "out");
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "file" / "out").string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOTDIR)), std::string::npos) << e.what();
  }
}

TEST_F(RunFilesTest, TheStatusSaysRunningUntilTheEnd) {
  RunStatusFile status(dir, {{"run_id", "42"}}, 10, std::chrono::hours(1));
  status.progress("starting", 0);
  nlohmann::json j = readJsonFile(dir / "run_status.json");
  EXPECT_EQ(j["state"], "starting");
  EXPECT_EQ(j["completed"], false);
  EXPECT_TRUE(j["last_complete_step"].is_null());
  status.progress("running", 3);  // a new state: written at once
  status.progress("running", 4);  // within the period: not
  j = readJsonFile(dir / "run_status.json");
  EXPECT_EQ(j["state"], "running");
  EXPECT_EQ(j["steps_complete"], 3);
  EXPECT_EQ(j["last_complete_step"], 2);
  EXPECT_EQ(j["steps_total"], 10);
  EXPECT_EQ(j["run_id"], "42");
  status.finish({{"exit_code", 0}, {"reason", "mission complete"}}, true, 10);
  j = readJsonFile(dir / "run_status.json");
  EXPECT_EQ(j["state"], "completed");
  EXPECT_EQ(j["completed"], true);
  EXPECT_EQ(j["last_complete_step"], 9);
  EXPECT_EQ(j["reason"], "mission complete");
  EXPECT_TRUE(strays({"run_status.json"}).empty());
}

}  // namespace
}  // namespace skein::test
