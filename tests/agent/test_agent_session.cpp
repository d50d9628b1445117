// AgentSession, the agent's protocol core, driven by a fake clock through the paths the DDS
// integration tests cover with processes: start-up in any order and readiness, lockstep step
// order and timeouts, stale and invalid samples. (Stop, loss and realtime:
// test_agent_session_end.cpp.)
#include "support/agent_session_fixture.hpp"

namespace {

using namespace skein;
using namespace skein::test;

class SessionStartUp : public AgentSessionTest {};
class SessionLockstep : public AgentSessionTest {};
class SessionSamples : public AgentSessionTest {};

// --- start-up: agents before the ground station, the ground station before the agents -------

TEST_F(SessionStartUp, WithoutAMissionItPollsAndBeatsEveryHalfSecond) {
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, t.steady_ns + AgentSession::kPollNs);
  auto s = session.takeStatus(t);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, AgentState::kWaitingMission);
  advance(0.4);
  EXPECT_FALSE(session.takeStatus(t));
  advance(0.2);
  ASSERT_TRUE(session.takeStatus(t));
  EXPECT_FALSE(session.hasMission());
}

TEST_F(SessionStartUp, ReadinessWaitsForTheMapAndEveryEndpointAndReportsProgress) {
  ASSERT_TRUE(session.onMission(mission(), t));
  EXPECT_EQ(next().kind, Kind::kStartMission);
  EXPECT_TRUE(session.awaitsPeers());
  EXPECT_EQ(next().kind, Kind::kWait);
  auto s = session.takeStatus(t);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, AgentState::kPreparing);
  EXPECT_EQ(s->reason, "waiting for: obstacle map revision 1 (holds none) tick writer reference writer "
                       "telemetry reader plan endpoints");
  // No progress: no new status before the heartbeat (3 s / 6).
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_FALSE(session.takeStatus(t));
  session.onObstacleMap(kRun, 1, {}, "");
  session.setMatching({1, 2, 1, 1, 1});  // one peer's plan writer still missing
  EXPECT_EQ(next().kind, Kind::kWait);
  s = session.takeStatus(t);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->reason, "waiting for: plan endpoints");
  session.setMatching(allMatched());
  EXPECT_EQ(next().kind, Kind::kReady);
  EXPECT_FALSE(session.awaitsPeers());
  EXPECT_EQ(session.takeStatus(t)->state, AgentState::kReady);
}

TEST_F(SessionStartUp, ReadinessNeedsTheMissionsObstacleRevision) {
  ASSERT_TRUE(session.onMission(mission(), t));
  ASSERT_EQ(next().kind, Kind::kStartMission);
  session.setMatching(allMatched());
  session.onObstacleMap(kRun, 0, {}, "");
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_EQ(session.takeStatus(t)->reason, "waiting for: obstacle map revision 1 (holds 0)");
  session.onObstacleMap(kRun, 1, {}, "");
  EXPECT_EQ(next().kind, Kind::kReady);
}

TEST_F(SessionStartUp, RelayedPlansNeedNoPeerEndpoints) {
  ready(mission(/*relayed=*/true));
  EXPECT_EQ(session.state(), AgentState::kReady);
}

TEST_F(SessionStartUp, AnIdNotInTheMissionEndsTheRunSayingSo) {
  AgentSession stranger(9);
  EXPECT_FALSE(stranger.onMission(mission(), t));
  EXPECT_FALSE(stranger.hasMission());
  const Decision d = stranger.next(t);
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kNotInMission);
  EXPECT_EQ(d.message, "UAV id 9 is not in mission 'arrow' (its UAV ids: 1, 2, 3)");
  expectFailedStatus(stranger, t, d.message);
  EXPECT_FALSE(stranger.onMission(mission(), t));  // no second chance
}

