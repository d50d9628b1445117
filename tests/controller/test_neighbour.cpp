// Neighbour plans: storage, the seeded delay model, alignment and extrapolation (3.8).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "skein/controller/neighbour.hpp"

using namespace skein;

class NeighbourPlanTest : public ::testing::Test {
 protected:
  static constexpr int kN = 5;
  // A plan stamped k' of a UAV flying east at 75 m per step with a bend after s = 3.
  NeighbourPlan plan(std::int64_t stamp, int id = 2) const {
    NeighbourPlan p;
    p.id = id;
    p.step = stamp;
    p.plan_length = kN;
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

// The store is a ring per sender; what it holds must be what a KEEP_LAST history ordered by
// stamp holds (the vector this store was before): the newest `depth` plans, a late older plan
// kept only while there is room, a re-sent stamp replacing its plan.
TEST_F(NeighbourPlanTest, StoreHoldsWhatAStampOrderedKeepLastHistoryHolds) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 400; ++trial) {
    const int depth = 1 + trial % 6;
    NeighbourPlanStore store(depth);
    std::vector<std::pair<std::int64_t, double>> model;  // (stamp, marker), ascending stamp
    std::int64_t newest = 0;
    for (int n = 0; n < 60; ++n) {
      // Mostly the next stamp; sometimes a late one, a re-send or a jump.
      const int r = static_cast<int>(rng() % 10);
      const std::int64_t k = r < 6 ? ++newest : r < 8 ? std::max<std::int64_t>(0, newest - static_cast<int>(rng() % 9))
                                             : r < 9 ? newest : (newest += 1 + static_cast<int>(rng() % 4));
      NeighbourPlan p = plan(k);
      p.distance_error_m = static_cast<double>(n);  // which insertion a held plan came from
      store.insert(p);
      auto it = std::lower_bound(model.begin(), model.end(), k,
                                 [](const auto& e, std::int64_t s) { return e.first < s; });
      if (it != model.end() && it->first == k) {
        it->second = p.distance_error_m;
      } else if (static_cast<int>(model.size()) < depth) {
        model.insert(it, {k, p.distance_error_m});
      } else if (it != model.begin()) {
        model.erase(model.begin());
        it = std::lower_bound(model.begin(), model.end(), k,
                              [](const auto& e, std::int64_t s) { return e.first < s; });
        model.insert(it, {k, p.distance_error_m});
      }
      for (std::int64_t q = 0; q <= newest + 1; ++q) {
        const NeighbourPlan* got = store.newestAtOrBefore(2, q);
        const auto want = std::upper_bound(model.begin(), model.end(), q,
                                           [](std::int64_t s, const auto& e) { return s < e.first; });
        if (want == model.begin()) {
          ASSERT_EQ(got, nullptr) << "trial " << trial << " insertion " << n << " query " << q;
        } else {
          ASSERT_NE(got, nullptr) << "trial " << trial << " insertion " << n << " query " << q;
          EXPECT_EQ(got->step, std::prev(want)->first);
          EXPECT_EQ(got->distance_error_m, std::prev(want)->second);
        }
      }
    }
  }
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
  EXPECT_NE(checkPlan(plan(3), 7), "");  // wrong plan length
}

// The interaction-range filter: mayInteract on a clear fixture.
class InteractionRangeTest : public ::testing::Test {
 protected:
  static constexpr int kN = 5;
  static constexpr double kRange = 400;      // 2 d_D
  static constexpr double kOwnReach = 500;   // N dt v_max = 5 * 0.5 s * 200 m/s
  // A neighbour flying east along y = 0 at 75 m per step (150 m/s), stamped `stamp`.
  static NeighbourPlan straight(std::int64_t stamp) {
    NeighbourPlan p;
    p.id = 2;
    p.step = stamp;
    p.plan_length = kN;
    for (int s = 0; s <= kN; ++s) p.positions[s] = Position(75.0 * static_cast<double>(stamp + s), 0);
    return p;
  }
};

TEST_F(InteractionRangeTest, MaxPlanStepIsTheLongestSegment) {
  EXPECT_DOUBLE_EQ(maxPlanStep(straight(3)), 75.0);
  NeighbourPlan bent = straight(3);
  bent.positions[4] += Position(0, 40);  // 75 east and 40 north, then back: 85 m
  EXPECT_DOUBLE_EQ(maxPlanStep(bent), 85.0);
}

