// Safe mode's arrival envelope (arrival_envelope.hpp): the tangent arc's angle by hand, when it
// engages and releases, its roll-out, and a UAV flown onto its slot's track by the whole
// controller with and without it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "skein/safety/arrival_envelope.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/eval/simulation.hpp"
#include "support/eastward_flight.hpp"

using namespace skein;
using skein::test::uavAt;

namespace {
// The reference point at (0, 0) flying east at 150 m/s: the slot (0, 0)'s track is y = 0.
std::vector<ReferencePoint> eastWindow(const ControllerParams& p) {
  std::vector<ReferencePoint> w(static_cast<std::size_t>(p.horizon + 1));
  for (int s = 0; s <= p.horizon; ++s) {
    w[static_cast<std::size_t>(s)] = test::eastAt(150.0 * p.dt_s * s, 0);
  }
  return w;
}

}  // namespace

class ArrivalEnvelopeTest : public ::testing::Test {
 protected:
  ControllerParams params;  // roll bound 30 deg: the envelope's arcs at 18 deg
  FormationOffset slot{0, 0};
  NmpcProblem problem;
  LookaheadTail tail;
};

TEST_F(ArrivalEnvelopeTest, AllowedAngleIsTheTangentArcsByHand) {
  // r = v^2 / (g tan 18 deg) = 22500 / (9.81 * 0.3249197) = 7058.9 m at 150 m/s; 1 km off the
  // track: acos(1 - 1000 / 7058.9) = 30.87 deg; 12549 m at 200 m/s: 23.03 deg.
  const ArrivalEnvelope env(params);
  EXPECT_NEAR(radToDeg(env.allowedAngle_rad(1000, 150)), 30.870, 0.001);
  EXPECT_NEAR(radToDeg(env.allowedAngle_rad(-1000, 150)), 30.870, 0.001);
  EXPECT_NEAR(radToDeg(env.allowedAngle_rad(1000, 200)), 23.03, 0.01);
  EXPECT_DOUBLE_EQ(env.allowedAngle_rad(0, 150), 0.0);
  EXPECT_DOUBLE_EQ(env.allowedAngle_rad(20000, 150), M_PI);  // beyond 2 r: any angle
}

TEST_F(ArrivalEnvelopeTest, TrackErrorIsCrossAndAlongTheSlotsTrack) {
  const ArrivalEnvelope env(params);
  const SlotTrackError t = env.trackError(eastWindow(params)[0], slot, -300, 1000);
  EXPECT_NEAR(t.cross_m, -1000, 1e-9);  // north of an eastward track: to its left
  EXPECT_NEAR(t.along_m, 300, 1e-9);    // the slot is 300 m ahead
  EXPECT_NEAR(t.heading_rad, degToRad(90), 1e-12);
  EXPECT_NEAR(t.speed_mps, 150, 1e-12);
}

TEST_F(ArrivalEnvelopeTest, AlongAtCrossingByHand) {
  // 1 km left of the track, the slot 400 m behind, 45 deg towards the track at 150 m/s: it
  // meets the track after 1000 / (150 sin 45) = 9.43 s, having lost 150 - 150 cos 45 = 43.9 m/s
  // along it: 414.2 m, so 14.2 m behind the slot.
  const ArrivalEnvelope env(params);
  const SlotTrackError now = env.trackError(eastWindow(params)[0], slot, 400, 1000);
  EXPECT_NEAR(env.alongAtCrossing_m(now, degToRad(45), 150), 14.2, 0.05);
  EXPECT_TRUE(std::isinf(env.alongAtCrossing_m(now, 0.0, 150)));  // parallel: never
}

TEST_F(ArrivalEnvelopeTest, EngagesOnlyClosingMoreSteeplyThanTheArcNearTheSlot) {
  const auto w = eastWindow(params);
  // 1 km left of the track, 400 m ahead of the slot: the arc allows 30.9 deg at 150 m/s.
  ArrivalEnvelope env(params);
  EXPECT_FALSE(env.plan(uavAt(400, 1000, 90 + 25, 150), w, slot, problem, tail));  // 25 deg: flyable
  EXPECT_FALSE(env.plan(uavAt(400, 1000, 90 - 45, 150), w, slot, problem, tail));  // turned away
  // 45 deg, but it meets the track 3.4 km behind the slot: catching up turns it onto it.
  EXPECT_FALSE(env.plan(uavAt(-3000, 1000, 90 + 45, 150), w, slot, problem, tail));
  EXPECT_TRUE(env.plan(uavAt(400, 1000, 90 + 45, 150), w, slot, problem, tail));   // too steep, near
  EXPECT_TRUE(env.plan(uavAt(400, 1000, 90 + 25, 150), w, slot, problem, tail));   // held
  EXPECT_FALSE(env.plan(uavAt(-50, 60, 90 + 25, 150), w, slot, problem, tail));    // < 100 m: released
  EXPECT_FALSE(env.plan(uavAt(400, 1000, 90 + 25, 150), w, slot, problem, tail));  // not again
  // Close to the slot it never engages, however steep: formation keeping is the slot's.
  EXPECT_FALSE(env.plan(uavAt(-100, 80, 90 + 80, 150), w, slot, problem, tail));
  // Faster, the arc is wider: 25 deg is too steep at 200 m/s (allowed 23.03 deg).
  EXPECT_TRUE(env.plan(uavAt(0, 1000, 90 + 25, 200), w, slot, problem, tail));
  env.reset();
  EXPECT_FALSE(env.engaged());
}

