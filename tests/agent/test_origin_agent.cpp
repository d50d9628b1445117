// Where the run's samples may come from, at the agent (AgentSession, fake clock), with DDS
// Security off: the control plane (mission, obstacle map, reference, ticks, stop, held state)
// only from the run's ground station, neighbours' plans stamped no later than the step in
// flight. Anything else is dropped, counted per writer and named once. The ground station's
// side: test_origin_ground.cpp.
#include "support/agent_session_fixture.hpp"
#include "support/sender_keys.hpp"

namespace {

using namespace skein;
using namespace skein::test;

const SenderKey kGround = key(20);
const SenderKey kForger = key(66);

class AgentOrigin : public AgentSessionTest {
 protected:
  // READY with the mission, map and ticks of participant kGround.
  void readyFromGround(SessionConfig c = mission()) {
    ASSERT_TRUE(session.onMission(c, t, kGround));
    ASSERT_EQ(next().kind, Kind::kStartMission);
    session.onObstacleMap(kRun, 1, {{10, 20, 30}}, "", kGround, t);
    session.setMatching(allMatched(c.relayed ? 0 : 2));
    ASSERT_EQ(next().kind, Kind::kReady);
  }
  static TickSample from(TickSample s, const SenderKey& who) {
    s.from = who;
    return s;
  }
  int named(const std::string& text) {
    int n = 0;
    for (const Notice& x : session.takeNotices()) n += x.text.find(text) != std::string::npos;
    return n;
  }
};

TEST_F(AgentOrigin, BeforeTheRunsHeartbeatsCountASlowStartIsNoSilence) {
  readyFromGround();
  advance(10);
  session.onObstacleMap(kRun, 1000, {}, "", kForger, t);
  EXPECT_EQ(session.obstacles().size(), 1u);
  EXPECT_EQ(session.ground(), kGround);
}

TEST_F(AgentOrigin, ControlPlaneSamplesOfAnotherParticipantAreDroppedCountedAndNamedOnce) {
  readyFromGround();
  ASSERT_TRUE(session.onTick(from(tick(0), kGround), t));
  // The forgeries: an obstacle map of a higher revision without obstacles, a tick, a stop.
  session.onObstacleMap(kRun, 1000, {}, "", kForger, t);
  session.onObstacleMap(kRun, 1001, {}, "", kForger, t);
  EXPECT_FALSE(session.onTick(from(tick(1), kForger), t));
  EXPECT_FALSE(session.onTick(from(stopTick("lost UAV 1"), kForger), t));
  session.onReference(kRun, 1, window(), "", kForger, t);
  ASSERT_EQ(session.obstacles().size(), 1u);  // the ground station's map still
  EXPECT_FALSE(session.stopReceived());
  runStep(0);
  EXPECT_EQ(next().kind, Kind::kWait);  // tick 1 is still to come
  EXPECT_EQ(session.counters().rejected_samples, 5u);
  EXPECT_EQ(session.counters().invalid_samples, 0u);
  const auto& w = session.rejectedWriters();
  ASSERT_EQ(w.size(), 4u);
  EXPECT_EQ(w[0].from, kForger);
  EXPECT_EQ(w[0].topic, "obstacle map");
  EXPECT_EQ(w[0].count, 2u);
  EXPECT_EQ(w[2].topic, "stop tick");
  EXPECT_EQ(named("dropped a sample from participant " + kForger.text() + " (obstacle map)"), 1);
  // The ground station's own samples still count.
  ASSERT_TRUE(session.onTick(from(tick(1), kGround), t));
  plansOf(0);
  runStep(1);
}

TEST_F(AgentOrigin, WithAGroundGivenOnlyItsMissionIsTaken) {
  session.expectGround(kGround);
  EXPECT_FALSE(session.onMission(mission(), t, kForger));  // published before the real one
  EXPECT_FALSE(session.hasMission());
  ASSERT_EQ(session.rejectedWriters().size(), 1u);
  EXPECT_EQ(session.rejectedWriters()[0].topic, "mission");
  EXPECT_NE(session.rejectedWriters()[0].reason.find("--ground"), std::string::npos);
  EXPECT_TRUE(session.onMission(mission(), t, kGround));
  EXPECT_EQ(session.ground(), kGround);
}

TEST_F(AgentOrigin, WithoutAGroundGivenTheFirstMissionsWriterIsTheGroundStation) {
  ASSERT_TRUE(session.onMission(mission(), t, kGround));
  EXPECT_EQ(session.ground(), kGround);
  session.onMissionAgain(kRun, "arrow", t.system_ns + kSecond, kForger, t);  // a forged start time
  EXPECT_EQ(session.mission().start_time_ns, 0);
  EXPECT_EQ(session.counters().rejected_samples, 1u);
}

TEST_F(AgentOrigin, ASilentGroundStationIsTakenOverByTheNextToSpeakForTheRun) {
  readyFromGround();
  ASSERT_TRUE(session.onTick(from(tick(0), kGround), t));
  runStep(0);
  advance(1.4);  // heard 1.4 s ago: still the run's ground station
  EXPECT_FALSE(session.onTick(from(tick(1), kForger), t));
  advance(0.2);  // 1.6 s > half the 3 s heartbeat timeout: gone; a ground station resuming the run
  ASSERT_TRUE(session.onTick(from(tick(1), key(21)), t));
  EXPECT_EQ(session.ground(), key(21));
  EXPECT_EQ(named("now comes from participant " + key(21).text()), 1);
  EXPECT_FALSE(session.onTick(from(tick(2), kGround), t));  // the old one is not taken back
}

TEST_F(AgentOrigin, PlansStampedAheadOfTheStepInFlightAreRefusedAndBindNoId) {
  readyFromGround();
  // Lockstep, before tick 0: nobody can have flown step 1.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 1), "", kForger), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 3), "", kForger), AgentSession::PlanVerdict::kRefused);
  // Step 0 is in bounds but not ticked: no plan of it exists yet. It is held for the tick (a real
  // neighbour's plan can overtake it), and without a status of UAV 2 by then it binds nothing.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", kForger), AgentSession::PlanVerdict::kDeferred);
  EXPECT_EQ(session.counters().rejected_samples, 2u);
  ASSERT_TRUE(session.onTick(from(tick(0), kGround), t));
  EXPECT_EQ(session.counters().rejected_samples, 3u);
  runStep(0);
  ASSERT_TRUE(session.onTick(from(tick(1), kGround), t));
  EXPECT_EQ(next().kind, Kind::kWait);  // the forged stamps did not stand in for step 0's plans
  // The real UAV 2's plan of step 0 binds the id: the forger's refused at any stamp.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(2)), AgentSession::PlanVerdict::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 3, plan(3, 0), "", key(3)), AgentSession::PlanVerdict::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 1), "", kForger), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(runStep(1), 2u);
  ASSERT_EQ(session.rejectedWriters().size(), 1u);
  EXPECT_EQ(session.rejectedWriters()[0].topic, "plan of UAV 2");
}

TEST_F(AgentOrigin, RealtimePlansAreBoundedByTheStepDueOnTheClock) {
  SessionConfig c = mission(false, /*realtime=*/true);
  c.time_scale = 10;  // a step every 0.05 s
  c.steps = 20;
  readyFromGround(c);
  session.onMissionAgain(kRun, "arrow", t.system_ns + kSecond, kGround, t);
  ASSERT_EQ(next().kind, Kind::kStartClock);
  advance(1.12);  // step 2.4 due
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 3), "", key(2), false, t), AgentSession::PlanVerdict::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 3, plan(3, 4), "", key(3), false, t), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(session.counters().rejected_samples, 1u);
}

