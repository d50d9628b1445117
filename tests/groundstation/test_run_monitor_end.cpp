// RunMonitor (the ground station's protocol core) with a fake clock: lost, paused and stopped
// agents, the heartbeat, the end of the run, and the realtime clock.
#include "support/run_monitor_fixture.hpp"

namespace skein::test {
namespace {

// --- Lost agents --------------------------------------------------------------------------------

using RunMonitorLoss = RunMonitorTest;

// An agent started elsewhere and killed: only its silence tells.
TEST_F(RunMonitorLoss, AUavSilentForLongerThanTheHeartbeatTimeoutIsLost) {
  flyTo(1);
  for (int s = 0; s < 3; ++s) {
    advance(1);
    ASSERT_TRUE(monitor.onStatus(status(1, AgentState::kRunning), t));
    ASSERT_TRUE(monitor.onStatus(status(3, AgentState::kRunning), t));
    EXPECT_EQ(next().kind, Kind::kWait) << s;  // exactly 3 s of silence is not yet too long
  }
  advance(0.001);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "lost UAV 2 (pid 102 on host): not heard from for 3 s, at step 1");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({2}));
}

TEST_F(RunMonitorLoss, SilenceDuringTheStartupDoesNotCount) {
  statusOfAll(AgentState::kReady);
  monitor.setMatching({3, 3, 2});
  advance(20);
  EXPECT_EQ(next().kind, Kind::kWait);  // 20 s without a status: still starting up
  monitor.setMatching({3, 3, 3});
  ASSERT_EQ(next().kind, Kind::kReady);
  advance(3);
  expectTick(0);  // silence counts from the start of the steps
  advance(0.001);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "lost UAV 1 (pid 101 on host): not heard from for 3 s, at step 0");
}

TEST_F(RunMonitorLoss, AUavWhoseLivelinessEndsBeforeItsLastStepIsLost) {
  flyTo(2);
  monitor.onLivelinessLost(3, {}, t);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "lost UAV 3 (pid 103 on host): its DDS liveliness ended at step 2");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({3}));
}

TEST_F(RunMonitorLoss, LivelinessEndingAfterTheLastStepIsNoLoss) {
  flyTo(3);
  telemetryOf(3);
  EXPECT_EQ(next().kind, Kind::kDone);
  monitor.onLivelinessLost(2, {}, t);
  EXPECT_FALSE(monitor.failure());
}

// A spawned agent killed mid-run: its exit names it at once.
TEST_F(RunMonitorLoss, ASpawnedAgentExitingMidRunIsLost) {
  flyTo(1);
  monitor.onChildExit(3, 4242, "killed by signal 9 (Killed)", false, t);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "lost UAV 3 (pid 4242): the agent killed by signal 9 (Killed) at step 1");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({3}));
}

TEST_F(RunMonitorLoss, AnAgentFailingAfterItsLastStepIsOnlyAWarning) {
  flyTo(3);
  telemetryOf(3);
  ASSERT_EQ(next().kind, Kind::kDone);
  monitor.takeNotices();
  monitor.onChildExit(2, 4242, "exited with status 1", false, t);
  EXPECT_FALSE(monitor.failure());
  const std::vector<Notice> notices = monitor.takeNotices();
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_EQ(notices[0].level, Notice::Level::kWarn);
  EXPECT_EQ(notices[0].text, "UAV 2 (pid 4242) exited with status 1 after its last step");
}

TEST_F(RunMonitorLoss, AnAgentReportingFailedMidRunIsLost) {
  flyTo(2);
  StatusSample s = status(1, AgentState::kFailed);
  s.step = 1;
  s.reason = "solver diverged";
  ASSERT_TRUE(monitor.onStatus(s, t));
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "UAV 1 failed at step 2: solver diverged");
}

TEST_F(RunMonitorLoss, TheFirstProblemIsTheReasonAndTheOnlyLostUav) {
  flyTo(1);
  monitor.onLivelinessLost(2, {}, t);
  monitor.onChildExit(3, 4242, "exited with status 1", false, t);
  monitor.onStopSignal("SIGTERM");
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "lost UAV 2 (pid 102 on host): its DDS liveliness ended at step 1");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({2}));
  std::size_t errors = 0;
  for (const Notice& n : monitor.takeNotices()) errors += n.level == Notice::Level::kError;
  EXPECT_EQ(errors, 1u);
}

