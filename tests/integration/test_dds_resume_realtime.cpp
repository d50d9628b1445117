// A realtime run whose ground station is SIGKILLed mid-run and restarted with --resume DIR: the
// agents (started by hand with --ground-timeout-s) fly on by the clock meanwhile, the resumed one
// reads back what their telemetry history still holds and names every row it no longer does, and
// the run completes on the lost one's clock. Domain 90.
#include "dds_run_fixture.hpp"

namespace skein::test {
namespace {

using GroundResumeRealtime = DdsRun;

// The ranges of an outage's "steps_lost" (a UAV each, from step `from` on, ended before
// `resumed_at`): how many rows they name and which (step, UAV).
void expectLostRowsNamed(const nlohmann::json& outage, long from, long resumed_at, long& named,
                         std::set<std::pair<long, int>>& lost_rows) {
  ASSERT_EQ(outage["steps_lost"].size(), 5u) << outage.dump(2);
  for (const auto& gap : outage["steps_lost"]) {
    EXPECT_EQ(gap["from_step"].get<long>(), from) << gap.dump();
    EXPECT_LT(gap["to_step"].get<long>(), resumed_at) << gap.dump();
    for (long k = gap["from_step"]; k <= gap["to_step"].get<long>(); ++k) lost_rows.insert({k, gap["id"].get<int>()});
    named += gap["to_step"].get<long>() - gap["from_step"].get<long>() + 1;
  }
}

TEST_F(GroundResumeRealtime, TheAgentsFlyOnAndTheResumedRunNamesTheRowsLostAndReadsBackTheRest) {
  constexpr int kDomain = 90;
  constexpr long kSteps = 240;  // 120 s at x8: 15 s of wall time
  const std::string scenario = longArrow("120");
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(kDomain, id, {"--ground-timeout-s", "60"}),
                                               log("agent" + std::to_string(id))));
  {
    Process g(ground(kDomain, "dds", {"--clock", "realtime", "--time-scale", "8", "--quiet"}, scenario),
              log("ground0"));
    ASSERT_TRUE(waitForLineCount(dir / "dds/log.csv", 1 + 5 * 40)) << g.output();
    ASSERT_TRUE(g.running()) << "the run ended before it could be killed mid-run:\n" << g.output();
    g.signal(SIGKILL);
    ASSERT_TRUE(g.wait(10s).has_value());
  }
  const auto lost = readJsonFile(dir / "dds/run_status.json");
  ASSERT_EQ(lost["state"], "running");
  ASSERT_TRUE(lost.contains("start_time_ns")) << lost.dump(2);
  // 5 s without a ground station: 80 steps at x8, more than the 56 of the realtime telemetry
  // history (telemetryHistoryDepth: the 3 s heartbeat timeout's 48 steps and 8).
  std::this_thread::sleep_for(5s);
  for (auto& a : agents) ASSERT_TRUE(a->running()) << a->output();

  EXPECT_EQ(run({bin("skein-ground"), "--resume", (dir / "dds").string(), "--quiet", "--no-plots"}, "resumed"), 0);
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), 0) << a->output();

  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true) << status.dump(2);
  EXPECT_EQ(status["start_time_ns"], lost["start_time_ns"]);  // the same clock
  ASSERT_EQ(status["ground_outages"].size(), 1u) << status.dump(2);
  const auto& outage = status["ground_outages"][0];
  const long from = outage["from_step"].get<long>();
  const long resumed_at = outage["resumed_at_step"].get<long>();
  EXPECT_GE(resumed_at, from + 80) << outage.dump(2);  // the clock went on
  EXPECT_GT(outage["rows_recovered"].get<long>(), 0) << outage.dump(2);
  // Every UAV's rows past its history are named: one range each, from the log's end on.
  long named = 0;
  std::set<std::pair<long, int>> lost_rows;
  ASSERT_NO_FATAL_FAILURE(expectLostRowsNamed(outage, from, resumed_at, named, lost_rows));
  EXPECT_EQ(outage["rows_lost"], named);
  // log.csv: every row but the named ones, once.
  const Log dds = readLog(dir / "dds/log.csv");
  EXPECT_EQ(lineCount(dir / "dds/log.csv"), 1u + dds.size());
  EXPECT_EQ(dds.size(), static_cast<std::size_t>(5 * kSteps - named));
  for (long k = 0; k < kSteps; ++k)
    for (int id = 1; id <= 5; ++id)
      EXPECT_EQ(dds.count({k, id}), lost_rows.count({k, id}) ? 0u : 1u) << "step " << k << " UAV " << id;
  std::set<long> steps_with_rows;
  for (const auto& [key, row] : dds) steps_with_rows.insert(key.first);
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["steps"], steps_with_rows.size());  // a step whose every row was lost is none
  EXPECT_EQ(summary["collisions"], 0);
  EXPECT_EQ(summary["ground_outages"], status["ground_outages"]);
}

}  // namespace
}  // namespace skein::test
