// Safe mode's form-up guide (formup_guide.hpp): engagement, the pursuit without obstacles, and
// the side an obstacle between a UAV and its slot is passed on. Hand-made geometries.
#include <gtest/gtest.h>

#include <cmath>

#include "skein/safety/safe_controller.hpp"
#include "skein/safety/formup_guide.hpp"
#include "support/eastward_flight.hpp"

using namespace skein;
using skein::test::eastAt;
using skein::test::uavAt;

namespace {
// The guide's manoeuvre flown on the NMPC's grid: the desired states of s = 0..N.
double northmost(const FormUpPlan& p, int n) {
  double y = -1e18;
  for (int s = 0; s <= n; ++s) y = std::max(y, p.desired[s].y_m);
  return y;
}
}  // namespace

class FormUpGuideTest : public ::testing::Test {
 protected:
  ControllerParams params;
  FormationOffset slot{0, 0};  // the slot is the reference point
};

TEST_F(FormUpGuideTest, EngagesFarFromTheSlotAndReleasesCloseWithHysteresis) {
  // An obstacle 140 m from the pursuit's path (margin 60 m, buffer 200 m): in the way.
  FormUpGuide guide(params, slot);
  const std::vector<Obstacle> near{{-350, 300, 100}};
  EXPECT_FALSE(guide.plan(uavAt(-500, 0, 90, 150), eastAt(0, 0), near).active);  // < 600 m
  EXPECT_TRUE(guide.plan(uavAt(-700, 0, 90, 150), eastAt(0, 0), near).active);   // > 600 m
  EXPECT_TRUE(guide.plan(uavAt(-500, 0, 90, 150), eastAt(0, 0), near).active);   // held
  EXPECT_FALSE(guide.plan(uavAt(-300, 0, 90, 150), eastAt(0, 0), near).active);  // < 350 m
  EXPECT_FALSE(guide.plan(uavAt(-500, 0, 90, 150), eastAt(0, 0), near).active);  // not again
  guide.plan(uavAt(-700, 0, 90, 150), eastAt(0, 0), near);
  guide.reset();
  EXPECT_FALSE(guide.plan(uavAt(-500, 0, 90, 150), eastAt(0, 0), near).active);
}

TEST_F(FormUpGuideTest, OnlyWhereAnObstacleIsInTheWay) {
  // 3 km behind on the slot's line: nothing in the way (none, or one 1 km off the line) leaves
  // the slot tracking alone; one 150 m from the line engages it, and the guide still speeds up
  // to close the gap.
  const StateVector x = uavAt(-3000, 0, 90, 150);
  EXPECT_FALSE(FormUpGuide(params, slot).plan(x, eastAt(0, 0), {}).active);
  EXPECT_FALSE(FormUpGuide(params, slot).plan(x, eastAt(0, 0), {{2000, 1500, 400}}).active);
  FormUpGuide guide(params, slot);
  const FormUpPlan& p = guide.plan(x, eastAt(0, 0), {{2000, 610, 400}});
  ASSERT_TRUE(p.active);
  EXPECT_GE(p.clearance_m, 0.0);
  EXPECT_GT(p.desired_input[0][kCmdSpeed], 150);
  // The guide's hold: in the way once, it stays on for hold_s although the obstacle is gone.
  const std::vector<Obstacle> none;
  for (int k = 1; k < 20; ++k) EXPECT_TRUE(guide.plan(x, eastAt(0, 0), none).active) << k;
  EXPECT_FALSE(guide.plan(x, eastAt(0, 0), none).active);
}

TEST_F(FormUpGuideTest, PassesAnObstacleBetweenOnTheSlotsSide) {
  // The UAV flies straight at an obstacle whose centre lies 300 m north of the line to the
  // slot: the short way round is south (a right turn), clear of the margin.
  FormUpGuide guide(params, slot);
  const std::vector<Obstacle> obstacles{{-1500, 300, 500}};
  const FormUpPlan& p = guide.plan(uavAt(-4500, 300, 90, 150), eastAt(0, 0), obstacles);
  ASSERT_TRUE(p.active);
  EXPECT_GE(p.clearance_m, 0.0);
  EXPECT_GT(p.desired[params.horizon].heading_rad, degToRad(90));  // turning right
  EXPECT_LE(northmost(p, params.horizon), 300.0);
  EXPECT_LT(p.aim.y(), 300.0);  // 10 s on, south of its start: the escape side's goal
  // Mirrored (the centre south of the line), it goes north.
  FormUpGuide mirrored(params, slot);
  const FormUpPlan& q =
      mirrored.plan(uavAt(-4500, -300, 90, 150), eastAt(0, 0), {{-1500, -300, 500}});
  EXPECT_LT(q.desired[params.horizon].heading_rad, degToRad(90));
  EXPECT_GT(q.aim.y(), -300.0);
}

