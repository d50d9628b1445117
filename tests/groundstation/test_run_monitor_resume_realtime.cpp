// RunMonitor resumed in realtime (skein-ground --resume of a realtime run) with a fake clock: the
// agents flew on by the clock while no ground station listened; their telemetry history (oldest
// first) is taken, what it no longer holds is named per UAV and step, and the run goes on at the
// step due by the clock.
#include "support/run_monitor_fixture.hpp"

namespace skein::test {
namespace {

class RunMonitorResumeRealtime : public RunMonitorTest {
 protected:
  // `steps` steps of 0.05 s (x10); log.csv holds `logged` steps; step 0 was `ago_s` ago.
  void resumeAt(std::int64_t logged, double ago_s, std::vector<std::int64_t> updates = {}, std::int64_t steps = 40) {
    MonitorConfig c = config(false, true);
    c.steps = steps;
    c.time_scale = 10;
    c.step_timeout_s = 1;  // 20 steps of lag
    c.heartbeat_timeout_s = 60;
    c.obstacle_update_steps = std::move(updates);
    restart(c);
    monitor.resume(logged, t.system_ns - nsOf(ago_s));
    statusOfAll(AgentState::kRunning);
    monitor.setMatching({3, 3, 3});
  }
  Verdict telemetryAt(int id, std::int64_t k) { return monitor.onTelemetry(telemetry(id, k), t); }
};

TEST_F(RunMonitorResumeRealtime, TheHistoryIsTakenAndTheRowsItNoLongerHoldsAreNamedPerUavAndStep) {
  resumeAt(10, 1.0, {5, 15});  // step 20 is due
  ASSERT_EQ(next().kind, Kind::kReady);
  const std::vector<RunDecision> first = answers();
  // No new clock: step 0's time is the run's. The update of step 15, due while no ground
  // station was there, goes out at once; that of step 5 was published by the lost one.
  ASSERT_FALSE(first.empty());
  std::vector<std::int64_t> references;
  int maps = 0;
  for (const RunDecision& d : first) {
    EXPECT_NE(d.kind, Kind::kStartClock);
    EXPECT_NE(d.kind, Kind::kHeldPlan) << d.uav;  // their slots are flown, not held
    if (d.kind == Kind::kReference) references.push_back(d.step);
    if (d.kind == Kind::kObstacles) {
      EXPECT_EQ(d.update, 1u);
      ++maps;
    }
  }
  EXPECT_EQ(maps, 1);
  ASSERT_FALSE(references.empty());
  EXPECT_EQ(references.front(), 20);  // the past steps' references are of no use
  EXPECT_EQ(monitor.resumedAtStep(), 20);

  EXPECT_EQ(telemetryAt(1, 9), Verdict::kDuplicate);  // in log.csv
  for (std::int64_t k = 10; k <= 20; ++k) EXPECT_EQ(telemetryAt(1, k), Verdict::kAccepted);  // all recovered
  for (std::int64_t k = 15; k <= 20; ++k) EXPECT_EQ(telemetryAt(2, k), Verdict::kAccepted);  // 10..14 gone
  EXPECT_EQ(monitor.completeSteps(), 10);  // UAV 3's history is not here yet
  for (std::int64_t k = 18; k <= 20; ++k) EXPECT_EQ(telemetryAt(3, k), Verdict::kAccepted);
  EXPECT_EQ(monitor.completeSteps(), 21);
  ASSERT_EQ(monitor.groundGaps().size(), 2u);
  EXPECT_EQ(monitor.groundGaps()[0].id, 2);
  EXPECT_EQ(monitor.groundGaps()[0].from_step, 10);
  EXPECT_EQ(monitor.groundGaps()[0].to_step, 14);
  EXPECT_EQ(monitor.groundGaps()[1].id, 3);
  EXPECT_EQ(monitor.groundGaps()[1].from_step, 10);
  EXPECT_EQ(monitor.groundGaps()[1].to_step, 17);
  EXPECT_TRUE(noticed("UAV 3: its telemetry of steps 10..17 was flown while no ground station listened"));
  EXPECT_EQ(monitor.rowsRecovered(), 10 + 5 + 2);  // steps 10..19 read back from the history

  advance(0.05 * 19);  // step 39 due
  for (std::int64_t k = 21; k < 40; ++k) telemetryOf(k);
  const std::vector<RunDecision> last = answers();
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(last.back().kind, Kind::kDone) << reason();
  EXPECT_EQ(monitor.takeRecords().size(), 11u + 6 + 3 + 3 * 19);
}

// A UAV that sends nothing after the resume is not lagging (its history may be on the way; step 0
// of the lagging rule is long past) and its slot is not held, up to the step timeout.
TEST_F(RunMonitorResumeRealtime, AUavSilentAfterTheResumeFailsTheRunAfterTheStepTimeoutNotBefore) {
  resumeAt(2, 1.5, {}, 100);  // step 30 due: 28 steps past the log, more than the 20 of lag allowed
  ASSERT_EQ(next().kind, Kind::kReady);
  for (int s = 0; s < 9; ++s) {
    for (int id : {1, 2}) EXPECT_EQ(telemetryAt(id, 30 + 2 * s), Verdict::kAccepted);  // the step due
    for (const RunDecision& d : answers()) {
      EXPECT_NE(d.kind, Kind::kFail) << reason();
      EXPECT_NE(d.kind, Kind::kHeldPlan) << d.uav;
    }
    advance(0.1);
  }
  advance(0.2);
  const std::vector<RunDecision> late = answers();
  ASSERT_FALSE(late.empty());
  EXPECT_EQ(late.back().kind, Kind::kFail);
  EXPECT_EQ(reason(), "UAV 3 sent no telemetry within 1 s of the resume");
  ASSERT_EQ(monitor.groundGaps().size(), 2u);  // UAVs 1 and 2: steps 2..29
  EXPECT_EQ(monitor.groundGaps()[0].to_step, 29);
}

// Lockstep resumes name no gap: the barrier waited for every row.
TEST_F(RunMonitorResumeRealtime, ALockstepResumeHasNoGroundGaps) {
  monitor.resume(1);
  statusOfAll(AgentState::kRunning);
  monitor.setMatching({3, 3, 3});
  ASSERT_EQ(next().kind, Kind::kReady);
  telemetryOf(1);
  expectTick(1);
  EXPECT_TRUE(monitor.groundGaps().empty());
}

}  // namespace
}  // namespace skein::test
