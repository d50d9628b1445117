// Who flies which UAV id and which run, at the agent (AgentSession, fake clock): it joins only
// the run it was started for, gives its id up before its first step to a participant already
// flying it, and takes a neighbour's plans from one participant only. The ground station's side:
// test_identity_ground.cpp.
#include "support/agent_session_fixture.hpp"
#include "support/sender_keys.hpp"

#include <algorithm>
#include <utility>
#include <vector>

namespace {

using namespace skein;
using namespace skein::test;

class AgentIdentity : public AgentSessionTest {
 protected:
  // Mission, map and every endpoint, direct plans, no status of another UAV yet.
  void matchedWithoutPeerStatuses() {
    ASSERT_TRUE(session.onMission(mission(), t));
    ASSERT_EQ(next().kind, Kind::kStartMission);
    session.onObstacleMap(kRun, 1, {}, "");
    session.setMatching(allMatched());
  }
  static Claim claim(std::uint8_t who, std::int64_t step, AgentState state = AgentState::kRunning,
                     std::uint64_t run = kRun) {
    Claim c;
    c.from = key(who);
    c.run_id = run;
    c.state = state;
    c.step = step;
    c.pid = 4242;
    c.host = "elsewhere";
    return c;
  }
};

TEST_F(AgentIdentity, StartedForARunItTakesOnlyThatRunsMission) {
  AgentSession s(1, kRun);
  SessionConfig other = mission();
  other.run_id = kRun + 1;
  EXPECT_FALSE(s.onMission(other, t));
  EXPECT_FALSE(s.hasMission());
  EXPECT_EQ(s.statusRunId(), kRun);  // its status says which run it waits for
  EXPECT_EQ(s.next(t).kind, Kind::kWait);  // not an end: its run may still come
  EXPECT_TRUE(s.onMission(mission(), t));
  EXPECT_EQ(s.statusRunId(), kRun);
}

TEST_F(AgentIdentity, WithoutARunIdItTakesTheFirstMissionAndThenOnlyThatRun) {
  EXPECT_EQ(session.statusRunId(), 0u);
  ASSERT_TRUE(session.onMission(mission(), t));
  SessionConfig other = mission();
  other.run_id = kRun + 1;
  EXPECT_FALSE(session.onMission(other, t));
  EXPECT_EQ(session.mission().run_id, kRun);
  EXPECT_FALSE(session.takesStep(kRun + 1, 0));
}

TEST_F(AgentIdentity, BeforeItsFirstStepItGivesItsIdUpToOneAlreadyFlyingIt) {
  session.setSelf(key(1));
  session.onClaim(claim(9, 120));  // before the mission: kept for when it comes
  ASSERT_TRUE(session.onMission(mission(), t));
  const Decision d = next();  // not even its endpoints are created
  ASSERT_EQ(d.kind, Kind::kEnd);
  EXPECT_EQ(d.end, EndReason::kIdTaken);
  EXPECT_NE(d.message.find("pid 4242 on elsewhere"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("at step 120"), std::string::npos) << d.message;
  expectFailedStatus(session, t, "UAV id 1 already flown by pid 4242 on elsewhere");
}

TEST_F(AgentIdentity, AClaimThatComesWhileItPreparesEndsItToo) {
  session.setSelf(key(1));
  ASSERT_TRUE(session.onMission(mission(), t));
  ASSERT_EQ(next().kind, Kind::kStartMission);
  EXPECT_EQ(next().kind, Kind::kWait);
  session.onClaim(claim(9, 7));
  EXPECT_EQ(next().end, EndReason::kIdTaken);
  EXPECT_EQ(next().end, EndReason::kIdTaken);  // the answer from now on
}

TEST_F(AgentIdentity, ClaimsOfOtherRunsFinishedOrGoneParticipantsDoNotCount) {
  session.setSelf(key(5));
  ready();
  session.onClaim(claim(9, 120, AgentState::kRunning, kRun + 1));  // another run's UAV 1
  session.onClaim(claim(8, 400, AgentState::kDone));                // finished
  session.onClaim(claim(7, 3));
  session.onClaimGone(key(7));                                      // its writer is gone
  session.onClaim(claim(5, 3));                                     // its own status
  EXPECT_EQ(next().kind, Kind::kWait);
}

TEST_F(AgentIdentity, AtAStartUpTieTheLowerKeyKeepsTheId) {
  AgentSession higher(1), lower(1);
  higher.setSelf(key(8));
  lower.setSelf(key(4));
  for (AgentSession* s : {&higher, &lower}) ASSERT_TRUE(s->onMission(mission(), t));
  higher.onClaim(claim(4, -1, AgentState::kPreparing));
  lower.onClaim(claim(8, -1, AgentState::kPreparing));
  EXPECT_EQ(higher.next(t).end, EndReason::kIdTaken);
  EXPECT_EQ(lower.next(t).kind, Kind::kStartMission);
}

TEST_F(AgentIdentity, OnceItHasFlownAStepItKeepsItsId) {
  session.setSelf(key(5));
  ready();
  ASSERT_TRUE(session.onTick(tick(0), t));
  runStep(0);
  EXPECT_FALSE(session.watchesClaims());
  session.onClaim(claim(1, 0));
  ASSERT_TRUE(session.onTick(tick(1), t));
  plansOf(0);
  EXPECT_EQ(next().kind, Kind::kStep);
}

TEST_F(AgentIdentity, PlansOfAnIdComeFromOneParticipantOnly) {
  ready();
  ASSERT_TRUE(session.onTick(tick(2), t));  // ticks out to step 2: no stamp below is ahead
  ASSERT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(2)), AgentSession::PlanVerdict::kAccepted);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 1), "", key(9)), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 2), "", key(9)), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(session.counters().refused_plans, 2u);
  EXPECT_EQ(session.counters().invalid_samples, 0u);
  EXPECT_TRUE(noticed("refused plans of UAV 2 from participant " + key(9).text()));
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 1), "", key(2)), AgentSession::PlanVerdict::kAccepted);
  // Relayed plans (no sender key) are the ground station's, already checked.
  EXPECT_EQ(session.onPlan(kRun, 3, plan(3, 0), ""), AgentSession::PlanVerdict::kAccepted);
}

