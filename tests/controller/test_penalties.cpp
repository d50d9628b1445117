// Obstacle activation (3.3)-(3.4) and the priority rule (3.6).
#include <gtest/gtest.h>

#include <cmath>

#include "skein/controller/obstacle_penalty.hpp"
#include "skein/controller/priority.hpp"

using namespace skein;

class ObstacleActivationTest : public ::testing::Test {
 protected:
  ObstaclePenaltyParams params;  // l_D = 2 km, l_M = 100 m
  Obstacle obstacle{0, 0, 500};
};

TEST_F(ObstacleActivationTest, HeadingNorthTowardsObstacleIsActive) {
  // psi = 0: the paper's cot form is singular here; the cross-product form is not.
  const Position p(50, -1500);  // 1 km from the boundary, heading line passes 50 m from centre
  EXPECT_TRUE(obstaclePenaltyActive(p, 0.0, obstacle, params));
  EXPECT_NEAR(headingLineClearance(p, 0.0, obstacle), 50 - 500, 1e-9);
}

TEST_F(ObstacleActivationTest, HeadingSouthTowardsObstacleIsActive) {
  const Position p(-200, 1800);
  EXPECT_TRUE(obstaclePenaltyActive(p, degToRad(180), obstacle, params));
  EXPECT_NEAR(headingLineClearance(p, degToRad(180), obstacle), 200 - 500, 1e-9);
}

TEST_F(ObstacleActivationTest, ObstacleBehindIsInactive) {
  const Position p(0, 1000);  // north of it, flying north: it is behind
  EXPECT_TRUE(std::isinf(headingLineClearance(p, 0.0, obstacle)));
  EXPECT_FALSE(obstaclePenaltyActive(p, 0.0, obstacle, params));
}

TEST_F(ObstacleActivationTest, ObstacleAheadButClearIsInactive) {
  const Position p(700, -1500);  // heading line passes 700 m from centre: 200 m clear > l_M
  EXPECT_NEAR(headingLineClearance(p, 0.0, obstacle), 200, 1e-9);
  EXPECT_FALSE(obstaclePenaltyActive(p, 0.0, obstacle, params));
  const Position q(550, -1500);  // 50 m clear < l_M: active
  EXPECT_TRUE(obstaclePenaltyActive(q, 0.0, obstacle, params));
}

TEST_F(ObstacleActivationTest, FarObstacleIsInactive) {
  const Position p(0, -3000);  // 2.5 km from the boundary > l_D
  EXPECT_FALSE(obstaclePenaltyActive(p, 0.0, obstacle, params));
  EXPECT_NEAR(obstacleClearance(p, obstacle), 2500, 1e-9);
}

class PriorityTest : public ::testing::Test {};

TEST_F(PriorityTest, SmallerDistanceErrorRanksHigher) {
  EXPECT_TRUE(outranks({false, 10, 5}, {false, 20, 1}));
  EXPECT_FALSE(outranks({false, 20, 1}, {false, 10, 5}));
}

TEST_F(PriorityTest, TiesGoToTheLowerId) {
  EXPECT_TRUE(outranks({false, 10, 2}, {false, 10, 3}));
  EXPECT_FALSE(outranks({false, 10, 3}, {false, 10, 2}));
  EXPECT_FALSE(outranks({false, 10, 3}, {false, 10, 3}));  // never both ways
}

TEST_F(PriorityTest, ObstacleModeOutranksEverything) {
  EXPECT_TRUE(outranks({true, 900, 9}, {false, 1, 1}));
  EXPECT_FALSE(outranks({false, 1, 1}, {true, 900, 9}));
  // Both in obstacle mode: back to the distance error, then the id.
  EXPECT_TRUE(outranks({true, 5, 9}, {true, 50, 1}));
  EXPECT_TRUE(outranks({true, 5, 1}, {true, 5, 9}));
}

TEST_F(PriorityTest, ExactlyOneOfEveryPairOutranksTheOther) {
  const PriorityKey keys[] = {{false, 10, 1}, {false, 10, 2}, {true, 30, 3}, {false, 5, 4},
                              {true, 30, 0}};
  for (const auto& a : keys)
    for (const auto& b : keys)
      if (a.id != b.id) EXPECT_NE(outranks(a, b), outranks(b, a)) << a.id << " vs " << b.id;
}
