// The identity rules of common/protocol on their own (agent_identity.hpp, ground_identity.hpp):
// who keeps a claimed id, a forged plan refused and counted once, a deferred plan taken once its
// sender's status binds the id. The sessions' tests (tests/agent, tests/groundstation) check the
// same rules through AgentSession and RunMonitor.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "support/sender_keys.hpp"
#include "skein/protocol/agent_identity.hpp"
#include "skein/protocol/ground_identity.hpp"

namespace {

using namespace skein;
using skein::test::key;

struct TestPlan {
  int id = 0;
  std::int64_t step = 0;
};

struct Taken {
  int id;
  SenderKey from;
  std::int64_t step;
};

class IdentityRules : public ::testing::Test {
 protected:
  static constexpr double kStaleSteps = 6;
  AgentOrigins origins;
  PlanSenders<TestPlan> plans;
  Notices log;
  std::vector<Taken> taken;

  PlanAdmission admit(int id, std::int64_t step, std::uint8_t who, bool early = false) {
    return plans.admit(id, {id, step}, key(who), early, kStaleSteps, origins, log);
  }
  void takeDue(std::int64_t tick) {
    plans.takeDue(tick, origins, log, [&](int id, const SenderKey& from, const TestPlan& p) {
      taken.push_back({id, from, p.step});
    });
  }
  int warnings() {
    int n = 0;
    for (const Notice& m : log.take()) n += m.level == Notice::Level::kWarn;
    return n;
  }
};

TEST_F(IdentityRules, AClaimantThatFlewOrHasTheLowerKeyKeepsTheId) {
  origins.setSelf(key(5));
  origins.onClaim({key(8), 7, AgentState::kPreparing, -1, 800, "h"});  // higher key, not flown: ours
  EXPECT_EQ(origins.idTakenBy(7), nullptr);
  origins.onClaim({key(9), 8, AgentState::kRunning, 3, 900, "h"});  // another run's
  EXPECT_EQ(origins.idTakenBy(7), nullptr);
  origins.onClaim({key(4), 7, AgentState::kPreparing, -1, 400, "h"});  // lower key
  ASSERT_NE(origins.idTakenBy(7), nullptr);
  EXPECT_EQ(origins.idTakenBy(7)->pid, 400);
  origins.onClaimGone(key(4));
  origins.onClaim({key(8), 7, AgentState::kRunning, 2, 800, "h"});  // has flown: it keeps the id
  ASSERT_NE(origins.idTakenBy(7), nullptr);
  EXPECT_EQ(origins.idTakenBy(7)->pid, 800);
  origins.onClaim({key(8), 7, AgentState::kDone, 4, 800, "h"});  // finished: flies nothing
  EXPECT_EQ(origins.idTakenBy(7), nullptr);
}

TEST_F(IdentityRules, TheGroundStationSettlesAStartUpTieByTheLowerKeyThenKeepsTheHolder) {
  GroundOrigins g;
  EXPECT_TRUE(g.claim(2, key(8), {208, "a"}, {}, true, log));
  EXPECT_TRUE(g.claim(2, key(4), {204, "b"}, {208, "a"}, true, log));  // lower, before step 0: takes it
  EXPECT_EQ(g.holder(2), key(4));
  ASSERT_EQ(g.refused().size(), 1u);
  EXPECT_EQ(g.refused()[0].who, key(8));
  EXPECT_FALSE(g.claim(2, key(1), {201, "c"}, {204, "b"}, false, log));  // lower, but flying: refused
  EXPECT_FALSE(g.claim(2, key(1), {201, "c"}, {204, "b"}, false, log));
  EXPECT_EQ(g.holder(2), key(4));
  ASSERT_EQ(g.refused().size(), 2u);
  EXPECT_EQ(g.refused()[1].samples, 2u);
  EXPECT_EQ(warnings(), 2) << "the tie and the refusal, each named once";
  g.release(2);  // its holder is lost: the refused participant may take the id now
  EXPECT_TRUE(g.claim(2, key(1), {201, "c"}, {}, false, log));
  EXPECT_EQ(g.refused().size(), 1u);
}

TEST_F(IdentityRules, AForgedPlanIsRefusedAndCountedOnce) {
  plans.bindByStatus(2, key(2));
  EXPECT_EQ(admit(2, 3, 2), PlanAdmission::kAccepted);
  EXPECT_EQ(admit(2, 3, 66), PlanAdmission::kRefused);  // an outsider's plan in UAV 2's name
  EXPECT_EQ(plans.refused(), 1u);
  EXPECT_EQ(warnings(), 1);
  EXPECT_EQ(admit(2, 4, 2), PlanAdmission::kAccepted);  // the holder's next plan still counts
  EXPECT_EQ(plans.refused(), 1u);
}

TEST_F(IdentityRules, AContendersPlansAreTakenWhenTheIdIsReleased) {
  EXPECT_EQ(admit(2, 1, 2), PlanAdmission::kAccepted);  // the first valid plan binds the id
  EXPECT_EQ(admit(2, 2, 9), PlanAdmission::kRefused);
  EXPECT_EQ(admit(2, 3, 9), PlanAdmission::kRefused);
  plans.release(2, "released", log, [&](int id, const SenderKey& from, const TestPlan& p) {
    taken.push_back({id, from, p.step});
    EXPECT_EQ(plans.admit(id, p, from, false, kStaleSteps, origins, log), PlanAdmission::kAccepted);
  });
  ASSERT_EQ(taken.size(), 2u);
  EXPECT_EQ(taken[0].from, key(9));
  EXPECT_EQ(taken[1].step, 3);
  EXPECT_EQ(plans.heldBy(key(9)), std::vector<int>{2});
}

TEST_F(IdentityRules, AStaleHoldersIdGoesToTheNextSender) {
  EXPECT_EQ(admit(2, 1, 2), PlanAdmission::kAccepted);
  EXPECT_EQ(admit(2, 7, 9), PlanAdmission::kRefused);   // 6 steps: not stale yet
  EXPECT_EQ(admit(2, 8, 9), PlanAdmission::kAccepted);  // 7 steps after the holder's newest
  EXPECT_EQ(plans.heldBy(key(9)), std::vector<int>{2});
}

TEST_F(IdentityRules, ADeferredPlanIsTakenOnceItsSendersStatusBindsTheId) {
  EXPECT_EQ(admit(2, 0, 2, true), PlanAdmission::kDeferred);   // step 0 not ticked, id unbound
  EXPECT_EQ(admit(3, 0, 66, true), PlanAdmission::kDeferred);  // an outsider, never bound
  plans.bindByStatus(2, key(2));                               // UAV 2's status comes
  takeDue(0);
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].id, 2);
  EXPECT_EQ(taken[0].from, key(2));
  ASSERT_EQ(origins.rejected().list().size(), 1u);  // the outsider's plan: rejected, named
  EXPECT_EQ(origins.rejected().list()[0].from, key(66));
  takeDue(1);
  EXPECT_EQ(taken.size(), 1u) << "taken once";
  EXPECT_EQ(origins.rejected().total(), 1u);
}

TEST_F(IdentityRules, TheControlPlaneComesFromTheMissionsWriterUntilItFallsSilent) {
  origins.expectGround(key(1));
  EXPECT_FALSE(origins.missionFrom(key(2), log));
  EXPECT_TRUE(origins.missionFrom(key(1), log));
  origins.bindGround(key(1));
  EXPECT_FALSE(origins.fromGround(key(2), "tick", std::nullopt, log));
  EXPECT_FALSE(origins.fromGround(key(2), "tick", std::nullopt, log));
  EXPECT_EQ(origins.rejected().total(), 3u);
  EXPECT_EQ(origins.rejected().list().size(), 2u);  // per writer and topic
  EXPECT_TRUE(origins.fromGround(key(2), "tick", 2.0, log));  // silent: the next one takes over
  EXPECT_EQ(origins.ground(), key(2));
  EXPECT_TRUE(origins.fromGround({}, "tick", std::nullopt, log));  // unknown senders: not checked
}

}  // namespace
