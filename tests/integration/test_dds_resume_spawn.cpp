// A --spawn run whose ground station is SIGKILLed mid-run: its agents die with it
// (PR_SET_PDEATHSIG); skein-ground --resume DIR starts them again and they rejoin from log.csv's
// last rows, exactly where the lost agents' vehicles were; the run completes and says that the
// rejoin is not bitwise. Domains 91 (lockstep) and 92 (realtime).
#include "dds_run_fixture.hpp"

namespace skein::test {
namespace {

class GroundResumeSpawn : public DdsRun {
 protected:
  // Flies `scenario` with --spawn (and `extra`), SIGKILLs the ground station once log.csv holds
  // `kill_after` steps, resumes it: the resumed run's exit code. `lost`: run_status.json then.
  int killAndResume(int domain, const std::string& scenario, const std::vector<std::string>& extra,
                    std::size_t kill_after, nlohmann::json& lost) {
    std::vector<std::string> args = {"--spawn", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    {
      Process g(ground(domain, "dds", args, scenario), log("ground0"));
      EXPECT_TRUE(waitForLineCount(dir / "dds/log.csv", 1 + 5 * kill_after)) << g.output();
      EXPECT_TRUE(g.running()) << "the run ended before it could be killed mid-run:\n" << g.output();
      g.signal(SIGKILL);
      EXPECT_TRUE(g.wait(10s).has_value());
    }
    lost = readJsonFile(dir / "dds/run_status.json");
    EXPECT_EQ(lost["state"], "running");
    std::this_thread::sleep_for(2s);  // the orphaned agents end (SIGTERM from PR_SET_PDEATHSIG)
    return run({bin("skein-ground"), "--resume", (dir / "dds").string(), "--quiet", "--no-plots"}, "resumed");
  }
  // The outage says who was respawned and that the run is not bitwise the uninterrupted one.
  static void expectRespawned(const nlohmann::json& status) {
    ASSERT_EQ(status["ground_outages"].size(), 1u) << status.dump(2);
    const auto& outage = status["ground_outages"][0];
    EXPECT_EQ(outage["respawned_ids"], nlohmann::json({1, 2, 3, 4, 5})) << outage.dump(2);
    EXPECT_EQ(outage["bitwise"], false);
    EXPECT_EQ(outage["resumed_at_step"], outage["from_step"]);  // nobody flew meanwhile
    EXPECT_EQ(outage["rows_lost"], 0);
  }
};

TEST_F(GroundResumeSpawn, LockstepTheAgentsAreStartedAgainAndRejoinWhereTheirVehiclesWere) {
  const std::string scenario = longArrow("1000");  // 2000 steps
  nlohmann::json lost;
  ASSERT_EQ(killAndResume(91, scenario, {}, 100, lost), 0);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true) << status.dump(2);
  expectRespawned(status);
  const long from = status["ground_outages"][0]["from_step"].get<long>();
  EXPECT_GE(from, 100);

  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--out", (dir / "sim").string(),
                 "--quiet", "--no-plots"},
                "sim"),
            0);  // skein-ground's QoS
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(dds.size(), 5u * 2000);  // every step of every UAV, once
  EXPECT_EQ(lineCount(dir / "dds/log.csv"), 1u + 5 * 2000);
  // Before the loss the run is skein-sim's; at the first resumed step every vehicle is exactly
  // where skein-sim's is (flown from its last row's state and command); then the controllers,
  // started afresh, differ.
  for (const auto& [key, row] : sim) {
    if (key.first > from) break;
    using C = LogColumn;
    for (const LogColumn c : {C::kX, C::kY, C::kHeading, C::kSpeed, C::kRoll})
      ASSERT_EQ(cell(row, c), cell(dds.at(key), c)) << "step " << key.first << " UAV " << key.second;
  }
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["steps"], 2000);
  EXPECT_EQ(summary["collisions"], 0);
  EXPECT_EQ(summary["ground_outages"], status["ground_outages"]);
}

TEST_F(GroundResumeSpawn, RealtimeTheClockStartsAgainAtTheLogsEndAndTheAgentsRejoinThere) {
  const std::string scenario = longArrow("60");  // 120 steps at x8: 7.5 s
  nlohmann::json lost;
  ASSERT_EQ(killAndResume(92, scenario, {"--clock", "realtime", "--time-scale", "8"}, 30, lost), 0);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true) << status.dump(2);
  expectRespawned(status);
  EXPECT_NE(status["start_time_ns"], lost["start_time_ns"]);  // mission time stood still meanwhile
  const Log dds = readLog(dir / "dds/log.csv");
  EXPECT_EQ(dds.size(), 5u * 120);
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["collisions"], 0);
}

}  // namespace
}  // namespace skein::test
