// Neighbour plans: storage, the seeded delay model, alignment and extrapolation (3.8).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "skein/neighbour.hpp"

using namespace skein;

class NeighbourPlanTest : public ::testing::Test {
 protected:
  static constexpr int kN = 5;
  // A plan stamped k' of a UAV flying east at 75 m per step with a bend after s = 3.
  NeighbourPlan plan(std::int64_t stamp, int id = 2) const {
    NeighbourPlan p;
    p.id = id;
    p.step = stamp;
    p.horizon = kN;
    for (int s = 0; s <= kN; ++s) {
      const double t = static_cast<double>(stamp + s);
      p.positions[s] = Position(75.0 * t, s > 3 ? 10.0 * (s - 3) : 0.0);
    }
    p.distance_error_m = 12;
    return p;
  }
};

TEST_F(NeighbourPlanTest, AgeOneUsesThePlanWithoutExtrapolationButTheLastPoint) {
  const auto p = plan(9);
  const auto a = alignPlan(p, 10, kN);  // k = 10, k' = 9: points s = 1..5 of the plan, then one more
  for (int s = 0; s < kN; ++s) EXPECT_EQ(a[s], p.positions[s + 1]) << s;
  EXPECT_EQ(a[kN], 2.0 * p.positions[5] - p.positions[4]);
}

TEST_F(NeighbourPlanTest, AgesTwoAndThreeExtrapolateLinearly) {
  for (int age : {2, 3}) {
    const auto p = plan(10 - age);
    const auto a = alignPlan(p, 10, kN);
    const int kept = kN + 1 - age;  // k+s <= k'+N
    for (int s = 0; s < kept; ++s) EXPECT_EQ(a[s], p.positions[s + age]) << "age " << age;
    for (int s = kept; s <= kN; ++s)
      EXPECT_TRUE(a[s].isApprox(2.0 * a[s - 1] - a[s - 2])) << "age " << age << " s " << s;
    // The extrapolated line continues the plan's last segment.
    const Position last_step = p.positions[kN] - p.positions[kN - 1];
    EXPECT_TRUE((a[kN] - a[kN - 1]).isApprox(last_step));
  }
}

TEST_F(NeighbourPlanTest, StoreReturnsNewestAtOrBeforeAStamp) {
  NeighbourPlanStore store(4);
  for (std::int64_t k : {3, 1, 2, 5}) store.insert(plan(k));
  ASSERT_NE(store.newestAtOrBefore(2, 4), nullptr);
  EXPECT_EQ(store.newestAtOrBefore(2, 4)->step, 3);
  EXPECT_EQ(store.newestAtOrBefore(2, 100)->step, 5);
  EXPECT_EQ(store.newestAtOrBefore(2, 0), nullptr);
  EXPECT_EQ(store.newestAtOrBefore(7, 100), nullptr);
  store.insert(plan(6));  // depth 4: stamp 1 falls out
  EXPECT_EQ(store.newestAtOrBefore(2, 1), nullptr);
  EXPECT_EQ(store.senders(), std::vector<int>{2});
}

TEST_F(NeighbourPlanTest, DelayModelIsSeededAndWithinRange) {
  DelayModel a({0, 2, 0, 42}), b({0, 2, 0, 42}), c({0, 2, 0, 43});
  int counts[3] = {0, 0, 0};
  int differ = 0;
  for (int k = 0; k < 3000; ++k) {
    const int d = a.extraDelaySteps(1, 2, k);
    ASSERT_GE(d, 0);
    ASSERT_LE(d, 2);
    ++counts[d];
    EXPECT_EQ(d, b.extraDelaySteps(1, 2, k));
    differ += d != c.extraDelaySteps(1, 2, k);
  }
  for (int n : counts) EXPECT_NEAR(n, 1000, 150);  // uniform
  EXPECT_GT(differ, 1000);                          // another seed, another sequence
  DelayModel fixed({2, 2, 0, 1});
  for (int k = 0; k < 50; ++k) EXPECT_EQ(fixed.extraDelaySteps(3, 4, k), 2);
}

TEST_F(NeighbourPlanTest, DropModelLosesTheConfiguredShare) {
  DelayModel lossy({0, 2, 0.2, 7});
  int dropped = 0;
  for (int k = 0; k < 5000; ++k) dropped += lossy.dropped(1, 2, k);
  EXPECT_NEAR(dropped / 5000.0, 0.2, 0.02);
  DelayModel ideal({0, 0, 0, 7});
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(ideal.dropped(1, 2, k));
}

TEST_F(NeighbourPlanTest, CheckPlanRejectsNonFiniteAndOutOfRange) {
  EXPECT_EQ(checkPlan(plan(3), kN), "");
  auto bad = plan(3);
  bad.positions[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(checkPlan(bad, kN).find("positions[2]"), std::string::npos);
  bad = plan(3);
  bad.distance_error_m = -1;
  EXPECT_NE(checkPlan(bad, kN), "");
  bad = plan(3);
  bad.positions[0].y() = 1e12;
  EXPECT_NE(checkPlan(bad, kN), "");
  EXPECT_NE(checkPlan(plan(3), 7), "");  // wrong horizon
}
