// RunMonitor (the ground station's protocol core) with a fake clock: the start-up, the lockstep
// barrier, the relayed plans and the per-sender bookkeeping of telemetry.
#include <algorithm>

#include "support/run_monitor_fixture.hpp"

namespace skein::test {
namespace {

// --- Start-up: who is waited for, and for how long ---------------------------------------------

using RunMonitorStartup = RunMonitorTest;

TEST_F(RunMonitorStartup, WaitsInPollsUntilTheStartupDeadline) {
  RunDecision d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, t.steady_ns + RunMonitor::kPollNs);
  advance(29.95);
  d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, t0.steady_ns + 30 * kSec);  // the deadline is nearer than a poll
}

// The ground station started long before its agents: they may come late, within --timeout-s.
TEST_F(RunMonitorStartup, AgentsAppearingLateAreWaitedFor) {
  advance(20);
  EXPECT_EQ(next().kind, Kind::kWait);
  ASSERT_TRUE(monitor.onStatus(status(1, AgentState::kPreparing), t));
  EXPECT_TRUE(noticed("UAV 1 appeared (pid 101 on host)"));
  advance(5);
  ready();
  EXPECT_TRUE(monitor.running());
}

TEST_F(RunMonitorStartup, ReadyAgentsWaitForEveryEndpointToMatch) {
  statusOfAll(AgentState::kReady);
  monitor.setMatching({3, 2, 3});  // one agent's reference reader not matched yet
  EXPECT_EQ(next().kind, Kind::kWait);
  monitor.setMatching({3, 3, 3});
  EXPECT_EQ(next().kind, Kind::kReady);
}

TEST_F(RunMonitorStartup, TimeoutNamesTheMissingAndTheUnreadyUavs) {
  ASSERT_TRUE(monitor.onStatus(status(1, AgentState::kReady), t));
  StatusSample two = status(2, AgentState::kPreparing);
  two.plan_writers = 1;
  two.reason = "waiting for the obstacle map";
  ASSERT_TRUE(monitor.onStatus(two, t));
  advance(29.9);
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(0.1);  // 30 s
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "UAVs that never appeared within 30 s: 3; not ready: UAV 2 matching its peers (plan "
                      "writers matched 1, readers 0 of 2; waiting for the obstacle map)");
  EXPECT_EQ(monitor.failure()->missing_ids, std::vector<int>({3}));
  EXPECT_TRUE(monitor.failure()->lost_ids.empty());
}

TEST_F(RunMonitorStartup, RelayedAgentsHaveNoPlanEndpointsToReport) {
  restart(config(true));
  ASSERT_TRUE(monitor.onStatus(status(1, AgentState::kWaitingMission), t));
  ASSERT_TRUE(monitor.onStatus(status(2, AgentState::kReady), t));
  ASSERT_TRUE(monitor.onStatus(status(3, AgentState::kReady), t));
  advance(30);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "not ready: UAV 1 waiting for the mission");
}

TEST_F(RunMonitorStartup, TimeoutWithOnlyEndpointsUnmatched) {
  statusOfAll(AgentState::kReady);
  monitor.setMatching({3, 3, 2});
  advance(30);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "the ground station's endpoints were not matched by every agent within 30 s");
}

TEST_F(RunMonitorStartup, AnotherRunsAgentIsIgnoredAndOneWithoutAMissionOnlyAppears) {
  EXPECT_FALSE(monitor.onStatus(status(1, AgentState::kReady, 99), t));
  EXPECT_FALSE(monitor.onStatus(status(9, AgentState::kReady), t));  // not in the roster
  EXPECT_FALSE(monitor.uavs()[0].appeared);
  // It appears, but claims nothing (it holds no mission yet): its liveliness is not watched.
  EXPECT_FALSE(monitor.onStatus(status(1, AgentState::kReady, 0), t));
  EXPECT_TRUE(monitor.uavs()[0].appeared);
  EXPECT_FALSE(monitor.origins().held(1));
  EXPECT_EQ(monitor.uavs()[0].state, AgentState::kWaitingMission);  // a state of no run yet
}

TEST_F(RunMonitorStartup, AnAgentFailingBeforeTheStartFailsTheRun) {
  StatusSample s = status(2, AgentState::kFailed);
  s.reason = "no plan writer";
  ASSERT_TRUE(monitor.onStatus(s, t));
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "UAV 2 failed at step 0: no plan writer");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({2}));
}

// --- The lockstep barrier -----------------------------------------------------------------------

using RunMonitorLockstep = RunMonitorTest;

TEST_F(RunMonitorLockstep, StepZeroIsTickedAsSoonAsEveryAgentIsReady) {
  ready();
  const RunDecision d = expectTick(0);
  EXPECT_TRUE(d.plans.empty());
  EXPECT_EQ(monitor.stepInFlight(), 0);
}

