// The start manoeuvres (start_manoeuvre.hpp): when they are needed, that the assignment keeps
// every pair apart and hands over once the planes can be kept, and the plans of stamp -1 they give.
#include <gtest/gtest.h>

#include <cmath>

#include "skein/safety/start_manoeuvre.hpp"
#include "support/vehicle_states.hpp"

using namespace skein;

namespace {

using test::levelUav;

class StartManoeuvreTest : public ::testing::Test {
 protected:
  ControllerParams params;  // safe mode
  FeasibilityOptions options;
  StartFeasibility test{{}, params, options};
};

}  // namespace

TEST_F(StartManoeuvreTest, NotNeededWhenLevelFlightKeepsThePairsApart) {
  // Side by side, 400 m apart, both north: level flight keeps 400 m.
  const StartManoeuvres m =
      planStartManoeuvres({levelUav(0, 0, 0, 150), levelUav(400, 0, 0, 150)}, {}, params, options);
  EXPECT_FALSE(m.needed);
  EXPECT_FALSE(m.found);
  // The paths are level flight at the held speed: 150 m/s north.
  ASSERT_EQ(m.paths.size(), 2u);
  ASSERT_EQ(static_cast<int>(m.paths[1].size()), params.safety.lookahead_steps + 1);
  EXPECT_NEAR(m.paths[1][10].y(), 150 * 10 * params.dt_s, 1e-6);
  EXPECT_NEAR(m.paths[1][10].x(), 400, 1e-9);
}

TEST_F(StartManoeuvreTest, HeadOnPairIsPartedAndHandedOverOnceApart) {
  // Head on, 1 km apart, 300 m/s closing: level flight meets in 3.3 s.
  const std::vector<VehicleState> starts{levelUav(0, 0, 0, 150), levelUav(20, 1000, 180, 150)};
  const StartManoeuvres m = planStartManoeuvres(starts, {}, params, options);
  ASSERT_TRUE(m.needed);
  ASSERT_TRUE(m.found);
  EXPECT_GT(m.handover_step, 0);
  EXPECT_LE(m.handover_step, 2 * params.safety.lookahead_steps);
  // Wider than the test's 2 d_M + 1 m: a wider tier than the last is kept (120 m is not possible).
  EXPECT_GT(m.min_separation_m, test.separationM() + 10);
  // The two manoeuvres, flown by the test, stay apart over its horizon (continuously)...
  const EscapeSet a = test.escapes(starts[0]), b = test.escapes(starts[1]);
  EXPECT_TRUE(test.pairsApart(a, m.manoeuvre[0], b, m.manoeuvre[1]));
  // ...and from the handover the planes' separation apart over a published look-ahead.
  const int h = m.handover_step, L = params.safety.lookahead_steps;
  for (int s = std::max(0, h - 1); s <= h - 1 + L; ++s)
    EXPECT_GE((a.at(m.manoeuvre[0], s) - b.at(m.manoeuvre[1], s)).norm(), params.safety.separation_m)
        << "step " << s;
  // The paths are those manoeuvres.
  EXPECT_EQ(m.paths[0][7], a.at(m.manoeuvre[0], 7));
  EXPECT_EQ(m.paths[1][7], b.at(m.manoeuvre[1], 7));
}

TEST_F(StartManoeuvreTest, NotFoundWhenNoManoeuvrePartsThePair) {
  // Head on, 200 m apart: nothing parts them in 0.7 s.
  const StartManoeuvres m =
      planStartManoeuvres({levelUav(0, 0, 0, 150), levelUav(0, 200, 180, 150)}, {}, params, options);
  EXPECT_TRUE(m.needed);
  EXPECT_FALSE(m.found);
  // The paths are still each UAV's level flight: the planes of step 0 see the pair meet.
  ASSERT_EQ(m.paths.size(), 2u);
  const StartFeasibility test({}, params, options);
  EXPECT_EQ(m.paths[1][3], test.escapes(levelUav(0, 200, 180, 150)).at(0, 3));
  EXPECT_LT((m.paths[0][1] - m.paths[1][1]).norm(), 200.0);
}

TEST_F(StartManoeuvreTest, PaperModeNeverFliesThem) {
  params.avoidance = AvoidanceMode::kPaper;
  const StartManoeuvres m =
      planStartManoeuvres({levelUav(0, 0, 0, 150), levelUav(20, 1000, 180, 150)}, {}, params, options);
  EXPECT_FALSE(m.needed);
  EXPECT_TRUE(m.paths.empty());
}

TEST_F(StartManoeuvreTest, ThePlanesSeparationIsKeptWhereThereIsRoom) {
  // Head on, 2.5 km apart (8 s): level flight meets within the first look-ahead, but turns part
  // the pair by the planes' separation over the whole horizon.
  const StartManoeuvres m =
      planStartManoeuvres({levelUav(0, 0, 0, 150), levelUav(20, 2500, 180, 150)}, {}, params, options);
  ASSERT_TRUE(m.needed);
  ASSERT_TRUE(m.found);
  EXPECT_GE(m.min_separation_m, params.safety.separation_m);
}
