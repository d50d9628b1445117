// AgentSession, the agent's protocol core, driven by a fake clock through the paths the DDS
// integration tests cover with processes: start-up in any order, readiness, lockstep step order
// and timeouts, realtime stepping, stale and invalid samples, stop, lost ground station.
#include <gtest/gtest.h>

#include "skein/agent/session.hpp"

namespace {

using namespace skein;
using namespace skein::agent;
using Kind = Decision::Kind;

constexpr std::int64_t kSecond = 1'000'000'000;
constexpr std::uint64_t kRun = 7;

std::int64_t ns(double s) { return static_cast<std::int64_t>(s * 1e9); }

class SessionTest : public ::testing::Test {
 protected:
  // UAV 1 of three, four steps of 0.5 s.
  AgentSession session{1};
  Now t{1000 * kSecond, 1'700'000'000 * kSecond};

  void advance(double s) {
    t.steady_ns += ns(s);
    t.system_ns += ns(s);
  }
  Decision next() { return session.next(t); }

  static SessionConfig mission(bool relayed = false, bool realtime = false) {
    SessionConfig c;
    c.run_id = kRun;
    c.mission_id = "arrow";
    c.uav_ids = {1, 2, 3};
    c.steps = 4;
    c.dt_s = 0.5;
    c.realtime = realtime;
    c.relayed = relayed;
    c.plan_timeout_s = 2;
    c.heartbeat_timeout_s = 3;
    c.obstacle_revision = 1;
    return c;
  }
  static Matching allMatched(int peers = 2) { return {peers, peers, 1, 1, 1}; }
  static std::vector<ReferencePoint> window() { return std::vector<ReferencePoint>(6); }
  static TickSample tick(std::int64_t k, std::uint32_t revision = 1, bool with_reference = true) {
    TickSample s;
    s.run_id = kRun;
    s.step = k;
    s.obstacle_revision = revision;
    s.has_reference = with_reference;
    if (with_reference) s.reference = window();
    return s;
  }
  static TickSample stopTick(const std::string& reason) {
    TickSample s = tick(-1, 1, false);
    s.stop = true;
    s.stop_reason = reason;
    return s;
  }
  static NeighbourPlan plan(int id, std::int64_t step) {
    NeighbourPlan p;
    p.id = id;
    p.step = step;
    return p;
  }
  // Mission, map and endpoints: READY.
  void ready(SessionConfig c = mission()) {
    ASSERT_TRUE(session.onMission(c, t));
    ASSERT_EQ(next().kind, Kind::kStartMission);
    session.onObstacleMap(kRun, 1, {}, "");
    session.setMatching(allMatched(c.relayed ? 0 : 2));
    ASSERT_EQ(next().kind, Kind::kReady);
  }
  void plansOf(std::int64_t step) {
    for (int id : {2, 3}) ASSERT_EQ(session.onPlan(kRun, id, plan(id, step), ""), AgentSession::PlanVerdict::kAccepted);
  }
  // Runs the step next() asks for; returns its inputs' plan count.
  std::size_t runStep(std::int64_t k) {
    const Decision d = next();
    EXPECT_EQ(d.kind, Kind::kStep);
    EXPECT_EQ(d.step, k);
    const StepInputs in = session.beginStep(k, t);
    session.endStep(k);
    return in.plans.size();
  }
  bool noticed(const std::string& text) {
    bool found = false;
    for (const Notice& n : session.takeNotices()) found = found || n.text.find(text) != std::string::npos;
    return found;
  }
};

// --- start-up: agents before the ground station, the ground station before the agents -------

TEST_F(SessionTest, WithoutAMissionItPollsAndBeatsEveryHalfSecond) {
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

TEST_F(SessionTest, ReadinessWaitsForTheMapAndEveryEndpointAndReportsProgress) {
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

TEST_F(SessionTest, ReadinessNeedsTheMissionsObstacleRevision) {
  ASSERT_TRUE(session.onMission(mission(), t));
  ASSERT_EQ(next().kind, Kind::kStartMission);
  session.setMatching(allMatched());
  session.onObstacleMap(kRun, 0, {}, "");
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_EQ(session.takeStatus(t)->reason, "waiting for: obstacle map revision 1 (holds 0)");
  session.onObstacleMap(kRun, 1, {}, "");
  EXPECT_EQ(next().kind, Kind::kReady);
}

TEST_F(SessionTest, RelayedPlansNeedNoPeerEndpoints) {
  ready(mission(/*relayed=*/true));
  EXPECT_EQ(session.state(), AgentState::kReady);
}

TEST_F(SessionTest, AnIdNotInTheMissionEndsTheRunSayingSo) {
  AgentSession stranger(9);
  EXPECT_FALSE(stranger.onMission(mission(), t));
  EXPECT_FALSE(stranger.hasMission());
  const Decision d = stranger.next(t);
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kNotInMission);
  EXPECT_EQ(d.message, "UAV id 9 is not in mission 'arrow' (its UAV ids: 1, 2, 3)");
  const auto s = stranger.takeStatus(t);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, AgentState::kFailed);
  EXPECT_EQ(s->reason, d.message);
  EXPECT_FALSE(stranger.onMission(mission(), t));  // no second chance
}

TEST_F(SessionTest, AnotherRunsMissionIsIgnoredAndNamedOnce) {
  ready();
  session.onMissionAgain(kRun + 1, "other", 0);
  EXPECT_TRUE(noticed("ignoring mission 'other': already flying mission 'arrow'"));
  session.onMissionAgain(kRun + 1, "other", 0);
  EXPECT_TRUE(session.takeNotices().empty());
  EXPECT_EQ(session.mission().run_id, kRun);
}

// --- lockstep ---------------------------------------------------------------------------------

TEST_F(SessionTest, LockstepStepsInTickOrderWithEveryPlanOfTheStepBefore) {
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

TEST_F(SessionTest, LockstepWaitsForAMissingPlanUntilThePlanTimeoutThenFliesWithoutIt) {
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

TEST_F(SessionTest, APausedPeersPlanThatComesBeforeTheTimeoutIsWaitedFor) {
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

TEST_F(SessionTest, RelayedPlansMissingFromTheTickAreNotWaitedFor) {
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

TEST_F(SessionTest, ATicksObstacleRevisionIsWaitedForThenFlownWithout) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0, 2), t));
  EXPECT_FALSE(session.readyStep());
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(2);
  ASSERT_EQ(next().kind, Kind::kStep);
  session.beginStep(0, t);
  EXPECT_TRUE(noticed("step 0: obstacle map revision 2 not received in time, flying with revision 1"));
}

TEST_F(SessionTest, AnObstacleUpdateArrivingInTimeIsUsedFromItsStep) {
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

TEST_F(SessionTest, AMissingReferenceIsWaitedForThenComputedLocally) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0, 1, /*with_reference=*/false), t));
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(2);
  ASSERT_EQ(next().kind, Kind::kStep);
  const StepInputs in = session.beginStep(0, t);
  EXPECT_EQ(in.reference, nullptr);
  EXPECT_EQ(session.counters().local_references, 1u);
}

