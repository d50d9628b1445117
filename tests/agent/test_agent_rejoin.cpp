// A restarted agent takes its UAV up again (AgentSession, fake clock): it does not fly from the
// initial state into a run under way; it resumes from the ground station's held state of its
// UAV, at the step the lockstep barrier waits at or the realtime step then due; a tick repeated
// for it is taken once; and the neighbours take its plans once the old holder's have stopped.
#include "support/agent_session_fixture.hpp"
#include "support/sender_keys.hpp"

namespace {

using namespace skein;
using namespace skein::test;

using AgentRejoin = AgentSessionTest;

TEST_F(AgentRejoin, InLockstepItResumesWhereTheBarrierWaits) {
  ready(mission(/*relayed=*/true));
  ASSERT_TRUE(session.onTick(tick(2), t));  // the tick in flight, repeated for it
  plansOf(1);
  EXPECT_FALSE(session.onTick(tick(2), t));  // the repeat of the repeat: taken once
  EXPECT_EQ(next().kind, Kind::kWait);       // no tick 0 comes: the run is under way
  session.onResume(kRun, 1);                 // the UAV's last telemetry was of step 1
  const Decision d = next();
  ASSERT_EQ(d.kind, Kind::kResume);
  EXPECT_EQ(d.step, 2);
  EXPECT_TRUE(noticed("rejoining the run at step 2 from the ground station's last state of UAV 1 (step 1)"));
  EXPECT_EQ(runStep(2), 2u);  // with the plans of step 1 the tick carried
  ASSERT_TRUE(session.onTick(tick(3), t));
  plansOf(2);
  runStep(3);
  EXPECT_TRUE(session.allStepsRun());
}

TEST_F(AgentRejoin, AHeldStateOfAnotherRunOrAfterItsFirstStepIsIgnored) {
  ready();
  session.onResume(kRun + 1, 1);
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  session.onResume(kRun, 2);  // flying already: its own state is the truth
  ASSERT_TRUE(session.onTick(tick(1), t));
  plansOf(0);
  runStep(1);
}

TEST_F(AgentRejoin, InRealtimeARestartedAgentWaitsForItsStateThenResumesAtTheStepDue) {
  SessionConfig c = mission(false, /*realtime=*/true);
  c.steps = 100;
  c.time_scale = 10;  // a step every 0.05 s
  c.start_time_ns = t.system_ns - ns(1.0);  // step 0 was 1 s ago: step 20 now
  ready(c);
  ASSERT_EQ(next().kind, Kind::kStartClock);
  EXPECT_EQ(next().kind, Kind::kWait);  // not step 0 from the initial state
  EXPECT_TRUE(noticed("the run is under way"));
  advance(0.5);
  EXPECT_EQ(next().kind, Kind::kWait);
  session.onResume(kRun, 12);
  advance(0.01);  // step 30.2 now: 31 is the next due
  const Decision d = next();
  ASSERT_EQ(d.kind, Kind::kResume);
  EXPECT_EQ(d.step, 31);
  advance(0.04);
  runStep(31);
}

TEST_F(AgentRejoin, ANeighboursPlansComeFromItsRestartedAgentOnceTheOldOnesStopped) {
  readyWithTicksTo(8);
  ASSERT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(2)), AgentSession::PlanVerdict::kAccepted);
  // Within a heartbeat timeout (3 s = 6 steps of 0.5 s) of the holder's last plan: refused.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 6), "", key(9)), AgentSession::PlanVerdict::kRefused);
  // Later: the holder is gone, the new participant holds UAV 2's plans.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 7), "", key(9)), AgentSession::PlanVerdict::kAccepted);
  EXPECT_TRUE(noticed("UAV 2's plans now come from participant " + key(9).text()));
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 8), "", key(2)), AgentSession::PlanVerdict::kRefused);
}

TEST_F(AgentSessionTest, HeldPlansOfTheGroundStationAreUsedButClaimNoId) {
  readyWithTicksTo(7);
  using V = AgentSession::PlanVerdict;
  ASSERT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(2)), V::kAccepted);
  // UAV 2 lost: the ground station holds its slot (its own participant, flagged held).
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 1), "", key(50), true), V::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 6), "", key(50), true), V::kAccepted);
  EXPECT_EQ(session.counters().refused_plans, 0u);
  // The restarted agent: the held plans were no sign of the old holder.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 7), "", key(9)), V::kAccepted);
}

