// Safe mode's escape side: which way a UAV turns away from a near obstacle, from the two turns'
// predicted clearances and plane violations and the side of the split. Hand-made cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "skein/safety/escape_side.hpp"

using namespace skein;

namespace {
constexpr int kLeft = 0, kRight = 1;

EscapeSideInputs turns(int previous, double clear_left, double clear_right, int goal,
                       double violation_left = 0, double violation_right = 0) {
  EscapeSideInputs in;
  in.previous = previous;
  in.clear_m[kLeft] = clear_left;
  in.clear_m[kRight] = clear_right;
  in.plane_violation_m[kLeft] = violation_left;
  in.plane_violation_m[kRight] = violation_right;
  in.goal = goal;
  return in;
}
}  // namespace

TEST(SplitSideTest, TheSideOfTheLineThroughTheObstacleAlongTheHeading) {
  // The formation flies north (heading 0); the obstacle's centre at (0, 2000).
  const Position obstacle(0, 2000);
  EXPECT_EQ(splitSideOf(Position(-100, 0), obstacle, 0.0), kLeft);
  EXPECT_EQ(splitSideOf(Position(100, 0), obstacle, 0.0), kRight);
  EXPECT_EQ(splitSideOf(Position(100, 5000), obstacle, 0.0), kRight);  // past it: the same side
  // Flying east (heading 90 deg): north of the line is left.
  EXPECT_EQ(splitSideOf(Position(-3000, 2100), obstacle, M_PI / 2), kLeft);
  EXPECT_EQ(splitSideOf(Position(-3000, 1900), obstacle, M_PI / 2), kRight);
}

TEST(EscapeSideTest, FirstChoiceIsTheSplitSideWhenBothClear) {
  EXPECT_EQ(chooseEscapeSide(turns(-1, 300, 200, kRight)), kRight);
  EXPECT_EQ(chooseEscapeSide(turns(-1, 200, 300, kLeft)), kLeft);
  // No goal side: the one that clears more.
  EXPECT_EQ(chooseEscapeSide(turns(-1, 200, 300, -1)), kRight);
}

TEST(EscapeSideTest, FirstChoiceAvoidsTurningIntoANeighbour) {
  EXPECT_EQ(chooseEscapeSide(turns(-1, 300, 300, -1, 0, 40)), kLeft);
  // But not across the line the obstacle splits the formation on: the neighbours on this side
  // escape this way too (large_obstacles seed 111: turning away from a plane into a neighbour
  // that escaped the other way).
  EXPECT_EQ(chooseEscapeSide(turns(-1, 300, 300, kRight, 0, 40)), kRight);
}

TEST(EscapeSideTest, ASideAwayFromTheSplitSideIsGivenUpOnceThatSideClears) {
  // Left was taken (the right turn did not clear); now the right turn clears by 120 m and
  // crosses no plane: the UAV passes the obstacle on its own side of the split.
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 120, kRight)), kRight);
}

TEST(EscapeSideTest, ASideAwayFromTheSplitSideIsKeptWhileThatSideIsTight) {
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 30, kRight)), kLeft);      // clears by < 50 m
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 120, kRight, 0, 25)), kLeft);  // crosses a plane
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 120, -1)), kLeft);          // no slot side
}

TEST(EscapeSideTest, TheSplitSideIsKeptWhileItClears) {
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 600, 0, kRight)), kRight);
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 600, -4, -1)), kRight);  // within the 5 m slack
}

TEST(EscapeSideTest, ASideThatNoLongerClearsIsChangedOnlyForClearlyBetter) {
  EXPECT_EQ(chooseEscapeSide(turns(kRight, -20, -40, -1)), kRight);  // 20 m better: stays
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 30, -40, -1)), kLeft);    // 70 m better: changes
}

TEST(EscapeSideTest, ASideCrossingPlanesGivesWayToOneThatCrossesClearlyLess) {
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 200, 200, -1, 0, 80)), kLeft);
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 200, 200, -1, 40, 80)), kRight);  // < 50 m less
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 200, 200, kRight, 0, 80)), kRight);  // the split side
}

namespace {
// Escapes e of chooseMovingEscape: 0/1 slow left/right, 2/3 fast left/right, 4/5 level slow/fast.
MovingEscapeInputs escapes(int previous, std::initializer_list<double> clear,
                           std::initializer_list<double> planes = {0, 0, 0, 0, 0, 0}) {
  MovingEscapeInputs in;
  in.previous = previous;
  std::copy(clear.begin(), clear.end(), in.clear_m);
  std::copy(planes.begin(), planes.end(), in.plane_violation_m);
  return in;
}
}  // namespace

TEST(MovingEscapeTest, TheEscapeThatClearsAChasingObstacle) {
  // Only the fast level flight outruns it.
  EXPECT_EQ(chooseMovingEscape(escapes(-1, {-300, -250, -40, -80, -500, 120})), 5);
  // None clears: the one that comes least close.
  EXPECT_EQ(chooseMovingEscape(escapes(-1, {-300, -250, -40, -80, -500, -60})), 2);
}

TEST(MovingEscapeTest, AnEscapeCrossingNoPlaneComesFirst) {
  EXPECT_EQ(chooseMovingEscape(escapes(-1, {400, 300, 0, 0, 0, 0}, {80, 0, 0, 0, 0, 0})), 1);
  // Both cross: the one that crosses clearly less.
  EXPECT_EQ(chooseMovingEscape(escapes(-1, {400, 300, -90, -90, -90, -90}, {80, 30, 0, 0, 0, 0})), 1);
}

TEST(MovingEscapeTest, TheEscapeTakenIsKeptUnlessAnotherClearsBy50MetresMore) {
  EXPECT_EQ(chooseMovingEscape(escapes(3, {100, 140, 0, 120, 0, 0})), 3);
  EXPECT_EQ(chooseMovingEscape(escapes(3, {100, 180, 0, 120, 0, 0})), 1);
  // One that no longer clears is given up for one that does.
  EXPECT_EQ(chooseMovingEscape(escapes(3, {-100, 20, 0, -20, 0, 0})), 1);
  // One that crosses a plane is given up for one that does not.
  EXPECT_EQ(chooseMovingEscape(escapes(3, {-100, 20, 0, 200, 0, 0}, {0, 0, 0, 40, 0, 0})), 1);
}

