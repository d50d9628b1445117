// AgentSession driven by a fake clock: how a run ends (the ground station's stop, a signal, the
// flush after the last step), when the ground station counts as lost, the heartbeat, and
// realtime stepping on the system clock.
#include "support/agent_session_fixture.hpp"

namespace {

using namespace skein;
using namespace skein::test;

class SessionEnd : public AgentSessionTest {};
class SessionGroundLoss : public AgentSessionTest {};
class SessionRealtime : public AgentSessionTest {};

// --- stop ---------------------------------------------------------------------------------------

TEST_F(SessionEnd, TheGroundStationsStopMidRunEndsIt) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  EXPECT_FALSE(session.onTick(stopTick("UAV 3 lost"), t));
  EXPECT_TRUE(session.mustEnd());
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kStoppedByGround);
  EXPECT_EQ(d.message, "the ground station stopped the run at step 1: UAV 3 lost");
  EXPECT_EQ(next().kind, Kind::kEnd);  // the answer stays
}

TEST_F(SessionEnd, TheStopAfterTheLastStepIsTheNormalEnd) {
  ready();
  flyAllSteps();
  EXPECT_EQ(next().kind, Kind::kStepsDone);
  const Decision d = next();
  ASSERT_EQ(d.kind, Kind::kWait);  // for the stop
  session.onTick(stopTick("done"), t);
  EXPECT_EQ(next().kind, Kind::kDone);
  EXPECT_TRUE(session.stopReceived());
  EXPECT_EQ(session.takeStatus(t)->state, AgentState::kDone);
}

TEST_F(SessionEnd, WithoutAStopTheFlushGivesUpAfterTenSeconds) {
  ready();
  flyAllSteps();
  ASSERT_EQ(next().kind, Kind::kStepsDone);
  // The ground station keeps ticking (no loss), but sends no stop.
  for (int i = 0; i < 99; ++i) {
    advance(0.1);
    session.onTick(tick(-1, 1, false), t);
    ASSERT_EQ(next().kind, Kind::kWait) << i;
  }
  advance(0.1);
  EXPECT_EQ(next().kind, Kind::kDone);
  EXPECT_FALSE(session.stopReceived());
}

TEST_F(SessionEnd, ASignalStopsTheAgentWithAFailedStatus) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  session.onStopSignal("SIGTERM");
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kStopSignal);
  EXPECT_EQ(d.message, "stopped by SIGTERM at step 1");
  expectFailedStatus(session, t, d.message);
}

TEST_F(SessionEnd, ASignalBeforeAnyMissionEndsTheWaitForIt) {
  session.onStopSignal("SIGINT");
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.message, "stopped by SIGINT at step 0");
}

// --- a lost ground station ----------------------------------------------------------------------

TEST_F(SessionGroundLoss, LostLivelinessCountsOnlyIfNotRegainedWithinTheHeartbeatTimeout) {
  ASSERT_TRUE(session.onMission(mission(), t));
  ASSERT_EQ(next().kind, Kind::kStartMission);
  session.onGroundLiveliness(1, t);
  session.onGroundLiveliness(0, t);
  advance(2.9);
  session.onGroundLiveliness(1, t);  // regained: 50 agents starving the ground station
  advance(10);
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_FALSE(session.mustEnd());
  session.onGroundLiveliness(0, t);
  advance(3.1);
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kGroundLost);
  EXPECT_EQ(d.message, "lost the ground station (its DDS liveliness ended) at step 0");
  expectFailedStatus(session, t, "ground station lost");
}

TEST_F(SessionGroundLoss, OnceTicksCountOnlyTheirSilenceLosesTheGroundStation) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));  // READY: its ticks are heartbeats from now on
  runStep(0);
  session.onGroundLiveliness(1, t);
  session.onGroundLiveliness(0, t);  // this agent was paused past the lease: not a loss
  advance(2.5);
  session.onTick(tick(-1, 1, false), t);
  advance(2.5);
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(0.6);  // 3.1 s since the last tick
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kGroundLost);
  EXPECT_EQ(d.message, "lost the ground station (not heard from for 3 s) at step 1");
}

TEST_F(SessionGroundLoss, SilenceBeforeReadyIsNotALoss) {
  ASSERT_TRUE(session.onMission(mission(), t));
  ASSERT_EQ(next().kind, Kind::kStartMission);
  session.onTick(tick(-1, 1, false), t);  // PREPARING: matching may still be going on
  advance(30);
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_FALSE(session.mustEnd());
}

TEST_F(SessionGroundLoss, HeartbeatsAfterTheMissionComeEverySixthOfTheTimeout) {
  ready();
  ASSERT_TRUE(session.takeStatus(t));  // READY
  advance(0.45);
  EXPECT_FALSE(session.takeStatus(t));
  advance(0.1);  // 0.55 s > 3 s / 6
  const auto s = session.takeStatus(t);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, AgentState::kReady);
}

// --- realtime -----------------------------------------------------------------------------------

TEST_F(SessionRealtime, RealtimeWaitsForTheStartTimeThenStepsOnTheSystemClock) {
  SessionConfig c = mission(false, /*realtime=*/true);
  c.time_scale = 10;  // a step every 0.05 s
  ready(c);
  EXPECT_FALSE(session.readyStep());
  EXPECT_EQ(next().kind, Kind::kWait);
  const std::int64_t start = t.system_ns + kSecond;
  session.onMissionAgain(kRun, "arrow", start);
  EXPECT_EQ(next().kind, Kind::kStartClock);
  EXPECT_EQ(session.takeStatus(t)->state, AgentState::kRunning);
  Decision d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, t.steady_ns + AgentSession::kPollNs);  // 1 s away: poll
  advance(0.95);
  d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, t.steady_ns + ns(0.05));  // exactly step 0's time
  advance(0.05);
  runStep(0);
  d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, t.steady_ns + ns(0.05));
  advance(0.07);  // 0.02 s late: on time
  runStep(1);
  advance(0.06);  // step 2 at +0.10, now +0.13: 0.03 s late > half a period
  runStep(2);
  EXPECT_EQ(session.counters().late_steps, 1u);
  EXPECT_FALSE(session.readyStep());  // realtime never steps in a listener
}

TEST_F(SessionRealtime, RealtimeStepsNeverWaitForPlansOrTicks) {
  ready(mission(false, true));
  session.onMissionAgain(kRun, "arrow", t.system_ns);
  ASSERT_EQ(next().kind, Kind::kStartClock);
  EXPECT_EQ(runStep(0), 0u);
  advance(0.5);
  EXPECT_EQ(runStep(1), 0u);  // no plans, no tick: flown on time
  EXPECT_EQ(session.counters().missing_plans, 0u);
  EXPECT_EQ(session.counters().local_references, 2u);
}

}  // namespace
