// Safe mode against moving obstacles: the fast and level escapes (LookaheadKind) flown as their
// manoeuvres, and the Jacobian of rows taken on them.
#include <gtest/gtest.h>

#include <algorithm>

#include "safety/safety_rows_fixture.hpp"

using namespace skein;

TEST_F(SafetyRowsTest, TheMovingObstacleEscapesAreTheirManoeuvres) {
  // The fast turns go to speed_max at the roll bound, level flight rolls out at either speed.
  LookaheadStates slow, fast, level_slow, level_fast;
  rows.predictEscape(pb.state, u, LookaheadKind::kEscapeLeft, 60, slow);
  rows.predictEscape(pb.state, u, LookaheadKind::kEscapeLeftFast, 60, fast);
  rows.predictEscape(pb.state, u, LookaheadKind::kEscapeLevelSlow, 60, level_slow);
  rows.predictEscape(pb.state, u, LookaheadKind::kEscapeLevelFast, 60, level_fast);
  const InputBounds& b = params.bounds;
  EXPECT_NEAR(slow[60][kSpeed], b.speed_min_mps, 0.5);
  EXPECT_NEAR(fast[60][kSpeed], b.speed_max_mps, 0.5);
  EXPECT_NEAR(fast[60][kRoll], -b.roll_max_rad, 1e-3);
  EXPECT_NEAR(level_slow[60][kSpeed], b.speed_min_mps, 0.5);
  EXPECT_NEAR(level_fast[60][kSpeed], b.speed_max_mps, 0.5);
  EXPECT_NEAR(level_fast[60][kRoll], 0, 1e-3);
  // Level: the heading stops turning once the roll is out.
  EXPECT_NEAR(level_fast[60][kHeading], level_fast[40][kHeading], 1e-4);
  // At the same roll the fast turn is the wider one: it has turned less after 30 s.
  EXPECT_GT(fast[60][kHeading], slow[60][kHeading] + 0.3);
}

TEST_F(SafetyRowsTest, JacobianOfTheMovingObstacleEscapesMatchesFiniteDifferences) {
  add({SafetyRow::kCircle, 3, LookaheadKind::kEscapeLeftFast, 900, 400, 200, 0});
  add({SafetyRow::kCircle, 20, LookaheadKind::kEscapeLeftFast, 2000, 900, 400, 0});
  add({SafetyRow::kCircle, 44, LookaheadKind::kEscapeRightFast, 5000, -1500, 400, 1});
  add({SafetyRow::kCircle, 80, LookaheadKind::kEscapeLevelSlow, 7000, 1500, 400, 2});
  add({SafetyRow::kCircle, 60, LookaheadKind::kEscapeLevelFast, 9000, 0, 400, 3});
  std::sort(sp.rows.begin(), sp.rows.begin() + sp.num_rows, [&](const SafetyRow& a, const SafetyRow& c) {
    auto key = [&](const SafetyRow& r) {
      return (r.s <= params.horizon ? 0 : 1 + static_cast<int>(r.tail)) * 1000 + r.s;
    };
    return key(a) < key(c);
  });
  expectJacobianMatchesFiniteDifferences();
}