// A lockstep agent paused (SIGSTOP) for 4 s with generous timeouts: nothing is lost, the run goes
// on where it was when the agent comes back.
TEST_F(RunMonitorLoss, APausedAgentWithinTheTimeoutsIsWaitedFor) {
  MonitorConfig c = config();
  c.heartbeat_timeout_s = 60;
  c.step_timeout_s = 60;
  restart(c);
  flyTo(1);
  telemetryOf(1, {1, 2});
  for (int s = 0; s < 4; ++s) {
    advance(1);
    EXPECT_EQ(next().kind, Kind::kWait) << s;
  }
  telemetryOf(1, {3});
  expectTick(2);
  EXPECT_FALSE(monitor.failure());
}

// --- Stop and end -------------------------------------------------------------------------------

using RunMonitorEnd = RunMonitorTest;

TEST_F(RunMonitorEnd, AStopSignalEndsTheRunWithoutLosingAnyone) {
  flyTo(1);
  monitor.onStopSignal("SIGINT");
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "interrupted by SIGINT");
  EXPECT_TRUE(monitor.failure()->lost_ids.empty());
  EXPECT_EQ(next().kind, Kind::kFail);  // and stays ended
}

TEST_F(RunMonitorEnd, AStopSignalDuringTheStartupEndsItToo) {
  monitor.onStopSignal("SIGTERM");
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "interrupted by SIGTERM");
}

TEST_F(RunMonitorEnd, HeartbeatIsDueASixthOfTheTimeoutAfterTheLastTick) {
  advance(0.5);
  EXPECT_FALSE(monitor.takeHeartbeat(t));
  advance(0.001);
  EXPECT_TRUE(monitor.takeHeartbeat(t));
  EXPECT_FALSE(monitor.takeHeartbeat(t));
  advance(0.4);
  ready();
  expectTick(0);  // a tick is a heartbeat too
  advance(0.5);
  EXPECT_FALSE(monitor.takeHeartbeat(t));
}

TEST_F(RunMonitorEnd, FinalStatusesAreInOnceEveryAgentSaysDoneOrFailed) {
  flyTo(3);
  telemetryOf(3);
  ASSERT_EQ(next().kind, Kind::kDone);
  EXPECT_FALSE(monitor.finalStatusesIn());
  ASSERT_TRUE(monitor.onStatus(status(1, AgentState::kDone), t));
  ASSERT_TRUE(monitor.onStatus(status(2, AgentState::kFailed), t));
  EXPECT_FALSE(monitor.finalStatusesIn());
  StatusSample last = status(3, AgentState::kDone);
  last.delivery_counts = {0, 4, 2};
  last.delivery_count = 6;
  last.delivery_max_us = 900;
  ASSERT_TRUE(monitor.onStatus(last, t));
  EXPECT_TRUE(monitor.finalStatusesIn());
  EXPECT_EQ(monitor.uavs()[2].delivery_count, 6u);
  EXPECT_EQ(monitor.uavs()[2].delivery_counts, std::vector<std::uint32_t>({0, 4, 2}));
  last.delivery_count = 5;  // an older status arriving late does not replace the histogram
  last.delivery_counts = {5};
  ASSERT_TRUE(monitor.onStatus(last, t));
  EXPECT_EQ(monitor.uavs()[2].delivery_count, 6u);
}

// --- Realtime -----------------------------------------------------------------------------------

// Realtime at 10x: a step every 0.05 s; step 0 one second after the start.
class RunMonitorRealtime : public RunMonitorTest {
 protected:
  void SetUp() override {
    MonitorConfig c = config(false, true);
    c.time_scale = 10;
    c.heartbeat_timeout_s = 60;
    c.step_timeout_s = 0.98;  // 20 steps of lag
    c.obstacle_update_steps = {2};
    restart(c);
    ready();
    const RunDecision d = next();
    ASSERT_EQ(d.kind, Kind::kStartClock);
    start_ns = d.start_system_ns;
  }
  std::int64_t start_ns = 0;
};

TEST_F(RunMonitorRealtime, StepZeroIsOneSecondAfterTheAgentsAreReady) {
  EXPECT_EQ(start_ns, t.system_ns + kSec);
  EXPECT_TRUE(noticed("realtime x10: step 0 in 1.00 s, a step every 0.050 s"));
  const RunDecision d = next();
  ASSERT_EQ(d.kind, Kind::kWait);  // no reference is due 20 steps before step 0
  EXPECT_EQ(d.until_steady_ns, t.steady_ns + 12'000'000);  // a quarter period (12.5 ms, in ms)
}