// Lockstep, direct plans: mission time stands still while the barrier waits for a restarted
// agent, so its plans never look a heartbeat timeout newer than the old holder's. The ground
// station's release of the id (the held state) or the old holder's lost liveliness frees it;
// plans the new agent sent before that are taken then.
TEST_F(AgentSessionTest, ANeighboursRestartedAgentHoldsItsPlansOnceTheOldWritersLivelinessEnds) {
  readyWithTicksTo(8);
  using V = AgentSession::PlanVerdict;
  ASSERT_EQ(session.onPlan(kRun, 2, plan(2, 4), "", key(2)), V::kAccepted);
  ASSERT_EQ(session.onPlan(kRun, 3, plan(3, 4), "", key(3)), V::kAccepted);
  // The restarted agent of UAV 2 is quicker than the old one's lease: refused, kept.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 5), "", key(9)), V::kRefused);
  session.onPlanWriterGone(key(7));  // nobody's: nothing changes
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 5), "", key(8)), V::kRefused);
  session.onPlanWriterGone(key(2));
  EXPECT_TRUE(noticed("UAV 2's plans now come from participant " + key(8).text()));
  // The newest contender's plan was taken (UAV 2's step 5 is seen), and it holds the id.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 6), "", key(8)), V::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 6), "", key(2)), V::kRefused);
  EXPECT_EQ(session.onPlan(kRun, 3, plan(3, 5), "", key(3)), V::kAccepted);  // UAV 3 kept its holder
}

TEST_F(AgentSessionTest, AFreedIdGoesToTheFirstValidPlanAfterIt) {
  readyWithTicksTo(8);
  using V = AgentSession::PlanVerdict;
  ASSERT_EQ(session.onPlan(kRun, 2, plan(2, 4), "", key(2)), V::kAccepted);
  session.onPlanWriterGone(key(2));
  EXPECT_TRUE(noticed("UAV 2's plan writer (participant " + key(2).text() + ") is gone"));
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 5), "", key(9)), V::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 6), "", key(2)), V::kRefused);
}

TEST_F(AgentSessionTest, TheGroundStationsReleaseOfANeighbourFreesItsIdForTheRestartedAgent) {
  readyWithTicksTo(8);
  using V = AgentSession::PlanVerdict;
  ASSERT_EQ(session.onPlan(kRun, 2, plan(2, 4), "", key(2)), V::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 5), "", key(9)), V::kRefused);  // before the release came
  session.onUavReleased(kRun + 1, 2);  // another run's: nothing
  session.onUavReleased(kRun, 1);      // its own id: nothing
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 5), "", key(9)), V::kRefused);
  session.onUavReleased(kRun, 2);
  EXPECT_TRUE(noticed("the ground station released UAV 2 (its held state came)"));
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 6), "", key(9)), V::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 7), "", key(2)), V::kRefused);
}

TEST_F(AgentSessionTest, OnlyTheRunsGroundStationReleasesANeighbour) {
  // A held state is control plane: one from another participant frees no id (counted, named).
  SessionConfig c = mission();
  c.steps = 100;
  ASSERT_TRUE(session.onMission(c, t, key(50)));
  ASSERT_EQ(next().kind, Kind::kStartMission);
  session.onObstacleMap(kRun, 1, {}, "", key(50));
  session.setMatching(allMatched(2));
  ASSERT_EQ(next().kind, Kind::kReady);
  TickSample out_to_8 = tick(8);  // the run's ticks are out to step 8
  out_to_8.from = key(50);
  ASSERT_TRUE(session.onTick(out_to_8, t));
  using V = AgentSession::PlanVerdict;
  ASSERT_EQ(session.onPlan(kRun, 2, plan(2, 4), "", key(2)), V::kAccepted);
  session.onUavReleased(kRun, 2, key(9), t);  // the would-be impostor frees it itself: refused
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 5), "", key(9)), V::kRefused);
  EXPECT_GE(session.counters().rejected_samples, 1);
  session.onUavReleased(kRun, 2, key(50), t);  // the ground station's
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 6), "", key(9)), V::kAccepted);
}

}  // namespace
