// A lost UAV taken up again by a restarted agent (RunMonitor, fake clock): with rejoin_timeout_s
// the lockstep barrier waits for it (nothing is flown or logged for it meanwhile), repeats the
// tick in flight once a new participant holds its id, and fails naming it when the time is up;
// in realtime the others fly on and the steps it missed have no row. Every outage is recorded.
#include <algorithm>

#include "support/run_monitor_fixture.hpp"
#include "support/sender_keys.hpp"

namespace {

using namespace skein;
using namespace skein::test;

class RunMonitorRejoin : public RunMonitorTest {
 protected:
  void SetUp() override {
    MonitorConfig c = config(true);  // relayed lockstep, the default
    c.rejoin_timeout_s = 10;
    restart(c);
  }
  StatusSample statusFrom(int id, AgentState state, std::uint8_t who) {
    StatusSample s = status(id, state);
    s.from = key(who);
    s.pid = 100 * who + id;
    return s;
  }
  Verdict telemetryFrom(int id, std::int64_t step, std::uint8_t who) {
    TelemetrySample s = telemetry(id, step);
    s.from = key(who);
    return monitor.onTelemetry(s, t);
  }
  // UAVs 1, 2, 3 held by participants 1, 2, 3: every step's telemetry in up to the tick of `last`.
  void flyWithHoldersTo(std::int64_t last) {
    for (int id : {1, 2, 3})
      ASSERT_TRUE(monitor.onStatus(statusFrom(id, AgentState::kReady, static_cast<std::uint8_t>(id)), t));
    monitor.setMatching({3, 3, 3});
    ASSERT_EQ(next().kind, Kind::kReady);
    expectTick(0);
    for (std::int64_t k = 1; k <= last; ++k) {
      for (int id : {1, 2, 3}) ASSERT_EQ(telemetryFrom(id, k - 1, static_cast<std::uint8_t>(id)), Verdict::kAccepted);
      expectTick(k);
    }
  }
  // Time passes; UAVs 1 and 2 keep sending their statuses (they are not silent).
  void pass(double s) {
    for (; s > 1e-9; s -= std::min(s, 1.0)) {
      advance(std::min(s, 1.0));
      for (int id : {1, 2})
        ASSERT_TRUE(monitor.onStatus(statusFrom(id, AgentState::kRunning, static_cast<std::uint8_t>(id)), t));
    }
  }
  // UAV 3's holder is lost at step 2 (its telemetry of step 1 was the last): its state goes out.
  void loseUav3AtStep2() {
    flyWithHoldersTo(2);
    for (int id : {1, 2}) ASSERT_EQ(telemetryFrom(id, 2, static_cast<std::uint8_t>(id)), Verdict::kAccepted);
    monitor.onLivelinessLost(3, key(3), t);
    const RunDecision d = next();
    ASSERT_EQ(d.kind, Kind::kHoldState);
    EXPECT_EQ(d.uav, 3);
    EXPECT_FALSE(monitor.failure());
  }
};

TEST_F(RunMonitorRejoin, TheBarrierWaitsForALostUavThatRejoinsAndTheRunGoesOn) {
  loseUav3AtStep2();
  EXPECT_TRUE(noticed("lost UAV 3 (pid 303 on host): its DDS liveliness ended at step 2: waiting up to 10 s"));
  pass(9.5);  // nearly the step timeout (10 s after tick 2): the outage's time does not count
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_EQ(monitor.stepInFlight(), 2);
  // The restarted agent: a new participant, bound at once (the id was released).
  ASSERT_TRUE(monitor.onStatus(statusFrom(3, AgentState::kReady, 9), t));
  EXPECT_TRUE(noticed("UAV 3 rejoins (pid 903 on host"));
  EXPECT_EQ(monitor.origins().holder(3), key(9));
  EXPECT_EQ(next().kind, Kind::kRetick);  // the tick in flight again, for the agent that missed it
  EXPECT_EQ(next().kind, Kind::kWait);
  pass(0.6);
  const RunDecision again = next();
  EXPECT_EQ(again.kind, Kind::kRetick);  // every beat until its telemetry is in
  EXPECT_EQ(again.step, 2);
  EXPECT_EQ(telemetryFrom(3, 2, 9), Verdict::kAccepted);
  const RunDecision d = expectTick(3);
  EXPECT_EQ(d.plans.size(), 3u);  // every UAV's plan of step 2, the rejoined one's too
  for (int id : {1, 2, 3}) ASSERT_EQ(telemetryFrom(id, 3, id == 3 ? 9 : static_cast<std::uint8_t>(id)), Verdict::kAccepted);
  EXPECT_EQ(next().kind, Kind::kDone);
  ASSERT_EQ(monitor.outages().size(), 1u);
  const Outage& o = monitor.outages()[0];
  EXPECT_EQ(o.id, 3);
  EXPECT_EQ(o.lost_at_step, 2);
  EXPECT_EQ(o.rejoined_at_step, 2);
  EXPECT_EQ(o.steps_missing, 0);  // lockstep: nothing went on without it
  EXPECT_NEAR(o.outage_s, 10.1, 1e-9);  // lost to its first telemetry back
  EXPECT_EQ(monitor.takeRecords().size(), 12u);  // every row, none invented
  EXPECT_TRUE(monitor.refusedClaims().empty());
}

TEST_F(RunMonitorRejoin, ALostUavNotBackInTimeFailsTheRunNamingIt) {
  loseUav3AtStep2();
  pass(9.999);
  EXPECT_EQ(next().kind, Kind::kWait);
  pass(0.001);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "UAV 3 did not rejoin within 10 s (lost UAV 3 (pid 303 on host): its DDS liveliness "
                      "ended at step 2)");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({3}));
  ASSERT_EQ(monitor.outages().size(), 1u);
  EXPECT_EQ(monitor.outages()[0].rejoined_at_step, -1);
}