TEST_F(SessionStartUp, AMissionWithAnotherCommunicationModelIsRefusedInItsRun) {
  // One model per run (issue 28): an agent whose --qos models another delay fails in the
  // mission's run, saying why, so that the ground station ends the run instead of labelling it.
  SessionConfig m = mission();
  m.refusal = "--qos ideal (d 0..0, drop 0, seed 1) is not the mission's paper_delay (d 0..2, drop 0, seed 1)";
  EXPECT_FALSE(session.onMission(m, t));
  EXPECT_EQ(session.statusRunId(), kRun);  // FAILED in that run: the ground station hears it
  const Decision d = session.next(t);
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kMissionRefused);
  EXPECT_EQ(d.message, m.refusal);
  expectFailedStatus(session, t, m.refusal);
  EXPECT_EQ(session.next(t).kind, Kind::kEnd);  // nothing flies
}

TEST_F(SessionStartUp, AnotherRunsMissionIsIgnoredAndNamedOnce) {
  ready();
  session.onMissionAgain(kRun + 1, "other", 0);
  EXPECT_TRUE(noticed("ignoring mission 'other': already flying mission 'arrow'"));
  session.onMissionAgain(kRun + 1, "other", 0);
  EXPECT_TRUE(session.takeNotices().empty());
  EXPECT_EQ(session.mission().run_id, kRun);
}

// --- lockstep ---------------------------------------------------------------------------------

TEST_F(SessionLockstep, LockstepStepsInTickOrderWithEveryPlanOfTheStepBefore) {
  ready();
  EXPECT_EQ(next().kind, Kind::kWait);  // no tick yet
  EXPECT_FALSE(session.readyStep());
  ASSERT_TRUE(session.onTick(tick(0), t));
  EXPECT_EQ(session.readyStep(), std::optional<std::int64_t>(0));
  EXPECT_EQ(runStep(0), 0u);
  EXPECT_EQ(session.takeStatus(t)->state, AgentState::kRunning);  // with step 0
  ASSERT_TRUE(session.onTick(tick(1), t));
  EXPECT_FALSE(session.readyStep());  // plans of step 0 missing
  EXPECT_EQ(session.onPlan(kRun, 3, plan(3, 0), ""), AgentSession::PlanVerdict::kAccepted);
  EXPECT_FALSE(session.readyStep());
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 1), ""), AgentSession::PlanVerdict::kAccepted);  // early
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), ""), AgentSession::PlanVerdict::kAccepted);
  ASSERT_EQ(session.readyStep(), std::optional<std::int64_t>(1));
  const Decision d = next();
  ASSERT_EQ(d.kind, Kind::kStep);
  const StepInputs in = session.beginStep(1, t);
  // Stamped <= 0, by (sender, stamp); UAV 2's plan of step 1 waits for step 2.
  ASSERT_EQ(in.plans.size(), 2u);
  EXPECT_EQ(in.plans[0].id, 2);
  EXPECT_EQ(in.plans[0].step, 0);
  EXPECT_EQ(in.plans[1].id, 3);
  ASSERT_NE(in.reference, nullptr);
  EXPECT_EQ(in.reference->size(), 6u);
  session.endStep(1);
  EXPECT_EQ(session.nextStep(), 2);
  EXPECT_EQ(session.counters().missing_plans, 0u);
  EXPECT_EQ(session.counters().local_references, 0u);
}

TEST_F(SessionLockstep, LockstepWaitsForAMissingPlanUntilThePlanTimeoutThenFliesWithoutIt) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  ASSERT_TRUE(session.onTick(tick(1), t));
  session.onPlan(kRun, 2, plan(2, 0), "");
  const std::int64_t deadline = t.steady_ns + 2 * kSecond;
  Decision d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, t.steady_ns + AgentSession::kPollNs);
  advance(1.9);
  d = next();
  ASSERT_EQ(d.kind, Kind::kWait);
  EXPECT_EQ(d.until_steady_ns, deadline);  // the timeout, not another full poll
  advance(0.1);
  EXPECT_EQ(runStep(1), 1u);
  EXPECT_EQ(session.counters().missing_plans, 1u);
  EXPECT_TRUE(noticed("step 1: no plan stamped 0 from UAV 3 within 2 s: flying without it"));
}

