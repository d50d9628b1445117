// Who flies which UAV id and which run, at the ground station (RunMonitor, fake clock): a UAV id
// is bound to the participant that first speaks for it in the run, others are refused (counted,
// named once); a second ground station of a run gives way before step 0. The agent's side:
// test_identity_agent.cpp.
#include "support/run_monitor_fixture.hpp"
#include "support/sender_keys.hpp"

namespace {

using namespace skein;
using namespace skein::test;

class GroundIdentity : public RunMonitorTest {
 protected:
  StatusSample statusFrom(int id, AgentState state, std::uint8_t who, int pid) {
    StatusSample s = status(id, state);
    s.from = key(who);
    s.pid = pid;
    return s;
  }
  TelemetrySample telemetryFrom(int id, std::int64_t step, std::uint8_t who) {
    TelemetrySample s = telemetry(id, step);
    s.from = key(who);
    return s;
  }
  // UAVs 1, 2, 3 held by participants 1, 2, 3 and ready: step 0 ticked.
  void runningWithHolders() {
    for (int id : {1, 2, 3})
      ASSERT_TRUE(monitor.onStatus(statusFrom(id, AgentState::kReady, static_cast<std::uint8_t>(id), 100 + id), t));
    monitor.setMatching({3, 3, 3});
    ASSERT_EQ(next().kind, Kind::kReady);
    expectTick(0);
  }
};

TEST_F(GroundIdentity, ASecondParticipantClaimingAFlyingIdIsRefusedCountedAndNamed) {
  runningWithHolders();
  for (int id : {1, 2, 3}) ASSERT_EQ(monitor.onTelemetry(telemetryFrom(id, 0, id), t), Verdict::kAccepted);
  expectTick(1);
  // The impostor: its status and its telemetry of the step in flight are refused.
  EXPECT_FALSE(monitor.onStatus(statusFrom(3, AgentState::kPreparing, 9, 999), t));
  EXPECT_EQ(monitor.onTelemetry(telemetryFrom(3, 1, 9), t), Verdict::kRefused);
  EXPECT_EQ(monitor.onTelemetry(telemetryFrom(3, 1, 9), t), Verdict::kRefused);
  ASSERT_EQ(monitor.refusedClaims().size(), 1u);
  const RefusedClaim& r = monitor.refusedClaims()[0];
  EXPECT_EQ(r.id, 3);
  EXPECT_EQ(r.who, key(9));
  EXPECT_EQ(r.pid, 999);
  EXPECT_EQ(r.holder, key(3));
  EXPECT_EQ(r.samples, 3u);
  // Named once, both participants in it.
  int named = 0;
  for (const Notice& n : monitor.takeNotices())
    if (n.text.find("refused participant " + key(9).text()) != std::string::npos) {
      ++named;
      EXPECT_NE(n.text.find(key(3).text()), std::string::npos) << n.text;
      EXPECT_NE(n.text.find("pid 103"), std::string::npos) << n.text;
    }
  EXPECT_EQ(named, 1);
  // The holder's own sample still counts; the UAV's record is the holder's.
  EXPECT_EQ(monitor.onTelemetry(telemetryFrom(3, 1, 3), t), Verdict::kAccepted);
  EXPECT_EQ(monitor.uavs()[2].pid, 103);
  // The impostor's failed status or lost liveliness changes nothing.
  EXPECT_FALSE(monitor.onStatus(statusFrom(3, AgentState::kFailed, 9, 999), t));
  monitor.onLivelinessLost(3, key(9), t);
  EXPECT_FALSE(monitor.failure());
}

TEST_F(GroundIdentity, InvalidSamplesOfAnotherParticipantAreCountedAsInvalidNotAsClaims) {
  runningWithHolders();
  TelemetrySample bad = telemetryFrom(2, 0, 9);
  bad.bad = "speed_mps nan";
  EXPECT_EQ(monitor.onTelemetry(bad, t), Verdict::kInvalid);
  EXPECT_TRUE(monitor.refusedClaims().empty());
}

TEST_F(GroundIdentity, BeforeStepZeroTheLowerKeyKeepsTheIdAsTheAgentsDecide) {
  ASSERT_TRUE(monitor.onStatus(statusFrom(2, AgentState::kPreparing, 8, 208), t));
  ASSERT_TRUE(monitor.onStatus(statusFrom(2, AgentState::kPreparing, 4, 204), t));  // lower: takes it
  EXPECT_FALSE(monitor.onStatus(statusFrom(2, AgentState::kFailed, 8, 208), t));    // the other gave way
  EXPECT_EQ(monitor.origins().holder(2), key(4));
  EXPECT_EQ(monitor.uavs()[1].pid, 204);
  ASSERT_EQ(monitor.refusedClaims().size(), 1u);
  EXPECT_EQ(monitor.refusedClaims()[0].who, key(8));
  EXPECT_FALSE(monitor.failure());
}

TEST_F(GroundIdentity, TheHoldersLostLivelinessReleasesTheIdForARejoin) {
  runningWithHolders();
  monitor.onLivelinessLost(2, key(2), t);
  ASSERT_TRUE(monitor.failure());  // a lost UAV still ends the run
  EXPECT_FALSE(monitor.origins().held(2));
}

TEST_F(GroundIdentity, StatusesWithoutAMissionDoNotBindAndAreNotWatched) {
  StatusSample waiting = status(1, AgentState::kWaitingMission, 0);
  waiting.from = key(5);
  EXPECT_FALSE(monitor.onStatus(waiting, t));
  EXPECT_TRUE(monitor.uavs()[0].appeared);
  EXPECT_FALSE(monitor.origins().held(1));
}

TEST_F(GroundIdentity, ASecondGroundStationOfTheRunGivesWayBeforeStepZero) {
  monitor.onOtherGround(key(7), "arrow-otherhost-4242");
  ASSERT_TRUE(monitor.failure());
  EXPECT_TRUE(monitor.failure()->refused);
  EXPECT_NE(monitor.failure()->reason.find("arrow-otherhost-4242"), std::string::npos);
  EXPECT_NE(monitor.failure()->reason.find("run 7"), std::string::npos);
}

TEST_F(GroundIdentity, AGroundStationAlreadyFlyingKeepsItsRun) {
  runningWithHolders();
  monitor.onOtherGround(key(7), "arrow-otherhost-4242");
  monitor.onOtherGround(key(7), "arrow-otherhost-4242");
  EXPECT_FALSE(monitor.failure());
  int warned = 0;
  for (const Notice& n : monitor.takeNotices()) warned += n.text.find("arrow-otherhost-4242") != std::string::npos;
  EXPECT_EQ(warned, 1);
}

}  // namespace
