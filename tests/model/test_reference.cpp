// The reference trajectory with its turn schedule, and the formation geometry (2.4).
#include <gtest/gtest.h>

#include <cmath>

#include "skein/model/reference.hpp"

using namespace skein;

class ReferenceTest : public ::testing::Test {
 protected:
  ReferenceDefinition def() const {
    ReferenceDefinition d;
    d.x_m = 3000;
    d.y_m = 4000;
    d.heading_rad = degToRad(90);
    d.speed_mps = 150;
    d.turns = {{100, 175, 0.02}};
    return d;
  }
};

TEST_F(ReferenceTest, FliesEastAtHeading90) {
  ReferenceTrajectory ref(def());
  const auto p = ref.at(100);
  EXPECT_NEAR(p.x_m, 3000 + 150 * 100, 1e-9);
  EXPECT_NEAR(p.y_m, 4000, 1e-9);
}

TEST_F(ReferenceTest, TurnSegmentIsAnExactArcAndMatchesIntegration) {
  ReferenceTrajectory ref(def());
  const auto p = ref.at(175);
  EXPECT_NEAR(p.heading_rad, wrapAngle(degToRad(90) + 0.02 * 75), 1e-12);
  // Integrate numerically with small Euler-midpoint steps and compare.
  double x = 3000, y = 4000, psi = degToRad(90);
  const double h = 1e-3;
  for (double t = 0; t < 175 - 1e-9; t += h) {
    const double w = ref.turnRateAt(t + 0.5 * h);
    const double pm = psi + 0.5 * h * w;
    x += h * 150 * std::sin(pm);
    y += h * 150 * std::cos(pm);
    psi += h * w;
  }
  EXPECT_NEAR(p.x_m, x, 1e-3);
  EXPECT_NEAR(p.y_m, y, 1e-3);
  EXPECT_GT(ref.turnRateAt(150), 0);
  EXPECT_EQ(ref.turnRateAt(50), 0);
  EXPECT_EQ(ref.turnRateAt(180), 0);
}

TEST_F(ReferenceTest, WindowCarriesTheRateOfEachPeriod) {
  ReferenceTrajectory ref(def());
  const auto w = ref.window(199, 5, 0.5);  // t = 99.5 .. 102
  ASSERT_EQ(w.size(), 6u);
  EXPECT_EQ(w[0].turn_rate_radps, 0.0);   // [99.5, 100)
  EXPECT_EQ(w[1].turn_rate_radps, 0.02);  // [100, 100.5)
  EXPECT_NEAR(w[3].x_m, ref.at(101).x_m, 1e-12);
}

// (2.4) on the four cardinal headings: y^dr is ahead, x^dr to the right.
struct CardinalCase {
  double heading_deg;
  double ahead_x, ahead_y;  // unit vector ahead
  double right_x, right_y;  // unit vector to the right
};

class FormationGeometryTest : public ::testing::TestWithParam<CardinalCase> {};

TEST_P(FormationGeometryTest, OffsetsLandAheadAndRight) {
  const auto c = GetParam();
  ReferencePoint ref{1000, 2000, degToRad(c.heading_deg), 150, 0};
  const Position ahead = slotPosition(ref, {0, 577});
  EXPECT_NEAR(ahead.x(), 1000 + 577 * c.ahead_x, 1e-9);
  EXPECT_NEAR(ahead.y(), 2000 + 577 * c.ahead_y, 1e-9);
  const Position right = slotPosition(ref, {250, 0});
  EXPECT_NEAR(right.x(), 1000 + 250 * c.right_x, 1e-9);
  EXPECT_NEAR(right.y(), 2000 + 250 * c.right_y, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Cardinal, FormationGeometryTest,
                         ::testing::Values(CardinalCase{0, 0, 1, 1, 0},       // north
                                           CardinalCase{90, 1, 0, 0, -1},     // east
                                           CardinalCase{180, 0, -1, -1, 0},   // south
                                           CardinalCase{270, -1, 0, 0, 1}));  // west

TEST(WrapAngleTest, WrapsToHalfOpenInterval) {
  EXPECT_NEAR(wrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(0.1 + 4 * kPi), 0.1, 1e-12);
}