TEST_F(RunMonitorRealtime, ReferencesGoOutThreeStepsAheadOfTheClock) {
  advance(1 - 2.9 * 0.05);  // step -2.9
  std::vector<RunDecision> a = answers();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kReference);
  EXPECT_EQ(a[0].step, 0);
  advance(0.05 * 2);  // step -0.9
  a = answers();
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[1].step, 2);
}

TEST_F(RunMonitorRealtime, AnObstacleMapGoesOutHalfAPeriodBeforeItsStep) {
  advance(1 + 0.05 * 1.4);  // step 1.4: every reference (0..3) is due, the map for step 2 not yet
  std::vector<RunDecision> a = answers();
  ASSERT_EQ(a.size(), 4u);
  for (const RunDecision& d : a) EXPECT_EQ(d.kind, Kind::kReference);
  advance(0.05 * 0.2);  // step 1.6
  a = answers();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, Kind::kObstacles);
  EXPECT_EQ(a[0].update, 0u);
}

TEST_F(RunMonitorRealtime, TelemetryOfAnyStepUpToTheClocksIsTakenAndEveryRowEndsTheRun) {
  advance(1 + 0.05 * 2.5);  // step 2.5 due: up to step 3 may be in
  EXPECT_EQ(monitor.onTelemetry(telemetry(1, 3), t), Verdict::kAccepted);  // no lockstep step in flight
  for (std::int64_t k = 0; k < 3; ++k) telemetryOf(k, {1});
  for (std::int64_t k = 0; k < 4; ++k) telemetryOf(k, {2, 3});
  EXPECT_EQ(monitor.stepsDone(), 4);
  EXPECT_EQ(next().kind, Kind::kDone);
}

// Realtime rows come in any step order: the complete steps are those before the first one that
// still misses a row.
TEST_F(RunMonitorRealtime, CompleteStepsWaitForTheSlowestUav) {
  advance(1 + 0.05 * 2);  // step 2 due
  telemetryOf(0, {1, 2, 3});
  telemetryOf(1, {1, 3});
  telemetryOf(2, {1, 2, 3});
  EXPECT_EQ(monitor.completeSteps(), 1);
  telemetryOf(1, {2});
  EXPECT_EQ(monitor.completeSteps(), 3);
}

TEST_F(RunMonitorRealtime, AUavLaggingTheClockByMoreThanTheStepTimeoutIsLost) {
  MonitorConfig c = config(false, true);
  c.steps = 100;
  c.step_timeout_s = 2;  // 4 steps of lag at 0.5 s a step
  c.heartbeat_timeout_s = 60;
  restart(c);
  ready();
  ASSERT_EQ(next().kind, Kind::kStartClock);
  advance(1 + 0.5 * 1);  // step 1 due
  telemetryOf(0, {1, 2, 3});
  telemetryOf(1, {1, 3});
  advance(0.5 * 3.9);  // step 4.9: UAV 2 is 3.9 steps behind
  for (const RunDecision& d : answers()) EXPECT_NE(d.kind, Kind::kFail);
  advance(0.5 * 0.2);  // step 5.1: 4.1 steps
  const std::vector<RunDecision> a = answers();
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.back().kind, Kind::kFail);
  EXPECT_EQ(reason(), "lost UAV 2: no telemetry for 4 steps (2 s) after step 0");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({2}));
}

TEST_F(RunMonitorRealtime, RowsStillMissingWellAfterTheLastStepFailTheRun) {
  advance(1 + 0.05 * 3);  // step 3 due
  for (std::int64_t k = 0; k < 4; ++k) telemetryOf(k, {1, 2});
  for (std::int64_t k = 0; k < 3; ++k) telemetryOf(k, {3});
  advance(0.05 * 20.9);  // step 23.9: before the last step (4) plus the lag (20)
  for (const RunDecision& d : answers()) EXPECT_NE(d.kind, Kind::kFail);
  advance(0.05 * 0.3);  // step 24.2
  const std::vector<RunDecision> a = answers();
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.back().kind, Kind::kFail);
  EXPECT_EQ(reason(), "the run ended with telemetry rows missing from UAV 3");
  EXPECT_EQ(monitor.failure()->missing_ids, std::vector<int>({3}));
  EXPECT_TRUE(monitor.failure()->lost_ids.empty());
}

}  // namespace
}  // namespace skein::test
