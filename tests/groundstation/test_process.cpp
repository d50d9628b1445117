// skein::process: exit codes, output to a file, a missing program, termination, and the Child
// that kills what it still owns when it goes.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest-spi.h>

#include "skein/process/process.hpp"
#include "support/run_command.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using skein::process::Child;
using skein::process::spawn;
using skein::process::SpawnError;
using skein::process::SpawnOptions;

namespace {

fs::path tempFile(const std::string& name) {
  return fs::path(::testing::TempDir()) / ("process_" + std::to_string(::getpid()) + "_" + name);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Whether `pid` is gone (or a zombie, left to whoever it was reparented to).
bool gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

}  // namespace

TEST(Process, ExitCodes) {
  EXPECT_EQ(spawn({"/bin/true"}).wait().code(), 0);
  EXPECT_TRUE(spawn({"/bin/true"}).wait().success());
  const auto f = spawn({"/bin/false"}).wait();
  EXPECT_EQ(f.code(), 1);
  EXPECT_FALSE(f.success());
  EXPECT_EQ(f.describe(), "exited with status 1");
  EXPECT_EQ(spawn({"/bin/sh", "-c", "exit 3"}).wait().code(), 3);
}

TEST(Process, ProgramFoundInPath) {
  SpawnOptions o;
  o.search_path = true;
  EXPECT_EQ(spawn({"true"}, o).wait().code(), 0);
}

TEST(Process, OutputToAFileEnvironmentAndWorkingDirectory) {
  const fs::path log = tempFile("out.log");
  SpawnOptions o;
  o.output_file = log.string();
  o.env = {{"SKEIN_PROCESS_TEST", "value 1"}};
  o.working_dir = "/";
  EXPECT_EQ(spawn({"/bin/sh", "-c", "echo out; echo err >&2; echo \"$SKEIN_PROCESS_TEST\"; pwd; read x || echo eof"},
                  o)
                .wait()
                .code(),
            0);
  EXPECT_EQ(slurp(log), "out\nerr\nvalue 1\n/\neof\n");
  fs::remove(log);
}

TEST(Process, MissingProgramIsAClearError) {
  try {
    spawn({"/nonexistent/skein-nothing", "--flag"});
    FAIL() << "no error";
  } catch (const SpawnError& e) {
    EXPECT_EQ(e.error, ENOENT);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/skein-nothing"), std::string::npos) << e.what();
  }
  SpawnOptions o;
  o.search_path = true;
  EXPECT_THROW(spawn({"skein-no-such-program"}, o), SpawnError);
  o.search_path = false;
  o.output_file = "/nonexistent/dir/log";
  EXPECT_THROW(spawn({"/bin/true"}, o), SpawnError);
}

TEST(Process, SleepTerminatedAndReaped) {
  Child c = spawn({"/bin/sleep", "30"});
  EXPECT_TRUE(c.running());
  EXPECT_FALSE(c.waitFor(50ms).has_value());
  const auto t0 = std::chrono::steady_clock::now();
  const auto e = c.terminate(5s);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_EQ(e.code(), 128 + SIGTERM);
  EXPECT_EQ(e.describe().rfind("killed by signal 15", 0), 0u) << e.describe();
  EXPECT_FALSE(c.running());
  EXPECT_TRUE(gone(c.pid()));  // reaped: not even a zombie
}

TEST(Process, TerminateEscalatesToSigkill) {
  Child c = spawn({"/bin/sh", "-c", "trap '' TERM; sleep 30"});
  std::this_thread::sleep_for(200ms);  // the trap is set
  EXPECT_EQ(c.terminate(300ms).code(), 128 + SIGKILL);
}

TEST(Process, DestructorKillsWhatIsStillRunning) {
  pid_t pid = -1;
  {
    Child c = spawn({"/bin/sleep", "30"});
    pid = c.pid();
    ASSERT_GT(pid, 0);
    EXPECT_FALSE(gone(pid));
  }
  EXPECT_TRUE(gone(pid));
}

TEST(Process, DestructorKillsTheGroup) {
  const fs::path log = tempFile("group.log");
  pid_t grandchild = -1;
  {
    SpawnOptions o;
    o.own_group = true;
    o.output_file = log.string();
    Child c = spawn({"/bin/sh", "-c", "sleep 30 & echo $!; wait"}, o);
    for (int i = 0; i < 200 && slurp(log).empty(); ++i) std::this_thread::sleep_for(10ms);
    grandchild = std::stoi(slurp(log));
    EXPECT_FALSE(gone(grandchild));
  }
  // Killed with its parent's group; reparented (to init, or a subreaper), reaped there.
  for (int i = 0; i < 200 && !gone(grandchild); ++i) std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(gone(grandchild));
  fs::remove(log);
}

TEST(Process, WaitForAnyExitNamesTheChildWithoutReapingIt) {
  Child slow = spawn({"/bin/sleep", "30"});
  Child quick = spawn({"/bin/sh", "-c", "exit 4"});
  EXPECT_EQ(skein::process::waitForAnyExit(), quick.pid());
  EXPECT_EQ(quick.tryWait().value().code(), 4);
}

// A CLI test's program that hangs is killed with what it started, and the test fails saying so.
TEST(Process, RunCommandKillsAHungProgramAndFailsTheTest) {
  skein::test::CommandResult r;
  EXPECT_NONFATAL_FAILURE(r = skein::test::runCommand({"/bin/sh", "-c", "echo started; sleep 60 & wait"}, "", 1s),
                          "still running after 1 s, killed");
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.exit_code, 128 + SIGKILL);
  EXPECT_EQ(r.output, "started\n");
}

TEST(Process, RunCommandReturnsTheExitCodeAndOutputOfAQuickProgram) {
  const auto r = skein::test::runCommand({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.output, "out\nerr\n");
}
