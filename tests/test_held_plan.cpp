// A lost UAV's held slot (held_plan.hpp): its last plan, then the same turn at the same speed.
#include <gtest/gtest.h>

#include <cmath>

#include "skein/held_plan.hpp"

namespace {

using namespace skein;

// A plan made at step 10: L = 4 steps of 50 m (100 m/s at 0.5 s), turning left by `turn_rad`
// a step, starting northwards from the origin.
NeighbourPlan turningPlan(double turn_rad) {
  NeighbourPlan p;
  p.id = 3;
  p.step = 10;
  p.horizon = 4;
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

}  // namespace