TEST_F(AgentOrigin, HeldPlansAndHeldStatesAreTheGroundStationsToWrite) {
  readyFromGround();
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", kForger, /*held=*/true), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", kGround, /*held=*/true), AgentSession::PlanVerdict::kAccepted);
  EXPECT_FALSE(session.onResume(kRun, 2, kForger, t));
  EXPECT_TRUE(session.onResume(kRun, 2, kGround, t));
  EXPECT_EQ(session.counters().rejected_samples, 2u);
}

TEST_F(AgentOrigin, APeersStatusBindsItsIdSoAPlausiblyStampedPhantomPlanIsRefused) {
  readyFromGround();
  Claim real;
  real.from = key(2);
  real.run_id = kRun;
  real.state = AgentState::kReady;
  session.onPeerStatus(2, real);
  Claim other_run = real;
  other_run.from = kForger;
  other_run.run_id = kRun + 1;
  session.onPeerStatus(2, other_run);  // another run's: nothing
  ASSERT_TRUE(session.onTick(from(tick(0), kGround), t));
  runStep(0);
  // The forger is quicker than UAV 2 with a plan of the step just flown: refused all the same.
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", kForger), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(2)), AgentSession::PlanVerdict::kAccepted);
}

TEST(SenderKeyText, ParsesWhatItPrintsAndNothingElse) {
  const SenderKey k = key(66);
  ASSERT_TRUE(SenderKey::parse(k.text()));
  EXPECT_EQ(*SenderKey::parse(k.text()), k);
  EXPECT_EQ(*SenderKey::parse("01.0F.a3.5c.00.00.00.00.01.00.00.42"), *SenderKey::parse("01.0f.a3.5c.00.00.00.00.01.00.00.42"));
  EXPECT_FALSE(SenderKey::parse("01.0f.a3"));
  EXPECT_FALSE(SenderKey::parse("01-0f-a3-5c-00-00-00-00-01-00-00-42"));
  EXPECT_FALSE(SenderKey::parse("0g.0f.a3.5c.00.00.00.00.01.00.00.42"));
}

}  // namespace