TEST_F(SessionLockstep, APausedPeersPlanThatComesBeforeTheTimeoutIsWaitedFor) {
  SessionConfig c = mission();
  c.plan_timeout_s = 60;  // as the pause test sets them
  c.heartbeat_timeout_s = 60;
  ready(c);
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  ASSERT_TRUE(session.onTick(tick(1), t));
  session.onPlan(kRun, 2, plan(2, 0), "");
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(4);  // the peer is stopped for 4 s
  EXPECT_EQ(next().kind, Kind::kWait);
  session.onPlan(kRun, 3, plan(3, 0), "");
  EXPECT_EQ(runStep(1), 2u);
  EXPECT_EQ(session.counters().missing_plans, 0u);
}

TEST_F(SessionLockstep, RelayedPlansMissingFromTheTickAreNotWaitedFor) {
  ready(mission(/*relayed=*/true));
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  ASSERT_TRUE(session.onTick(tick(1), t));
  session.onPlan(kRun, 2, plan(2, 0), "");
  EXPECT_TRUE(session.relayedPlanMissing());
  EXPECT_FALSE(session.readyStep());
  EXPECT_EQ(runStep(1), 1u);  // at once
  EXPECT_EQ(session.counters().missing_plans, 1u);
  EXPECT_TRUE(noticed("no plan stamped 0 from UAV 3 in the tick"));
}

TEST_F(SessionLockstep, ATicksObstacleRevisionIsWaitedForThenFlownWithout) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0, 2), t));
  EXPECT_FALSE(session.readyStep());
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(2);
  ASSERT_EQ(next().kind, Kind::kStep);
  session.beginStep(0, t);
  EXPECT_TRUE(noticed("step 0: obstacle map revision 2 not received in time, flying with revision 1"));
}

TEST_F(SessionLockstep, AnObstacleUpdateArrivingInTimeIsUsedFromItsStep) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0, 2), t));
  session.onObstacleMap(kRun, 2, {Obstacle{2200, 0, 200}}, "");
  EXPECT_TRUE(noticed("obstacle map revision 2: 1 obstacles (from step 0)"));
  ASSERT_EQ(session.readyStep(), std::optional<std::int64_t>(0));
  const StepInputs in = session.beginStep(0, t);
  ASSERT_EQ(in.obstacles->size(), 1u);
  EXPECT_EQ((*in.obstacles)[0].radius_m, 200);
  // An older revision never replaces it.
  session.onObstacleMap(kRun, 1, {}, "");
  EXPECT_EQ(session.obstacles().size(), 1u);
}

TEST_F(SessionLockstep, AMissingReferenceIsWaitedForThenComputedLocally) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0, 1, /*with_reference=*/false), t));
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(2);
  ASSERT_EQ(next().kind, Kind::kStep);
  const StepInputs in = session.beginStep(0, t);
  EXPECT_EQ(in.reference, nullptr);
  EXPECT_EQ(session.counters().local_references, 1u);
}

TEST_F(SessionLockstep, TheReferenceTopicNeverReplacesTheTicksWindow) {
  ready();
  session.onReference(kRun, 0, std::vector<ReferencePoint>(2), "");
  ASSERT_TRUE(session.onTick(tick(0), t));  // the tick's (6 points) replaces it
  session.onReference(kRun, 0, std::vector<ReferencePoint>(3), "");
  const StepInputs in = session.beginStep(0, t);
  ASSERT_NE(in.reference, nullptr);
  EXPECT_EQ(in.reference->size(), 6u);
}

// --- stale and invalid samples -----------------------------------------------------------------