TEST_F(SessionTest, TheReferenceTopicNeverReplacesTheTicksWindow) {
  ready();
  session.onReference(kRun, 0, std::vector<ReferencePoint>(2), "");
  ASSERT_TRUE(session.onTick(tick(0), t));  // the tick's (6 points) replaces it
  session.onReference(kRun, 0, std::vector<ReferencePoint>(3), "");
  const StepInputs in = session.beginStep(0, t);
  ASSERT_NE(in.reference, nullptr);
  EXPECT_EQ(in.reference->size(), 6u);
}

// --- stale and invalid samples -----------------------------------------------------------------

TEST_F(SessionTest, StaleAndForeignSamplesAreIgnoredUncounted) {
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

TEST_F(SessionTest, InvalidSamplesAreCountedLoggedOncePerSenderAndNeverUsed) {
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

TEST_F(SessionTest, AnInvalidMissionIsCountedAndAValidOneStillAccepted) {
  session.invalid("mission", -1, "uavs[0].offset_m is not finite");
  EXPECT_TRUE(noticed("dropped an invalid mission sample: uavs[0].offset_m is not finite"));
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_TRUE(session.onMission(mission(), t));
  EXPECT_EQ(next().kind, Kind::kStartMission);
  EXPECT_EQ(session.counters().invalid_samples, 1u);
}

// --- stop ---------------------------------------------------------------------------------------

TEST_F(SessionTest, TheGroundStationsStopMidRunEndsIt) {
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

TEST_F(SessionTest, TheStopAfterTheLastStepIsTheNormalEnd) {
  ready();
  for (std::int64_t k = 0; k < 4; ++k) {
    ASSERT_TRUE(session.onTick(tick(k), t));
    if (k > 0) plansOf(k - 1);
    runStep(k);
  }
  EXPECT_TRUE(session.allStepsRun());
  EXPECT_EQ(next().kind, Kind::kStepsDone);
  const Decision d = next();
  ASSERT_EQ(d.kind, Kind::kWait);  // for the stop
  session.onTick(stopTick("done"), t);
  EXPECT_EQ(next().kind, Kind::kDone);
  EXPECT_TRUE(session.stopReceived());
  EXPECT_EQ(session.takeStatus(t)->state, AgentState::kDone);
}

TEST_F(SessionTest, WithoutAStopTheFlushGivesUpAfterTenSeconds) {
  ready();
  for (std::int64_t k = 0; k < 4; ++k) {
    ASSERT_TRUE(session.onTick(tick(k), t));
    if (k > 0) plansOf(k - 1);
    runStep(k);
  }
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

TEST_F(SessionTest, ASignalStopsTheAgentWithAFailedStatus) {
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  session.onStopSignal("SIGTERM");
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kStopSignal);
  EXPECT_EQ(d.message, "stopped by SIGTERM at step 1");
  const auto s = session.takeStatus(t);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, AgentState::kFailed);
  EXPECT_EQ(s->reason, d.message);
}

TEST_F(SessionTest, ASignalBeforeAnyMissionEndsTheWaitForIt) {
  session.onStopSignal("SIGINT");
  const Decision d = next();
  EXPECT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.message, "stopped by SIGINT at step 0");
}

// --- a lost ground station ----------------------------------------------------------------------

TEST_F(SessionTest, LostLivelinessCountsOnlyIfNotRegainedWithinTheHeartbeatTimeout) {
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
  EXPECT_EQ(session.takeStatus(t)->reason, "ground station lost");
}

TEST_F(SessionTest, OnceTicksCountOnlyTheirSilenceLosesTheGroundStation) {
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

TEST_F(SessionTest, SilenceBeforeReadyIsNotALoss) {
  ASSERT_TRUE(session.onMission(mission(), t));
  ASSERT_EQ(next().kind, Kind::kStartMission);
  session.onTick(tick(-1, 1, false), t);  // PREPARING: matching may still be going on
  advance(30);
  EXPECT_EQ(next().kind, Kind::kWait);
  EXPECT_FALSE(session.mustEnd());
}

TEST_F(SessionTest, HeartbeatsAfterTheMissionComeEverySixthOfTheTimeout) {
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

TEST_F(SessionTest, RealtimeWaitsForTheStartTimeThenStepsOnTheSystemClock) {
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

TEST_F(SessionTest, RealtimeStepsNeverWaitForPlansOrTicks) {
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
