// A lost UAV's held slot (held_plan.hpp): its last plan, then the same turn at the same speed.
#include <gtest/gtest.h>

#include <cmath>

#include "skein/uav/held_plan.hpp"

namespace {

using namespace skein;

// A plan made at step 10: L = 4 steps of 50 m (100 m/s at 0.5 s), turning left by `turn_rad`
// a step, starting northwards from the origin.
NeighbourPlan turningPlan(double turn_rad) {
  NeighbourPlan p;
  p.id = 3;
  p.step = 10;
  p.plan_length = 4;
  double angle = M_PI / 2;
  Position at(0, 0);
  p.positions[0] = at;
  for (int s = 1; s <= 4; ++s) {
    at += 50 * Position(std::cos(angle), std::sin(angle));
    p.positions[s] = at;
    angle += turn_rad;
  }
  return p;
}

TEST(HeldPlan, WithinTheLastPlanItIsThatPlan) {
  const NeighbourPlan p = turningPlan(0.1);
  for (int s = 0; s <= 4; ++s) EXPECT_EQ(heldPosition(p, 10 + s), p.positions[s]);
  const NeighbourPlan h = heldPlan(p, 12);
  EXPECT_EQ(h.step, 12);
  EXPECT_EQ(h.id, 3);
  EXPECT_EQ(h.positions[0], p.positions[2]);
  EXPECT_EQ(h.positions[2], p.positions[4]);
}

TEST(HeldPlan, BeyondItTheLastTurnGoesOnAtTheSameSpeed) {
  const NeighbourPlan straight = turningPlan(0);
  EXPECT_NEAR(heldPosition(straight, 10 + 100).y(), 5000, 1e-9);
  EXPECT_NEAR(heldPosition(straight, 10 + 100).x(), 0, 1e-9);
  // A constant turn stays on its circle: every held point is the turn's radius from its centre.
  const double turn = 0.05;
  const NeighbourPlan p = turningPlan(turn);
  const double radius = 25 / std::sin(turn / 2);  // chord 50 m subtending `turn`
  // The centre: to the left of the last segment, at the radius from its end.
  const Position d = (p.positions[4] - p.positions[3]).normalized();
  const Position mid = (p.positions[3] + p.positions[4]) / 2;
  const Position centre = mid + Position(-d.y(), d.x()) * (radius * std::cos(turn / 2));
  for (int k : {15, 40, 200}) EXPECT_NEAR((heldPosition(p, k) - centre).norm(), radius, 1e-6) << k;
}

TEST(HeldPlan, TheHeldStateFliesTheHeldTrajectory) {
  const NeighbourPlan p = turningPlan(0);
  const VehicleState s = heldState(p, 30, 0.5, 9.81);
  EXPECT_NEAR(s.x_m, 0, 1e-9);
  EXPECT_NEAR(s.y_m, 1000, 1e-9);
  EXPECT_NEAR(s.heading_rad, 0, 1e-12);  // north
  EXPECT_NEAR(s.speed_mps, 100, 1e-9);
  EXPECT_NEAR(s.roll_rad, 0, 1e-12);
  // Turning left (counter-clockwise): a negative roll of a coordinated turn.
  const VehicleState t = heldState(turningPlan(0.05), 30, 0.5, 9.81);
  EXPECT_NEAR(t.roll_rad, std::atan(100 * (-0.05 / 0.5) / 9.81), 1e-6);
}

// A --spawn run resumed from log.csv: the plan is the row's state flown on under its command.
TEST(HeldPlan, APlanFromAStateFliesItsCommandFromItsPosition) {
  VehicleState s;
  s.x_m = 10;
  s.y_m = 20;
  s.heading_rad = 0;  // north
  s.speed_mps = 100;
  InputVector cmd;
  cmd << 100, 0;
  const VehicleModel model;
  const NeighbourPlan p = planFromState(4, 12, s, cmd, model, 0.5, 8, 5);
  EXPECT_EQ(p.id, 4);
  EXPECT_EQ(p.step, 12);
  EXPECT_EQ(p.plan_length, 5);
  EXPECT_TRUE(checkPlan(p, 5).empty()) << checkPlan(p, 5);
  EXPECT_EQ(p.positions[0], Position(10, 20));  // exactly the row's position
  for (int i = 1; i <= 5; ++i) {
    EXPECT_NEAR(p.positions[static_cast<std::size_t>(i)].x(), 10, 1e-9);
    EXPECT_NEAR(p.positions[static_cast<std::size_t>(i)].y(), 20 + 50.0 * i, 1e-6);
  }
  // The same steps as the plant: point 1 is model.step's position, bit for bit.
  const StateVector next = model.step(s.vector(), cmd, 0.5, 8);
  EXPECT_EQ(p.positions[1], Position(next[0], next[1]));
}

}  // namespace