TEST_F(RunMonitorRejoin, ARejoinedAgentThatSendsNothingFailsAtTheStepTimeout) {
  loseUav3AtStep2();
  pass(5);
  ASSERT_TRUE(monitor.onStatus(statusFrom(3, AgentState::kReady, 9), t));
  for (int i = 0; i < 120; ++i) {
    pass(0.1);
    ASSERT_TRUE(monitor.onStatus(statusFrom(3, AgentState::kReady, 9), t));
    if (next().kind == Kind::kFail) break;
  }
  EXPECT_EQ(reason(), "no telemetry for step 2 within 10 s from UAV 3");
}

TEST_F(RunMonitorRejoin, ASecondLossIsASecondOutage) {
  loseUav3AtStep2();
  ASSERT_TRUE(monitor.onStatus(statusFrom(3, AgentState::kReady, 9), t));
  ASSERT_EQ(next().kind, Kind::kRetick);
  ASSERT_EQ(telemetryFrom(3, 2, 9), Verdict::kAccepted);
  expectTick(3);
  // Lost again, by its silence this time; a third participant takes it up.
  for (int id : {1, 2}) ASSERT_EQ(telemetryFrom(id, 3, static_cast<std::uint8_t>(id)), Verdict::kAccepted);
  advance(2);
  for (int id : {1, 2}) ASSERT_TRUE(monitor.onStatus(statusFrom(id, AgentState::kRunning, static_cast<std::uint8_t>(id)), t));
  advance(1.001);
  const RunDecision hold = next();
  ASSERT_EQ(hold.kind, Kind::kHoldState);
  EXPECT_EQ(hold.uav, 3);
  ASSERT_TRUE(monitor.onStatus(statusFrom(3, AgentState::kReady, 8), t));
  ASSERT_EQ(next().kind, Kind::kRetick);
  ASSERT_EQ(telemetryFrom(3, 3, 8), Verdict::kAccepted);
  EXPECT_EQ(next().kind, Kind::kDone);
  ASSERT_EQ(monitor.outages().size(), 2u);
  EXPECT_EQ(monitor.outages()[1].lost_at_step, 3);
  EXPECT_EQ(monitor.outages()[1].rejoined_at_step, 3);
  EXPECT_NE(monitor.outages()[1].cause.find("not heard from for 3 s"), std::string::npos);
}

TEST_F(RunMonitorRejoin, TheOldHoldersLateLivelinessLossDoesNotLoseTheRejoinedUav) {
  loseUav3AtStep2();
  ASSERT_TRUE(monitor.onStatus(statusFrom(3, AgentState::kReady, 9), t));
  monitor.onLivelinessLost(3, key(3), t);  // the dead participant's lease, reported late
  monitor.onChildExit(3, 303, "killed by signal 9 (Killed)", false, t);
  EXPECT_EQ(next().kind, Kind::kRetick);
  EXPECT_EQ(monitor.outages().size(), 1u);
  EXPECT_FALSE(monitor.failure());
}

TEST_F(RunMonitorRejoin, WithoutARejoinTimeoutALostUavEndsTheRunAsBefore) {
  MonitorConfig c = config(true);
  restart(c);
  flyWithHoldersTo(2);
  monitor.onLivelinessLost(3, key(3), t);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "lost UAV 3 (pid 303 on host): its DDS liveliness ended at step 2");
  EXPECT_TRUE(monitor.outages().empty());
}

