// parseCommandLine, every program's: a bad command line exits 2, and numeric options refuse what
// CLI11 would let through (NaN and infinities past every range check, "-1" read as 2^64 - 1).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "skein/process/cli.hpp"

namespace {

class CommandLineTest : public ::testing::Test {
 protected:
  std::optional<int> parse(std::vector<std::string> args) {
    app_ = std::make_unique<CLI::App>("test");
    app_->add_option("--timeout-s", timeout_s_)->check(CLI::Range(0.5, 100.0));
    app_->add_option("--run-id", run_id_);
    app_->add_option("--offset", offset_);
    app_->add_option("--seeds", seeds_);
    app_->add_option("--name", name_);
    args.insert(args.begin(), "prog");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    const auto rc = skein::parseCommandLine(*app_, static_cast<int>(argv.size()), argv.data());
    err_ = testing::internal::GetCapturedStderr() + testing::internal::GetCapturedStdout();
    return rc;
  }
  std::unique_ptr<CLI::App> app_;
  double timeout_s_ = 1;
  std::uint64_t run_id_ = 0;
  int offset_ = 0;
  std::vector<std::uint64_t> seeds_;
  std::string name_, err_;
};

TEST_F(CommandLineTest, GoodValuesParse) {
  EXPECT_EQ(parse({"--timeout-s", "2.5", "--run-id", "7", "--offset", "-3", "--seeds", "1", "2", "--name", "nan"}),
            std::nullopt)
      << err_;
  EXPECT_EQ(timeout_s_, 2.5);
  EXPECT_EQ(run_id_, 7u);
  EXPECT_EQ(offset_, -3);  // a signed option may be negative
  EXPECT_EQ(name_, "nan");  // a text option is not a number
}

TEST_F(CommandLineTest, NonFiniteNumbersAreRefusedNamingTheOption) {
  for (const char* v : {"nan", "NaN", "inf", "-inf", "infinity"}) {
    EXPECT_EQ(parse({"--timeout-s", v}), std::optional<int>(skein::kExitBadInput)) << v;
    EXPECT_NE(err_.find("--timeout-s"), std::string::npos) << err_;  // named (inf by the range check)
    EXPECT_NE(err_.find(v), std::string::npos) << err_;
  }
}

TEST_F(CommandLineTest, NanPassesNoRangeCheckButIsRefused) {
  EXPECT_EQ(parse({"--timeout-s", "nan"}), std::optional<int>(skein::kExitBadInput));
  EXPECT_NE(err_.find("--timeout-s nan: expected a finite number"), std::string::npos) << err_;
  EXPECT_EQ(parse({"--offset", "nan"}), std::optional<int>(skein::kExitBadInput));  // CLI11's own
}

TEST_F(CommandLineTest, NegativeUnsignedValuesAreRefused) {
  EXPECT_EQ(parse({"--run-id", "-1"}), std::optional<int>(skein::kExitBadInput));
  EXPECT_NE(err_.find("--run-id -1: expected a number >= 0"), std::string::npos) << err_;
  EXPECT_EQ(parse({"--seeds", "1", "-3"}), std::optional<int>(skein::kExitBadInput));
  EXPECT_NE(err_.find("--seeds -3"), std::string::npos) << err_;
}

TEST_F(CommandLineTest, UnknownOptionsExitTwoAndHelpExitsZero) {
  EXPECT_EQ(parse({"--bogus"}), std::optional<int>(skein::kExitBadInput));
  EXPECT_EQ(parse({"--help"}), std::optional<int>(0));
}

}  // namespace