TEST_F(AgentIdentity, APlanThatOvertakesItsStepsTickIsTakenWhenTheTickComes) {
  // Direct plans, lockstep: a neighbour that got tick 0 first solved and sent its plan of step 0
  // before this agent's tick 0 came (seen in DdsRun.LockstepDirectPlansMatchSkeinSim): held, not
  // dropped, and flown with at step 1 like every other plan of step 0. (READY without the peers'
  // statuses: this agent knows no key of its own, so it did not wait for them.)
  matchedWithoutPeerStatuses();
  ASSERT_EQ(next().kind, Kind::kReady);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(2)), AgentSession::PlanVerdict::kDeferred);
  EXPECT_EQ(session.onPlan(kRun, 3, plan(3, 1), "", key(3)), AgentSession::PlanVerdict::kRefused)
      << "beyond the step in flight: nobody's yet, as before";
  session.onPeerStatus(2, claim(2, 0, AgentState::kReady));  // came in the plan's batch
  const std::uint64_t rejected = session.counters().rejected_samples;
  ASSERT_TRUE(session.onTick(tick(0), t));  // takes UAV 2's plan of step 0
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(9)), AgentSession::PlanVerdict::kRefused)
      << "UAV 2 is its participant's (bound by the status), the deferred plan taken";
  EXPECT_EQ(session.counters().refused_plans, 1u);
  EXPECT_EQ(session.onPlan(kRun, 3, plan(3, 0), "", key(3)), AgentSession::PlanVerdict::kAccepted);
  ASSERT_EQ(next().kind, Kind::kStep);
  session.beginStep(0, t);
  session.endStep(0);
  ASSERT_TRUE(session.onTick(tick(1), t));
  const Decision d = next();
  ASSERT_EQ(d.kind, Kind::kStep) << d.message;
  const StepInputs in1 = session.beginStep(1, t);
  std::vector<std::pair<int, std::int64_t>> got;
  for (const NeighbourPlan& p : in1.plans) got.emplace_back(p.id, p.step);
  std::sort(got.begin(), got.end());
  const std::vector<std::pair<int, std::int64_t>> want = {{2, 0}, {3, 0}};
  EXPECT_EQ(got, want);
  EXPECT_EQ(session.counters().rejected_samples, rejected) << "nothing dropped since";
}

TEST_F(AgentIdentity, WithDirectPlansItIsReadyOnceThePeersStatusesBoundTheirIds) {
  // A phantom plan that came between tick 0 and a neighbour's status bound the neighbour's id to
  // the forger (DdsForgery.PhantomPlansInAnotherUavsNameAreDroppedAndCounted, 1 run in 4).
  session.setSelf(key(1));
  matchedWithoutPeerStatuses();
  EXPECT_EQ(next().kind, Kind::kWait);
  const auto status = session.takeStatus(t);
  ASSERT_TRUE(status);
  EXPECT_NE(status->reason.find("waiting for: statuses of UAVs 2, 3"), std::string::npos) << status->reason;
  session.onPeerStatus(2, claim(2, -1, AgentState::kReady));
  EXPECT_EQ(next().kind, Kind::kWait);
  session.onPeerStatus(3, claim(3, -1, AgentState::kReady));
  EXPECT_EQ(next().kind, Kind::kReady);
  ASSERT_TRUE(session.onTick(tick(0), t));
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(9)), AgentSession::PlanVerdict::kRefused);
  EXPECT_EQ(session.onPlan(kRun, 2, plan(2, 0), "", key(2)), AgentSession::PlanVerdict::kAccepted);
}

TEST_F(AgentIdentity, APeerWhoseStatusNeverComesIsWaitedForThePlanTimeoutOnly) {
  session.setSelf(key(1));
  matchedWithoutPeerStatuses();
  session.onPeerStatus(2, claim(2, -1, AgentState::kReady));
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(mission().plan_timeout_s - 0.1);
  EXPECT_EQ(next().kind, Kind::kWait);
  advance(0.2);
  EXPECT_EQ(next().kind, Kind::kReady) << "UAV 3's agent may be lost: the run goes on";
}

}  // namespace
