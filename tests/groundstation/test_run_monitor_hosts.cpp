// Link faults between hosts as the ground station's RunMonitor sees them (fake clock): a host
// cut off silences all of its UAVs at once; cut for good, the run ends naming every one of them;
// cut for a while (realtime), the steps their slots were held for and when they were heard again
// are recorded (run_status.json / summary.json "held_slots").
#include "support/run_monitor_fixture.hpp"

namespace {

using namespace skein;
using namespace skein::test;

class RunMonitorHosts : public RunMonitorTest {
 protected:
  // Time passes; only UAV 1 (on a host still connected) is heard.
  void passHearingOnlyUav1(double s) {
    for (; s > 1e-9; s -= std::min(s, 0.5)) {
      advance(std::min(s, 0.5));
      ASSERT_TRUE(monitor.onStatus(status(1, AgentState::kRunning), t));
    }
  }
  // Realtime x10 (a step every 0.05 s), 40 steps, started: step 0 due now.
  void startRealtime() {
    restart(realtimeConfig(3, 10));
    ready();
    ASSERT_EQ(next().kind, Kind::kStartClock);
    advance(1);
  }
  // The decisions due now; the steps of UAV id's held plans among them appended to held.
  void answers(int id, std::vector<std::int64_t>& held) {
    for (RunDecision d = next(); d.kind != Kind::kWait; d = next()) {
      ASSERT_NE(d.kind, Kind::kFail) << reason();
      if (d.kind == Kind::kHeldPlan && d.uav == id) held.push_back(d.step);
    }
  }
};

// UAVs 2 and 3 fly on the host that was cut off: both are lost by their silence, and when the
// first one's rejoin time is up the run ends naming both (not only the first).
TEST_F(RunMonitorHosts, AHostCutOffForGoodEndsTheRunNamingAllOfItsUavs) {
  MonitorConfig c = config();
  c.rejoin_timeout_s = 2;
  restart(c);
  flyTo(2);
  telemetryOf(2, {1});
  passHearingOnlyUav1(3.5);  // both silent for more than the heartbeat timeout
  std::vector<int> held_states;
  for (RunDecision d = next(); d.kind == Kind::kHoldState; d = next()) held_states.push_back(d.uav);
  EXPECT_EQ(held_states, std::vector<int>({2, 3}));
  EXPECT_FALSE(monitor.failure());
  passHearingOnlyUav1(2);
  EXPECT_EQ(next().kind, Kind::kFail);
  EXPECT_EQ(reason(), "UAV 2 did not rejoin within 2 s (lost UAV 2 (pid 102 on host): not heard from for 3 s, at "
                      "step 2); not back either: UAV 3");
  EXPECT_EQ(monitor.failure()->lost_ids, std::vector<int>({2, 3}));
  ASSERT_EQ(monitor.outages().size(), 2u);
  for (const Outage& o : monitor.outages()) EXPECT_EQ(o.rejoined_at_step, -1) << o.id;
}

// Realtime: UAV 3's host is cut off after its step 0; its slot is held from step 5 (more than 4
// steps behind) to step 8. The link is back: its writer's history brings the late rows of steps
// 1..8 (they do not end the slot), then its telemetry of step 9: heard again at step 9.
TEST_F(RunMonitorHosts, InRealtimeTheHeldSlotOfACutOffUavAndWhenItIsHeardAgainAreRecorded) {
  startRealtime();
  telemetryOf(0);
  std::vector<std::int64_t> held;
  for (std::int64_t k = 1; k <= 8; ++k) {
    advance(0.05);
    telemetryOf(k, {1, 2});
    answers(3, held);
  }
  EXPECT_EQ(held, std::vector<std::int64_t>({5, 6, 7, 8}));
  ASSERT_EQ(monitor.heldSlots().size(), 1u);
  EXPECT_EQ(monitor.heldSlots()[0].back_at_step, -1);  // not heard yet
  for (std::int64_t k = 1; k <= 8; ++k) telemetryOf(k, {3});  // the late rows
  EXPECT_EQ(monitor.heldSlots()[0].back_at_step, -1);
  advance(0.05);
  telemetryOf(9);
  answers(3, held);
  EXPECT_EQ(held.size(), 4u);  // no held plan once it is back
  ASSERT_EQ(monitor.heldSlots().size(), 1u);
  const HeldSlot& h = monitor.heldSlots()[0];
  EXPECT_EQ(h.id, 3);
  EXPECT_EQ(h.from_step, 5);
  EXPECT_EQ(h.to_step, 8);
  EXPECT_EQ(h.back_at_step, 9);
  EXPECT_TRUE(noticed("UAV 3 is heard again at step 9 (its slot was held for steps 5 .. 8)"));
  EXPECT_TRUE(monitor.outages().empty());  // never silent for the heartbeat timeout: not lost
  EXPECT_FALSE(monitor.failure());
}

// A second cut is a second held slot; a UAV never heard again keeps its slot open.
TEST_F(RunMonitorHosts, InRealtimeEachCutIsAHeldSlotOfItsOwn) {
  startRealtime();
  telemetryOf(0);
  std::vector<std::int64_t> held;
  std::int64_t k = 0;
  auto cutFor = [&](int steps) {
    const std::int64_t from = k + 1;
    for (int i = 0; i < steps; ++i) {
      advance(0.05);
      telemetryOf(++k, {1, 2});
      answers(3, held);
    }
    for (std::int64_t j = from; j <= k; ++j) telemetryOf(j, {3});
  };
  cutFor(6);  // held for steps 5, 6
  advance(0.05);
  telemetryOf(++k);  // step 7: back
  cutFor(7);         // steps 8..14: held for 12..14
  advance(0.05);
  telemetryOf(++k);  // step 15
  for (int i = 0; i < 6; ++i) {  // steps 16..21 without it, for good
    advance(0.05);
    telemetryOf(++k, {1, 2});
    answers(3, held);
  }
  ASSERT_EQ(monitor.heldSlots().size(), 3u);
  EXPECT_EQ(monitor.heldSlots()[0].from_step, 5);
  EXPECT_EQ(monitor.heldSlots()[0].to_step, 6);
  EXPECT_EQ(monitor.heldSlots()[0].back_at_step, 7);
  EXPECT_EQ(monitor.heldSlots()[1].from_step, 12);
  EXPECT_EQ(monitor.heldSlots()[1].to_step, 14);
  EXPECT_EQ(monitor.heldSlots()[1].back_at_step, 15);
  EXPECT_EQ(monitor.heldSlots()[2].from_step, 20);
  EXPECT_EQ(monitor.heldSlots()[2].back_at_step, -1);
}

}  // namespace
