// Safe mode's escape side: which way a UAV turns away from a near obstacle, from the two turns'
// predicted clearances and plane violations. Hand-made cases.
#include <gtest/gtest.h>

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

TEST(SlotSideTest, GoalLeftOrRightOfTheObstacle) {
  // Flying north (+y) at the origin, the obstacle 2 km ahead.
  const Position uav(0, 0), obstacle(0, 2000);
  EXPECT_EQ(slotSideOf(uav, obstacle, Position(-500, 3000)), kLeft);
  EXPECT_EQ(slotSideOf(uav, obstacle, Position(500, 3000)), kRight);
  EXPECT_EQ(slotSideOf(uav, obstacle, Position(500, -100)), -1);  // not beyond the obstacle
}

TEST(EscapeSideTest, FirstChoiceIsTheSlotsSideWhenBothClear) {
  EXPECT_EQ(chooseEscapeSide(turns(-1, 300, 200, kRight)), kRight);
  EXPECT_EQ(chooseEscapeSide(turns(-1, 200, 300, kLeft)), kLeft);
  // No goal side: the one that clears more.
  EXPECT_EQ(chooseEscapeSide(turns(-1, 200, 300, -1)), kRight);
}

TEST(EscapeSideTest, FirstChoiceAvoidsTurningIntoANeighbour) {
  EXPECT_EQ(chooseEscapeSide(turns(-1, 300, 300, kRight, 0, 40)), kLeft);
}

TEST(EscapeSideTest, ASideAwayFromTheSlotIsGivenUpOnceTheSlotsSideClears) {
  // Left was taken (a neighbour crossed on the right); now the right turn clears by 120 m and
  // crosses no plane: the UAV passes the obstacle on its slot's side.
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 120, kRight)), kRight);
}

TEST(EscapeSideTest, ASideAwayFromTheSlotIsKeptWhileTheSlotsSideIsTight) {
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 30, kRight)), kLeft);      // clears by < 50 m
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 120, kRight, 0, 25)), kLeft);  // crosses a plane
  EXPECT_EQ(chooseEscapeSide(turns(kLeft, 400, 120, -1)), kLeft);          // no slot side
}

TEST(EscapeSideTest, TheSlotsSideIsKeptWhileItClears) {
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 600, 0, kRight)), kRight);
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 600, -4, -1)), kRight);  // within the 5 m slack
}

TEST(EscapeSideTest, ASideThatNoLongerClearsIsChangedOnlyForClearlyBetter) {
  EXPECT_EQ(chooseEscapeSide(turns(kRight, -20, -40, -1)), kRight);  // 20 m better: stays
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 30, -40, -1)), kLeft);    // 70 m better: changes
}

TEST(EscapeSideTest, ASideCrossingPlanesGivesWayToOneThatCrossesClearlyLess) {
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 200, 200, kRight, 0, 80)), kLeft);
  EXPECT_EQ(chooseEscapeSide(turns(kRight, 200, 200, kRight, 40, 80)), kRight);  // < 50 m less
}