TEST_F(RunMonitorLockstep, StepKIsTickedOnlyWithEveryUavsTelemetryOfKMinus1) {
  flyTo(1);
  telemetryOf(1, {1, 3});
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_EQ(monitor.stepsDone(), 1);
  telemetryOf(1, {2});
  expectTick(2);
  EXPECT_EQ(monitor.stepsDone(), 2);
}

TEST_F(RunMonitorLockstep, TheLastStepsTelemetryEndsTheRunWithEveryRecordInOrder) {
  flyTo(3);
  for (int id : {3, 2, 1}) ASSERT_EQ(monitor.onTelemetry(telemetry(id, 3), t), Verdict::kAccepted);
  EXPECT_EQ(next().kind, Kind::kDone);
  EXPECT_TRUE(monitor.ended());
  EXPECT_FALSE(monitor.failure());
  EXPECT_EQ(monitor.stepsDone(), 4);
  const std::vector<StepRecord> records = monitor.takeRecords();
  ASSERT_EQ(records.size(), 12u);
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(records[i].step, static_cast<std::int64_t>(i / 3)) << i;
    EXPECT_EQ(records[i].id, static_cast<int>(i % 3) + 1) << i;
  }
}

// log.csv is streamed by the steps the monitor calls complete: every UAV's row of it in.
TEST_F(RunMonitorLockstep, AStepIsCompleteOnceEveryUavsTelemetryOfItIsIn) {
  flyTo(1);
  EXPECT_EQ(monitor.completeSteps(), 1);
  telemetryOf(1, {1, 3});
  EXPECT_EQ(monitor.completeSteps(), 1);
  telemetryOf(1, {2});
  EXPECT_EQ(monitor.completeSteps(), 2);
  EXPECT_EQ(monitor.records().size(), 6u);
}

TEST_F(RunMonitorLockstep, StepLatencyRunsFromTheTickToTheLastTelemetry) {
  ready();
  expectTick(0);
  advance(0.1);
  telemetryOf(0, {1, 2});
  advance(0.15);
  telemetryOf(0, {3});
  expectTick(1);
  ASSERT_EQ(monitor.stepLatenciesUs().size(), 1u);
  EXPECT_DOUBLE_EQ(monitor.stepLatenciesUs()[0], 250000.0);
}

// A UAV that still sends its status but no telemetry: the step timeout names it.
TEST_F(RunMonitorLockstep, NoTelemetryWithinTheStepTimeoutLosesTheLateUavs) {
  flyTo(1);
  const std::int64_t ticked = t.steady_ns;
  telemetryOf(1, {1});
  for (int s = 1; s < 10; ++s) {
    advance(1);
    statusOfAll(AgentState::kRunning);
    EXPECT_EQ(next().kind, Kind::kWait) << s;
  }
  advance(0.95);
  RunDecision d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, ticked + 10 * kSec);
  advance(0.05);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "no telemetry for step 1 within 10 s from UAV 2, 3");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({2, 3}));
}

TEST_F(RunMonitorLockstep, TelemetryAheadOfTheStepInFlightIsRefused) {
  EXPECT_EQ(monitor.onTelemetry(telemetry(2, 0), t), Verdict::kInvalid);  // nothing ticked yet
  EXPECT_TRUE(noticed("step 0 is ahead of the lockstep step -1"));
  ready();
  expectTick(0);
  EXPECT_EQ(monitor.onTelemetry(telemetry(2, 1), t), Verdict::kInvalid);
  // Counted per writer among the rejected, not as invalid (they are well-formed).
  ASSERT_EQ(monitor.rejectedWriters().size(), 1u);
  EXPECT_EQ(monitor.rejectedWriters()[0].count, 2u);
  // The real samples still count: the ahead one did not shadow them.
  telemetryOf(0);
  expectTick(1);
  telemetryOf(1);
  expectTick(2);
}

TEST_F(RunMonitorLockstep, ADuplicateIsNotCountedTwiceButIsASignOfLife) {
  ready();
  expectTick(0);
  telemetryOf(0, {1});
  advance(1);
  EXPECT_EQ(monitor.onTelemetry(telemetry(1, 0), t), Verdict::kDuplicate);
  EXPECT_EQ(monitor.uavs()[0].received, 1);
  EXPECT_EQ(monitor.uavs()[0].heard_ns, t.steady_ns);
  EXPECT_EQ(next().kind, Kind::kWait);  // 2 and 3 still owe step 0
}

