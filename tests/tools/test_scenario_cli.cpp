// skein-scenario as a user meets it: --help, a generated file that loads, bad options with a
// clear message and exit 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_generator.hpp"
#include "support/generator_fixture.hpp"
#include "support/run_command.hpp"

using namespace skein;
using skein::test::basePath;
using skein::test::CommandResult;
using skein::test::gen;
using skein::test::readFile;
using Args = std::vector<std::string>;

namespace {
CommandResult runScenarioCli(Args args) {
  args.insert(args.begin(), SKEIN_SCENARIO_BIN);
  return skein::test::runCommand(args);
}
}  // namespace

TEST(ScenarioCli, HelpGenerateAndBadOptions) {
  const CommandResult help = runScenarioCli({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--layout"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("--seed"), std::string::npos) << help.output;

  const std::string out = ::testing::TempDir() + "cli_gen_" + std::to_string(::getpid()) + ".yaml";
  const CommandResult ok =
      runScenarioCli({"--base", basePath(), "--uavs", "12", "--layout", "grid", "--seed", "4", "--out", out});
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  Scenario sc;
  ASSERT_NO_THROW(sc = loadScenario(out));
  EXPECT_EQ(sc.uavs.size(), 12u);
  // The same as the library call, byte for byte (seeded, deterministic).
  EXPECT_EQ(readFile(out), gen(12, FormationLayout::kGrid, 4).yaml);
  std::remove(out.c_str());

  const CommandResult stdout_run = runScenarioCli({"-q", "--base", basePath(), "--uavs", "3", "--out", "-"});
  EXPECT_EQ(stdout_run.exit_code, 0);
  EXPECT_EQ(stdout_run.output, gen(3, FormationLayout::kV, 1).yaml);

  struct Bad {
    Args args;
    std::string expected;
  } bad[] = {
      {{"--base", basePath(), "--uavs", "0", "--out", "/dev/null"}, "--uavs"},
      {{"--base", basePath(), "--uavs", "129", "--out", "/dev/null"}, "1 to 128"},
      {{"--base", basePath(), "--uavs", "5", "--layout", "diamond", "--out", "/dev/null"}, "'v' or 'grid'"},
      {{"--base", basePath(), "--uavs", "5", "--obstacles", "grow", "--out", "/dev/null"}, "'shift' or 'scale'"},
      {{"--base", basePath(), "--uavs", "5", "--spacing-m", "300", "--out", "/dev/null"}, "--spacing-m"},
      {{"--base", "/nonexistent.yaml", "--uavs", "5", "--out", "/dev/null"}, "cannot open"},
      {{"--base", basePath(), "--uavs", "five", "--out", "/dev/null"}, "--uavs"},
      {{"--uavs", "5", "--out", "/dev/null"}, "--base"},
      {{"--base", basePath(), "--uavs", "5", "--out", "/nonexistent-dir/x.yaml"}, "cannot write"},
  };
  for (const Bad& b : bad) {
    const std::string args = skein::process::commandLine(b.args);
    const CommandResult r = runScenarioCli(b.args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(b.expected), std::string::npos) << args << "\n" << r.output;
  }
}