TEST_F(InteractionRangeTest, ThresholdIsRangePlusBothReachesPlusOneMetre) {
  // k = 10, plan stamped 9 (age 1): the aligned points are the plan's points 1..5 and one
  // extrapolated, all within 5 * 75 = 375 m of the plan's point 1 at x = 750.
  const NeighbourPlan p = straight(9);
  const double threshold = kRange + kOwnReach + 375 + 1;
  const Position anchor = p.positions[1];
  EXPECT_TRUE(mayInteract(anchor + Position(0, threshold - 0.01), kOwnReach, p, 75, 10, kN, kRange));
  EXPECT_FALSE(mayInteract(anchor + Position(0, threshold + 0.01), kOwnReach, p, 75, 10, kN, kRange));
  EXPECT_FALSE(mayInteract(anchor + Position(-5000, 0), kOwnReach, p, 75, 10, kN, kRange));
  // Age 3: the anchor is point 3, the reach (3 + 5 - 3) * 75, the same.
  const NeighbourPlan old = straight(7);
  EXPECT_TRUE(mayInteract(old.positions[3] + Position(0, threshold - 0.01), kOwnReach, old, 75, 10, kN, kRange));
  EXPECT_FALSE(mayInteract(old.positions[3] + Position(0, threshold + 0.01), kOwnReach, old, 75, 10, kN, kRange));
  // Age 7, beyond the plan: anchored at its last point, reach (7 + 5 - 5) * 75 = 525 m.
  const NeighbourPlan stale = straight(3);
  const double far = kRange + kOwnReach + 525 + 1;
  EXPECT_TRUE(mayInteract(stale.positions[5] + Position(0, far - 0.01), kOwnReach, stale, 75, 10, kN, kRange));
  EXPECT_FALSE(mayInteract(stale.positions[5] + Position(0, far + 0.01), kOwnReach, stale, 75, 10, kN, kRange));
}

TEST_F(InteractionRangeTest, UnusualInputsAreKept) {
  const NeighbourPlan p = straight(9);
  EXPECT_TRUE(mayInteract(Position(1e6, 0), kOwnReach, p, 75, 8, kN, kRange));  // stamped after k
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(mayInteract(Position(nan, 0), kOwnReach, p, 75, 10, kN, kRange));
}

TEST_F(InteractionRangeTest, ExcludedNeighboursNeverComeWithinRangeOverTheHorizon) {
  // Random bent plans of every age 1..8 (so also extrapolated beyond the plan): whenever the
  // test excludes a neighbour, every aligned point is farther than range + own reach from the
  // UAV, i.e. no point the UAV can reach over the horizon is within range of the neighbour.
  std::uint64_t state = 12345;
  auto next = [&state]() {  // [0, 1), splitmix64
    state += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  int excluded = 0, kept = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    NeighbourPlan p;
    p.id = 3;
    p.plan_length = kN;
    p.step = 100;
    Position x(0, 0);
    for (int s = 0; s <= kN; ++s) {
      p.positions[s] = x;
      const double heading = next() * 6.283185307179586;
      x += (50 + 50 * next()) * Position(std::sin(heading), std::cos(heading));
    }
    const int age = 1 + static_cast<int>(next() * 8);
    const std::int64_t k = p.step + age;
    const Position own((next() - 0.5) * 6000, (next() - 0.5) * 6000);
    const bool may = mayInteract(own, kOwnReach, p, maxPlanStep(p), k, kN, kRange);
    (may ? kept : excluded) += 1;
    if (may) continue;
    const PositionTrajectory a = alignPlan(p, k, kN);
    for (int s = 0; s <= kN; ++s)
      ASSERT_GT((a[s] - own).norm(), kRange + kOwnReach) << "trial " << trial << " age " << age << " s " << s;
  }
  EXPECT_GT(excluded, 5000);  // the fixture exercises both outcomes
  EXPECT_GT(kept, 1000);
}

TEST_F(InteractionRangeTest, StoreKeepsEachPlansMaxStep) {
  NeighbourPlanStore store(4);
  NeighbourPlan bent = straight(3);
  bent.positions[4] += Position(0, 40);
  store.insert(straight(2));
  store.insert(bent);
  ASSERT_NE(store.newestStoredAtOrBefore(2, 10), nullptr);
  EXPECT_DOUBLE_EQ(store.newestStoredAtOrBefore(2, 10)->max_step_m, 85.0);
  EXPECT_DOUBLE_EQ(store.newestStoredAtOrBefore(2, 2)->max_step_m, 75.0);
  EXPECT_EQ(store.newestAtOrBefore(2, 10), &store.newestStoredAtOrBefore(2, 10)->plan);
}