// A rogue publisher with the run's id: invalid samples are dropped, counted per sender, logged
// once per sender, and the run goes on.
TEST_F(RunMonitorLockstep, InvalidSamplesAreCountedPerSenderAndLoggedOnce) {
  ready();
  expectTick(0);
  monitor.takeNotices();  // "UAV n appeared"
  TelemetrySample bad = telemetry(2, 0);
  bad.bad = "telemetry of UAV 2: plan of UAV 2 step 0: positions[1] is not finite";
  EXPECT_EQ(monitor.onTelemetry(bad, t), Verdict::kInvalid);
  EXPECT_EQ(monitor.onTelemetry(bad, t), Verdict::kInvalid);
  EXPECT_EQ(monitor.onTelemetry(telemetry(9, 0), t), Verdict::kInvalid);
  EXPECT_EQ(monitor.onTelemetry(telemetry(1, 0, 99), t), Verdict::kIgnored);  // another run's
  EXPECT_EQ(monitor.invalidSamples(), 3u);
  EXPECT_EQ(monitor.invalidBySource(),
            (std::map<std::string, std::uint64_t>{{"telemetry:2", 2}, {"telemetry:9", 1}}));
  const std::vector<Notice> notices = monitor.takeNotices();
  ASSERT_EQ(notices.size(), 2u);
  EXPECT_EQ(notices[0].level, Notice::Level::kWarn);
  EXPECT_EQ(notices[0].text, "dropped an invalid telemetry sample from UAV 2: " + bad.bad +
                                 " (further ones from this sender are counted, not logged)");
  EXPECT_NE(notices[1].text.find("UAV 9 is not in the mission"), std::string::npos);
  EXPECT_EQ(monitor.uavs()[1].received, 0);  // the bad sample of UAV 2 was never taken
  telemetryOf(0);
  expectTick(1);
}

// A status that fails its check (dds::checkStatus) is counted under "status:id" and dropped: it
// neither makes its UAV appear nor counts as a sign of life, nor does its text reach the result.
TEST_F(RunMonitorLockstep, InvalidStatusIsCountedAndDropped) {
  StatusSample bad = status(2, AgentState::kFailed);
  bad.reason = "not UTF-8";
  bad.bad = "status of UAV 2: host: (9 bytes) (expected UTF-8 text)";
  EXPECT_FALSE(monitor.onStatus(bad, t));
  EXPECT_FALSE(monitor.uavs()[1].appeared);
  EXPECT_EQ(monitor.invalidBySource(), (std::map<std::string, std::uint64_t>{{"status:2", 1}}));
  const std::vector<Notice> notices = monitor.takeNotices();
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_EQ(notices[0].text, "dropped an invalid status sample from UAV 2: " + bad.bad +
                                 " (further ones from this sender are counted, not logged)");
  ready();  // the run goes on with UAV 2's valid statuses
  expectTick(0);
}

TEST_F(RunMonitorLockstep, ObstacleMapsDueGoOutBeforeTheirTick) {
  MonitorConfig c = config();
  c.obstacle_update_steps = {0, 2};
  restart(c);
  ready();
  RunDecision d = next();
  EXPECT_EQ(d.kind, Kind::kObstacles);
  EXPECT_EQ(d.update, 0u);
  expectTick(0);
  telemetryOf(0);
  expectTick(1);
  telemetryOf(1);
  d = next();
  EXPECT_EQ(d.kind, Kind::kObstacles);
  EXPECT_EQ(d.update, 1u);
  expectTick(2);
  ASSERT_EQ(monitor.stepLatenciesUs().size(), 2u);  // step 1 ended once, not once per answer
}

// --- Relayed plans ------------------------------------------------------------------------------

using RunMonitorRelay = RunMonitorTest;

TEST_F(RunMonitorRelay, TickKCarriesEveryUavsPlanOfStepKMinus1AsReceived) {
  restart(config(true));
  ready();
  EXPECT_TRUE(expectTick(0).plans.empty());
  telemetryOf(0, {3, 1, 2});
  const RunDecision d = expectTick(1);
  ASSERT_EQ(d.plans.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(d.plans[i].id, static_cast<int>(i) + 1);  // roster order
    EXPECT_EQ(d.plans[i].step, 0);
  }
  telemetryOf(1);
  const RunDecision d2 = expectTick(2);
  ASSERT_EQ(d2.plans.size(), 3u);
  for (const RelayedPlan& p : d2.plans) EXPECT_EQ(p.step, 1);
}

// The adapter keeps the plan of the accepted sample only: a duplicate must say so and relay nothing more.
TEST_F(RunMonitorRelay, ADuplicateDoesNotReplaceTheRelayedPlan) {
  restart(config(true));
  ready();
  expectTick(0);
  telemetryOf(0);
  EXPECT_EQ(monitor.onTelemetry(telemetry(2, 0), t), Verdict::kDuplicate);
  const RunDecision d = expectTick(1);
  ASSERT_EQ(d.plans.size(), 3u);
  EXPECT_EQ(d.plans[1].id, 2);
  EXPECT_EQ(d.plans[1].step, 0);
}

TEST_F(RunMonitorRelay, DirectPlansAreNeverRelayed) {
  ready();
  expectTick(0);
  telemetryOf(0);
  EXPECT_TRUE(expectTick(1).plans.empty());
}

}  // namespace
}  // namespace skein::test