TEST_F(ArrivalEnvelopeTest, NeverEngagedAlignedOnTheTrack) {
  // 5 m off the track, 2.5 deg towards it, 300 m behind the slot: steeper than the arc allows
  // there (2.2 deg), but aligned within 30 m and 0.05 rad: the slot's pursuit, every step.
  ArrivalEnvelope env(params);
  const auto w = eastWindow(params);
  for (int k = 0; k < 3; ++k)
    EXPECT_FALSE(env.plan(uavAt(-300, 5, 92.5, 150), w, slot, problem, tail)) << k;
}

TEST_F(ArrivalEnvelopeTest, SteersOntoTheEnvelopesCourseFromEitherSide) {
  // Engaged at 45 deg, then at 20 deg: the envelope's course is 90 + 30.9 deg, so it turns right,
  // towards it (a course on the wrong side of the track, 59 deg, would turn left).
  ArrivalEnvelope env(params);
  const auto w = eastWindow(params);
  ASSERT_TRUE(env.plan(uavAt(400, 1000, 90 + 45, 150), w, slot, problem, tail));
  ASSERT_TRUE(env.plan(uavAt(400, 1000, 90 + 20, 150), w, slot, problem, tail));
  EXPECT_GT(problem.desired_input[0][kCmdRoll], 0.0);
  // The look-ahead goes on along the envelope's course at k+N, between the two.
  EXPECT_GT(tail.heading_rad, degToRad(90 + 20));
  EXPECT_LT(tail.heading_rad, degToRad(90 + 31));
  // Mirrored: 1 km right of the track, the course is 90 - 30.9 deg.
  ArrivalEnvelope mirrored(params);
  ASSERT_TRUE(mirrored.plan(uavAt(400, -1000, 90 - 45, 150), w, slot, problem, tail));
  ASSERT_TRUE(mirrored.plan(uavAt(400, -1000, 90 - 20, 150), w, slot, problem, tail));
  EXPECT_LT(problem.desired_input[0][kCmdRoll], 0.0);
}

TEST_F(ArrivalEnvelopeTest, RollOutTurnsTowardsTheArcAtTheSpeedAlongTheTrack) {
  ArrivalEnvelope env(params);
  const StateVector x = uavAt(400, 1000, 90 + 45, 150);
  ASSERT_TRUE(env.plan(x, eastWindow(params), slot, problem, tail));
  EXPECT_DOUBLE_EQ(problem.desired[0].x_m, x[kX]);
  EXPECT_DOUBLE_EQ(problem.desired[0].heading_rad, x[kHeading]);
  // The slot 400 m behind: (150 - 0.1 * 400) / cos 30.86 deg = 128.2 m/s.
  EXPECT_NEAR(problem.desired_input[0][kCmdSpeed], 128.15, 0.05);
  for (int s = 0; s < params.horizon; ++s) {
    // Turning left, out of the 45 deg towards the envelope's 31 deg.
    EXPECT_LT(problem.desired_input[s][kCmdRoll], 0.0) << s;
    EXPECT_GE(problem.desired_input[s][kCmdRoll], -params.bounds.roll_max_rad) << s;
    EXPECT_GE(problem.desired_input[s][kCmdSpeed], params.bounds.speed_min_mps) << s;
    EXPECT_LT(problem.desired[s + 1].heading_rad, problem.desired[s].heading_rad) << s;
  }
}

namespace {
// One UAV 1.5 km left of its slot's track and 500 m ahead, heading 50 deg across it at 190 m/s,
// flown by the whole safe-mode controller: how far it overshoots to the track's other side.
double overshoot_m(bool arrival_envelope) {
  Scenario sc = parseScenario(
      "name: arrival\nduration_s: 120\ndt_s: 0.5\nhorizon: 5\n"
      "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
      "uavs:\n"
      "  - {id: 1, offset_m: [0, 0], initial: {x_m: 500, y_m: 1500, heading_deg: 140, "
      "speed_mps: 190, roll_deg: 0}}\n",
      "arrival.yaml");
  sc.controller.safety.arrival_envelope = arrival_envelope;
  InProcessSimulation sim(sc, sc.delay);
  double south = 0;
  while (!sim.done()) {
    sim.step();
    south = std::min(south, sim.uavs()[0]->state().y_m);
  }
  return -south;
}
}  // namespace

TEST(ArrivalEnvelopeFlightTest, ArrivesOnTheTrackWithoutTheOvershoot) {
  const double with = overshoot_m(true), without = overshoot_m(false);
  RecordProperty("overshoot_with_m", std::to_string(with));
  RecordProperty("overshoot_without_m", std::to_string(without));
  // Measured: 95 m with it (the NMPC cuts the arc's entry a little), 747 m without.
  EXPECT_LT(with, 150.0) << "without the envelope: " << without;
  EXPECT_GT(without, 3 * with + 200) << "with the envelope: " << with;
}