TEST_F(FormUpGuideTest, TurnsEarlyWhereTheDirectTurnIsTooWideAtFullSpeed) {
  // paper_arrow --random-init 176, UAV 4 at t = 0 (slot 500 m left of and 288 m behind the
  // reference point): 2.3 km behind its slot, heading 60 deg at the south half of obstacle 0.
  // Without the guide it sped up, could not turn south of the obstacle at 200 m/s, and went
  // round its north side (formed at 152.5 s). The guide's manoeuvre stays south of it.
  FormUpGuide guide(params, {-500, -288});
  const std::vector<Obstacle> obstacles{{5000, 6000, 1000}, {3000, 2000, 500}, {6500, 3000, 400}};
  const FormUpPlan& p = guide.plan(uavAt(435, 4823, 60.2, 159.4), eastAt(3000, 4000), obstacles);
  ASSERT_TRUE(p.active);
  EXPECT_GE(p.clearance_m, 0.0);
  EXPECT_LT(p.arrival_s, 80.0);  // never arrived within 60 s counts 60 s + the gap at 50 m/s
  EXPECT_GT(p.desired[params.horizon].heading_rad, degToRad(60.2));  // turning right, south
}

TEST_F(FormUpGuideTest, StaysOutOfANeighboursLane) {
  // Where the chosen manoeuvre is 10 s on without neighbours, put a neighbour's plan (held
  // there): the guide then takes another manoeuvre, clear of it by about traffic_m.
  const std::vector<Obstacle> obstacles{{-1500, 300, 500}};
  const StateVector x = uavAt(-4500, 300, 90, 150);
  FormUpGuide alone(params, slot);
  const FormUpPlan lone = alone.plan(x, eastAt(0, 0), obstacles);
  ASSERT_TRUE(lone.active);
  PositionTrajectory lane{};
  lane.fill(lone.aim);
  const GuideNeighbour neighbour{&lane, params.safety.lookahead_steps};
  FormUpGuide guide(params, slot);
  const FormUpPlan& p = guide.plan(x, eastAt(0, 0), obstacles, &neighbour, 1);
  ASSERT_TRUE(p.active);
  EXPECT_NE(p.manoeuvre, lone.manoeuvre);
  EXPECT_GT((p.aim - lone.aim).norm(), 150.0);
  EXPECT_GE(p.clearance_m, 0.0);
}

TEST_F(FormUpGuideTest, ControllerReportsTheSlotsErrorWhileTheGuideSteers) {
  // The guide shapes the cost only: the logged desired position and distance error stay the
  // slot's (what the summary judges formation by).
  SafeFormationController controller(1, slot, params);
  controller.reset(InputVector(150, 0));
  const StateVector x = uavAt(-3000, 500, 90, 150);
  std::vector<ReferencePoint> window;
  for (int s = 0; s <= params.horizon; ++s) {
    ReferencePoint r = eastAt(150 * params.dt_s * s, 0);
    window.push_back(r);
  }
  const std::vector<Obstacle> in_the_way{{-1500, 400, 300}};
  // Not in the first 2 s (start_after_s): the neighbours' first plans are not in yet.
  controller.update(0, x, window, in_the_way, nullptr, 0);
  EXPECT_NEAR(controller.lastProblem().desired[1].x_m, window[1].x_m, 1e-9);
  for (int k = 1; k < 4; ++k) controller.update(k, x, window, in_the_way, nullptr, 0);
  const ControlOutput& out = controller.update(4, x, window, in_the_way, nullptr, 0);
  EXPECT_NEAR(out.distance_error_m, std::hypot(3000.0, 500.0), 1e-9);
  EXPECT_NEAR(out.desired_position.x(), 0, 1e-9);
  EXPECT_GT(controller.lastProblem().desired[1].x_m, -3000 + 50);  // the guide's, near the UAV
  EXPECT_LT(controller.lastProblem().desired[1].x_m, -3000 + 150);
}
