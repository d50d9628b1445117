// Where the run's samples may come from, at the ground station (RunMonitor, fake clock), with
// DDS Security off: telemetry stamped ahead of the step in flight (in both clocks) is dropped
// before it can bind a UAV id, and a mission of this run written after this ground station's is
// a copy, counted, not a reason to give way. The agent's side: test_origin_agent.cpp.
#include "support/run_monitor_fixture.hpp"
#include "support/sender_keys.hpp"

namespace {

using namespace skein;
using namespace skein::test;

const SenderKey kForger = key(66);

class GroundOrigin : public RunMonitorTest {
 protected:
  TelemetrySample forged(int id, std::int64_t step) {
    TelemetrySample s = telemetry(id, step);
    s.from = kForger;
    return s;
  }
};

TEST_F(GroundOrigin, LockstepTelemetryAheadOfTheTickIsDroppedAndBindsNoId) {
  // Before step 0 every step is ahead: the forger cannot take UAV 1 before its agent speaks.
  EXPECT_EQ(monitor.onTelemetry(forged(1, 0), t), Verdict::kInvalid);
  ready();
  expectTick(0);
  EXPECT_EQ(monitor.onTelemetry(forged(1, 3), t), Verdict::kInvalid);
  EXPECT_NE(monitor.origins().holder(1), kForger);
  telemetryOf(0);  // the real agents' (no key) are taken
  ASSERT_EQ(monitor.rejectedWriters().size(), 1u);
  const RejectedWriter& w = monitor.rejectedWriters()[0];
  EXPECT_EQ(w.from, kForger);
  EXPECT_EQ(w.topic, "telemetry of UAV 1");
  EXPECT_EQ(w.count, 2u);
  EXPECT_TRUE(noticed("dropped a sample from participant " + kForger.text() + " (telemetry of UAV 1)"));
  EXPECT_EQ(monitor.invalidSamples(), 0u);
}

TEST_F(GroundOrigin, RealtimeTelemetryAheadOfTheClockIsDropped) {
  MonitorConfig c = config(false, true);
  c.steps = 400;
  c.time_scale = 10;  // a step every 0.05 s
  restart(c);
  EXPECT_EQ(monitor.onTelemetry(forged(1, 0), t), Verdict::kInvalid);  // no clock yet
  ready();
  ASSERT_EQ(next().kind, Kind::kStartClock);  // step 0 in 1 s
  advance(1.12);                              // step 2.4 due
  // Every future step at once: none is taken.
  for (std::int64_t k = 4; k < 400; ++k) EXPECT_EQ(monitor.onTelemetry(forged(1, k), t), Verdict::kInvalid);
  EXPECT_EQ(monitor.onTelemetry(telemetry(1, 3), t), Verdict::kAccepted);
  ASSERT_EQ(monitor.rejectedWriters().size(), 1u);
  EXPECT_EQ(monitor.rejectedWriters()[0].count, 397u);
  EXPECT_TRUE(noticed("step 0 is ahead of the realtime clock's step"));  // the first one named
}

TEST_F(GroundOrigin, AMissionOfThisRunWrittenAfterOursIsACopyNotAReasonToGiveWay) {
  monitor.onOtherGround(kForger, "arrow-host-1", /*after_ours=*/true);
  monitor.onOtherGround(kForger, "arrow-host-1", true);
  EXPECT_FALSE(monitor.failure());
  ASSERT_EQ(monitor.rejectedWriters().size(), 1u);
  EXPECT_EQ(monitor.rejectedWriters()[0].topic, "mission");
  EXPECT_EQ(monitor.rejectedWriters()[0].count, 2u);
  monitor.onOtherGround(key(7), "arrow-otherhost-4242");  // written before ours: it has the run
  EXPECT_TRUE(monitor.failure());
}

}  // namespace