TEST_F(RunMonitorRejoin, InRealtimeTheOthersFlyOnAndTheMissedStepsHaveNoRow) {
  restart(realtimeConfig(60, 0.98));  // 20 steps of lag
  for (int id : {1, 2, 3})
    ASSERT_TRUE(monitor.onStatus(statusFrom(id, AgentState::kReady, static_cast<std::uint8_t>(id)), t));
  monitor.setMatching({3, 3, 3});
  ASSERT_EQ(next().kind, Kind::kReady);
  ASSERT_EQ(next().kind, Kind::kStartClock);
  advance(1);  // step 0
  for (int id : {1, 2, 3}) ASSERT_EQ(telemetryFrom(id, 0, static_cast<std::uint8_t>(id)), Verdict::kAccepted);
  monitor.onChildExit(3, 303, "killed by signal 9 (Killed)", false, t);
  ASSERT_EQ(next().kind, Kind::kHoldState);
  std::vector<std::int64_t> held;  // the steps of UAV 3's held plans
  auto answers = [&] {
    for (RunDecision d = next(); d.kind != Kind::kWait; d = next()) {
      if (d.kind == Kind::kDone) return d.kind;
      if (d.kind == Kind::kHeldPlan) {
        EXPECT_EQ(d.uav, 3);
        held.push_back(d.step);
      }
      EXPECT_TRUE(d.kind == Kind::kReference || d.kind == Kind::kHoldState || d.kind == Kind::kHeldPlan) << reason();
      if (d.kind == Kind::kFail) return d.kind;
    }
    return Kind::kWait;
  };
  for (std::int64_t k = 1; k < 30; ++k) {
    advance(0.05);
    for (int id : {1, 2}) ASSERT_EQ(telemetryFrom(id, k, static_cast<std::uint8_t>(id)), Verdict::kAccepted);
    ASSERT_EQ(answers(), Kind::kWait);  // 29 steps without UAV 3: more than the lag allowed, but it is lost
  }
  EXPECT_EQ(monitor.completeSteps(), 1);  // steps 1..29 wait for UAV 3
  // Its slot is held for the neighbours: a plan of every step while it is away.
  ASSERT_EQ(held.size(), 29u);
  EXPECT_EQ(held.front(), 1);
  EXPECT_EQ(held[1], 2);
  EXPECT_EQ(held.back(), 29);
  // Back at step 30: steps 1..29 have no row of it.
  advance(0.05);
  ASSERT_EQ(telemetryFrom(3, 30, 9), Verdict::kAccepted);
  EXPECT_EQ(monitor.completeSteps(), 30);
  advance(0.05 * 9);  // step 39 due
  for (std::int64_t k = 30; k < 40; ++k)
    for (int id : {1, 2, 3})
      if (k > 30 || id != 3) ASSERT_EQ(telemetryFrom(id, k, id == 3 ? 9 : static_cast<std::uint8_t>(id)), Verdict::kAccepted);
  EXPECT_EQ(answers(), Kind::kDone) << reason();
  EXPECT_EQ(held.size(), 29u);  // none once it is back
  ASSERT_EQ(monitor.outages().size(), 1u);
  EXPECT_EQ(monitor.outages()[0].lost_at_step, 1);
  EXPECT_EQ(monitor.outages()[0].rejoined_at_step, 30);
  EXPECT_EQ(monitor.outages()[0].steps_missing, 29);
  EXPECT_EQ(monitor.takeRecords().size(), 3u + 2 * 29 + 3 * 10);
}

// Before a silent UAV counts as lost (here: a minute of heartbeat timeout), its slot is held once
// its telemetry lags by more than kHoldLagSteps; the run does not wait for it any longer than today.
TEST_F(RunMonitorRejoin, InRealtimeASilentUavsSlotIsHeldBeforeItCountsAsLost) {
  restart(realtimeConfig(60, 10));
  for (int id : {1, 2, 3})
    ASSERT_TRUE(monitor.onStatus(statusFrom(id, AgentState::kReady, static_cast<std::uint8_t>(id)), t));
  monitor.setMatching({3, 3, 3});
  ASSERT_EQ(next().kind, Kind::kReady);
  ASSERT_EQ(next().kind, Kind::kStartClock);
  advance(1);
  for (int id : {1, 2, 3}) ASSERT_EQ(telemetryFrom(id, 0, static_cast<std::uint8_t>(id)), Verdict::kAccepted);
  std::vector<std::int64_t> held;
  for (std::int64_t k = 1; k <= 8; ++k) {
    advance(0.05);
    for (int id : {1, 2}) ASSERT_EQ(telemetryFrom(id, k, static_cast<std::uint8_t>(id)), Verdict::kAccepted);
    for (RunDecision d = next(); d.kind != Kind::kWait; d = next()) {
      ASSERT_NE(d.kind, Kind::kFail) << reason();
      if (d.kind == Kind::kHeldPlan) held.push_back(d.step);
    }
  }
  EXPECT_EQ(held, std::vector<std::int64_t>({5, 6, 7, 8}));  // from more than 4 steps behind
  EXPECT_TRUE(monitor.outages().empty());
}

}  // namespace