TEST_F(SessionSamples, StaleAndForeignSamplesAreIgnoredUncounted) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  EXPECT_FALSE(session.onTick(tick(0), t));  // a past step
  TickSample foreign = tick(1);
  foreign.run_id = kRun + 1;
  EXPECT_FALSE(session.onTick(foreign, t));
  EXPECT_EQ(session.onPlan(kRun + 1, 2, plan(2, 0), ""), AgentSession::PlanVerdict::kIgnored);
  EXPECT_EQ(session.onPlan(kRun, 1, plan(1, 0), ""), AgentSession::PlanVerdict::kIgnored);  // our own
  session.onReference(kRun, 0, window(), "");
  session.onObstacleMap(kRun + 1, 5, {}, "bad");
  EXPECT_EQ(session.counters().invalid_samples, 0u);
  EXPECT_FALSE(session.readyStep());
  EXPECT_EQ(next().kind, Kind::kWait);  // still no tick of step 1
}

// What the adapter skips unconverted is what the session would ignore, nothing that it counts.
TEST_F(SessionSamples, HeaderChecksPassEverySampleTheSessionWouldUseOrCount) {
  EXPECT_FALSE(session.ofThisRun(kRun));  // no mission yet
  EXPECT_FALSE(session.takesPlan(kRun, 2));
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  EXPECT_TRUE(session.ofThisRun(kRun));
  EXPECT_FALSE(session.ofThisRun(kRun + 1));
  EXPECT_FALSE(session.takesStep(kRun, 0));  // a past step
  EXPECT_FALSE(session.takesStep(kRun + 1, 1));
  EXPECT_TRUE(session.takesStep(kRun, 1));
  EXPECT_FALSE(session.takesPlan(kRun, 1));  // our own
  EXPECT_FALSE(session.takesPlan(kRun + 1, 2));
  EXPECT_TRUE(session.takesPlan(kRun, 2));
  EXPECT_TRUE(session.takesPlan(kRun, 9));  // not in the mission: onPlan counts it
}

TEST_F(SessionSamples, InvalidSamplesAreCountedLoggedOncePerSenderAndNeverUsed) {
  ready();
  EXPECT_EQ(session.onPlan(kRun, 9, plan(9, 0), ""), AgentSession::PlanVerdict::kInvalid);
  EXPECT_TRUE(noticed("dropped an invalid plan sample from UAV 9: UAV 9 is not in the mission"));
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "positions[3].x_m is not finite"),
            AgentSession::PlanVerdict::kInvalid);
  EXPECT_TRUE(noticed("from UAV 2: positions[3].x_m is not finite"));
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 4), ""), AgentSession::PlanVerdict::kInvalid);
  EXPECT_TRUE(session.takeNotices().empty());  // UAV 2 is already named
  session.onObstacleMap(kRun, 3, {}, "obstacles[0].radius_m is negative");
  EXPECT_TRUE(noticed("dropped an invalid obstacles sample: obstacles[0].radius_m is negative"));
  session.onReference(kRun, 0, {}, "too short");
  TickSample bad_tick = tick(0);
  bad_tick.bad_reference = "points[0].speed_mps is not finite";
  EXPECT_TRUE(session.onTick(bad_tick, t));
  EXPECT_EQ(session.counters().invalid_samples, 6u);
  EXPECT_EQ(session.obstacles().size(), 0u);
  EXPECT_FALSE(session.readyStep());  // the tick's reference was dropped
}

TEST_F(SessionSamples, AnInvalidMissionIsCountedAndAValidOneStillAccepted) {
  session.invalid("mission", -1, "uavs[0].offset_m is not finite");
  EXPECT_TRUE(noticed("dropped an invalid mission sample: uavs[0].offset_m is not finite"));
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_TRUE(session.onMission(mission(), t));
  EXPECT_EQ(next().kind, Kind::kStartMission);
  EXPECT_EQ(session.counters().invalid_samples, 1u);
}

}  // namespace
