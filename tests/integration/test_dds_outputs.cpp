// Results that survive: skein-ground streams log.csv a whole step at a time and keeps
// run_status.json current (replaced atomically), so that a SIGKILL leaves files that parse and
// say the run did not finish; a write that fails names the file and the OS reason and ends the
// run at once (exit 5); an --out that cannot take files is refused before anything flies.
// Domains 40..44.
#include <sys/resource.h>

#include "dds_run_fixture.hpp"

namespace skein::test {
namespace {

constexpr int kOutputFailed = 5;  // kExitOutputFailed
constexpr int kBadInput = 2;

// log.csv as it is on disk: the header's columns, and whether every row is whole (ends in a
// newline, as many cells as the header). Rows per step and the steps present.
struct LogShape {
  std::size_t columns = 0;
  std::size_t rows = 0;
  bool whole = true;
  std::map<long, int> rows_per_step;
};

LogShape logShape(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LogShape s;
  if (text.empty() || text.back() != '\n') s.whole = false;
  std::stringstream ss(text);
  std::string line;
  if (!std::getline(ss, line)) return s;
  s.columns = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  while (std::getline(ss, line)) {
    ++s.rows;
    if (static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1 != s.columns) {
      s.whole = false;
      continue;
    }
    ++s.rows_per_step[std::stol(line.substr(0, line.find(',')))];
  }
  return s;
}

// Waits until log.csv holds at least `rows` rows (the run is flying). False after `limit`.
bool waitForRows(const fs::path& path, std::size_t rows, std::chrono::seconds limit = 90s) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(path, ec) && logShape(path).rows >= rows) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

// After a SIGKILL of the ground station: whole steps of five rows, and a status that says the
// run was going.
void expectSurvivingFiles(const fs::path& out) {
  const LogShape log = logShape(out / "log.csv");
  EXPECT_EQ(log.columns, static_cast<std::size_t>(skein::kLogColumnCount));
  EXPECT_TRUE(log.whole) << "log.csv ends on a partial row";
  ASSERT_FALSE(log.rows_per_step.empty());
  for (const auto& [k, n] : log.rows_per_step) EXPECT_EQ(n, 5) << "step " << k;
  EXPECT_EQ(log.rows_per_step.begin()->first, 0);
  EXPECT_EQ(log.rows_per_step.rbegin()->first + 1, static_cast<long>(log.rows_per_step.size()));  // no gap
  const auto status = readJsonFile(out / "run_status.json");
  ASSERT_TRUE(status.is_object()) << "run_status.json missing or not JSON";
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["state"], "running");
  EXPECT_EQ(status["steps_total"], 8000);
  EXPECT_LE(status["steps_complete"].get<long>(), static_cast<long>(log.rows_per_step.size()));
}

TEST_F(DdsRun, GroundStationSigkilledMidRunWithSpawnLeavesFilesThatParse) {
  Process g(ground(40, "out", {"--spawn", "--quiet"}, longArrow()), log("ground"));
  ASSERT_TRUE(waitForRows(dir / "out/log.csv", 50)) << g.output();
  ASSERT_TRUE(g.running()) << g.output();
  g.killGroup();  // the ground station; the agents it spawned die with it
  EXPECT_EQ(awaitOrphans(std::chrono::seconds(10)), 0) << "spawned agents outlived their ground station";
  expectSurvivingFiles(dir / "out");
}

TEST_F(DdsRun, GroundStationSigkilledMidRunWithAgentsStartedByHandLeavesFilesThatParse) {
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(41, id), log("agent" + std::to_string(id))));
  Process g(ground(41, "out", {"--quiet"}, longArrow()), log("ground"));
  ASSERT_TRUE(waitForRows(dir / "out/log.csv", 50)) << g.output();
  ASSERT_TRUE(g.running()) << g.output();
  g.signal(SIGKILL);
  ASSERT_TRUE(g.wait(10s).has_value());
  expectSurvivingFiles(dir / "out");
  for (auto& a : agents) EXPECT_TRUE(a->wait(30s).has_value()) << a->output();  // the ground is lost
}

// log.csv on a full device (/dev/full: every write fails with ENOSPC, as root too).
TEST_F(DdsRun, AFullDeviceIsNamedWithItsReasonAndEndsTheRun) {
  fs::create_directories(dir / "out");
  fs::create_symlink("/dev/full", dir / "out/log.csv");
  const int code = run(ground(42, "out", {"--spawn"}), "ground");
  EXPECT_EQ(code, kOutputFailed);
  const std::string text = output("ground");
  EXPECT_NE(text.find((dir / "out/log.csv").string() + ": No space left on device"), std::string::npos) << text;
  EXPECT_EQ(text.find("spawned"), std::string::npos) << "agents were started:\n" << text;
  const auto status = readJsonFile(dir / "out/run_status.json");
  ASSERT_TRUE(status.is_object());
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["exit_code"], kOutputFailed);
  EXPECT_EQ(status["steps_complete"], 0);
  EXPECT_NE(status["output_error"].get<std::string>().find("No space left on device"), std::string::npos);
}

// A write that fails mid-run (a file size limit: EFBIG) ends the run at once, the agents with it,
// and log.csv still ends on a whole step.
TEST_F(DdsRun, AWriteFailingMidRunEndsTheRunAtOnce) {
  std::vector<std::string> argv = ground(43, "out", {"--spawn", "--quiet"});
  argv.insert(argv.begin(), {"/usr/bin/prlimit", "--fsize=200000"});  // ~130 of 400 steps
  const int code = run(argv, "ground");
  EXPECT_EQ(code, kOutputFailed);
  const std::string text = output("ground");
  EXPECT_NE(text.find((dir / "out/log.csv").string() + ": File too large"), std::string::npos) << text;
  const LogShape log = logShape(dir / "out/log.csv");
  EXPECT_TRUE(log.whole);
  ASSERT_FALSE(log.rows_per_step.empty());
  for (const auto& [k, n] : log.rows_per_step) EXPECT_EQ(n, 5) << "step " << k;
  EXPECT_LT(log.rows_per_step.size(), 400u);
  const auto status = readJsonFile(dir / "out/run_status.json");
  ASSERT_TRUE(status.is_object());
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["state"], "failed");
  EXPECT_EQ(status["steps_complete"], static_cast<long>(log.rows_per_step.size()));
  EXPECT_NE(status["reason"].get<std::string>().find("log.csv: File too large"), std::string::npos);
}

// --out under a regular file (ENOTDIR; root cannot write there either): refused before
// anything flies, naming the folder.
TEST_F(DdsRun, AnOutFolderThatCannotBeWrittenIsRefusedBeforeFlying) {
  std::ofstream(dir / "file") << "x";
  const int code = run(ground(44, "file/out", {"--spawn"}), "ground");
  EXPECT_EQ(code, kBadInput);
  const std::string text = output("ground");
  EXPECT_NE(text.find("--out: output folder " + (dir / "file/out").string() + ": Not a directory"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("spawned"), std::string::npos) << "agents were started:\n" << text;
  EXPECT_FALSE(fs::exists(dir / "file/out/log.csv"));
}

}  // namespace
}  // namespace skein::test
