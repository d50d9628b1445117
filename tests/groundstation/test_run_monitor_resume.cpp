// RunMonitor resumed (skein-ground --resume) with a fake clock: the steps of log.csv are not
// flown again, the agents' telemetry history of the steps they flew meanwhile is taken, the
// first tick carries the plans of the step before it, and ticks go on from the log's end.
#include "support/run_monitor_fixture.hpp"

namespace skein::test {
namespace {

class RunMonitorResume : public RunMonitorTest {
 protected:
  // A resumed monitor whose log.csv holds `logged` steps, agents flying and matched.
  void resumeAt(std::int64_t logged, MonitorConfig c) {
    restart(c);
    monitor.resume(logged);
    statusOfAll(AgentState::kRunning);
    monitor.setMatching({3, 3, 3});
  }
  Verdict telemetryAt(int id, std::int64_t k) { return monitor.onTelemetry(telemetry(id, k), t); }
};

TEST_F(RunMonitorResume, TheFirstTickWaitsForThePlansOfTheLoggedStepBeforeIt) {
  resumeAt(2, config(true));
  EXPECT_EQ(telemetryAt(1, 0), Verdict::kDuplicate);  // the history reaches back before the log's end
  ASSERT_EQ(next().kind, Kind::kReady);
  EXPECT_EQ(next().kind, Kind::kWait);  // step 1 is in log.csv, but its plans are not here yet
  for (int id : {1, 2, 3}) EXPECT_EQ(telemetryAt(id, 1), Verdict::kDuplicate);
  // UAVs 1 and 2 flew step 2 on the lost ground station's tick; UAV 3 did not get it.
  EXPECT_EQ(telemetryAt(1, 2), Verdict::kAccepted);
  EXPECT_EQ(telemetryAt(2, 2), Verdict::kAccepted);
  const RunDecision d = expectTick(2);
  ASSERT_EQ(d.plans.size(), 3u);
  for (const RelayedPlan& p : d.plans) EXPECT_EQ(p.step, 1);
  EXPECT_EQ(monitor.resumedAtStep(), 2);
  EXPECT_EQ(telemetryAt(3, 2), Verdict::kAccepted);
  EXPECT_EQ(expectTick(3).plans.size(), 3u);
  telemetryOf(3);
  EXPECT_EQ(next().kind, Kind::kDone);
  EXPECT_EQ(monitor.completeSteps(), 4);
  EXPECT_EQ(monitor.records().size(), 6u);  // steps 2 and 3: the rest is in log.csv
  EXPECT_EQ(monitor.invalidSamples(), 0u);
}

TEST_F(RunMonitorResume, StepsFlownOnTheLostGroundStationsTicksAreNotTickedAsNew) {
  resumeAt(1, config());
  telemetryOf(1);  // every UAV flew step 1: the lost ground station ticked it, then died
  ASSERT_EQ(next().kind, Kind::kReady);
  EXPECT_EQ(expectTick(1).step, 1);  // ignored by the agents: it only completes the barrier
  EXPECT_EQ(expectTick(2).step, 2);
  EXPECT_EQ(monitor.resumedAtStep(), 2);
}

TEST_F(RunMonitorResume, TelemetryBeyondTheStepAfterTheLogsEndIsInvalid) {
  resumeAt(1, config());
  EXPECT_EQ(telemetryAt(1, 2), Verdict::kAccepted);  // the lost one ticked at most one step past its log
  EXPECT_EQ(telemetryAt(1, 3), Verdict::kInvalid);
  EXPECT_TRUE(noticed("step 3 is ahead of the lockstep step 0"));
}

TEST_F(RunMonitorResume, PlansThatNeverComeFailTheRunAfterTheStepTimeout) {
  resumeAt(2, config(true));
  for (int id : {1, 2}) EXPECT_EQ(telemetryAt(id, 1), Verdict::kDuplicate);
  ASSERT_EQ(next().kind, Kind::kReady);
  for (int s = 0; s < 10; ++s) {
    ASSERT_TRUE(monitor.onStatus(status(3, AgentState::kRunning), t));
    for (int id : {1, 2}) ASSERT_TRUE(monitor.onStatus(status(id, AgentState::kRunning), t));
    EXPECT_EQ(next().kind, Kind::kWait);
    advance(1);
  }
  advance(0.001);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "no telemetry for step 1 within 10 s from UAV 3");
}

TEST_F(RunMonitorResume, ObstacleUpdatesOfLoggedStepsAreNotPublishedAgain) {
  MonitorConfig c = config();
  c.obstacle_update_steps = {1, 3};
  resumeAt(2, c);
  ASSERT_EQ(next().kind, Kind::kReady);
  expectTick(2);
  telemetryOf(2);
  const RunDecision d = next();
  EXPECT_EQ(d.kind, Kind::kObstacles);
  EXPECT_EQ(d.update, 1u);
  expectTick(3);
}

// Lost after the last step was logged: the resumed one has nothing to tick and ends the run
// (its stop is what the agents wait for).
TEST_F(RunMonitorResume, ALogOfEveryStepEndsTheRunOnceTheAgentsAreThere) {
  resumeAt(4, config(true));
  ASSERT_EQ(next().kind, Kind::kReady);
  EXPECT_EQ(next().kind, Kind::kDone);
  EXPECT_EQ(monitor.completeSteps(), 4);
  EXPECT_TRUE(monitor.records().empty());
}

}  // namespace
}  // namespace skein::test
