// AgentSession's hold window (--ground-timeout-s): a silent ground station is waited for, and the
// ticks of whichever ground station takes the run up again (skein-ground --resume) are flown.
#include "support/agent_session_fixture.hpp"

namespace skein::test {
namespace {

class SessionHold : public AgentSessionTest {};

TEST_F(SessionHold, ASilentGroundStationIsHeldForThenTheNextTickIsFlown) {
  session.holdForGround(30);
  ready(mission(true));
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  session.onGroundLiveliness(1, t);
  session.onGroundLiveliness(0, t);  // SIGKILLed
  advance(3.1);
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_TRUE(noticed("the ground station is silent for 3 s: holding at step 1 for up to 30 s"));
  advance(20);
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_FALSE(session.mustEnd());
  // The resumed ground station: a new participant, the same run; its ticks are flown.
  session.onGroundLiveliness(1, t);
  ASSERT_TRUE(session.onTick(tick(1), t));
  ASSERT_TRUE(session.onPlan(kRun, 2, plan(2, 0), "") == AgentSession::PlanVerdict::kAccepted);
  ASSERT_TRUE(session.onPlan(kRun, 3, plan(3, 0), "") == AgentSession::PlanVerdict::kAccepted);
  EXPECT_TRUE(noticed("the ground station is back after 23.1 s: continuing at step 1"));
  EXPECT_EQ(runStep(1), 2u);
  // Ticks of steps already flown (the resumed one starts at its log's end) are not flown again.
  EXPECT_FALSE(session.onTick(tick(0), t));
  EXPECT_FALSE(session.onTick(tick(1), t));
  EXPECT_EQ(next().kind, Kind::kWait);
}

TEST_F(SessionHold, PastTheHoldWindowTheGroundStationIsLost) {
  session.holdForGround(30);
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  advance(30.1);
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kGroundLost);
  EXPECT_EQ(d.message, "lost the ground station (not heard from for 30 s) at step 1");
}

TEST_F(SessionHold, AWindowShorterThanTheHeartbeatTimeoutChangesNothing) {
  session.holdForGround(1);
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  advance(2.9);
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(0.2);
  EXPECT_EQ(next().end, EndReason::kGroundLost);
  EXPECT_FALSE(noticed("holding"));
}

// Lost after the last telemetry: the stop of a resumed ground station is waited for as long.
TEST_F(SessionHold, AfterTheLastStepTheStopIsAwaitedForTheHoldWindow) {
  session.holdForGround(30);
  ready();
  flyAllSteps();
  ASSERT_EQ(next().kind, Kind::kStepsDone);
  advance(20);
  EXPECT_EQ(next().kind, Kind::kWait);  // beyond the usual 10 s
  session.onTick(stopTick("mission complete"), t);
  EXPECT_EQ(next().kind, Kind::kDone);
}

TEST_F(SessionHold, AfterTheLastStepAGroundStationSilentPastTheWindowEndsTheWait) {
  session.holdForGround(30);
  ready();
  flyAllSteps();
  ASSERT_EQ(next().kind, Kind::kStepsDone);
  advance(30.1);
  EXPECT_EQ(next().kind, Kind::kDone);
}

}  // namespace
}  // namespace skein::test
