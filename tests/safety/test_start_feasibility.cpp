// Start feasibility: hand-computed cases of unavoidable and avoidable conflicts, the
// loader's warnings, and drawInitialStates never returning a start that fails the test.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "skein/scenario/scenario.hpp"
#include "skein/safety/start_feasibility.hpp"
#include "support/vehicle_states.hpp"

namespace skein {
namespace {

const std::string kScenarioDir = std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios";

using test::levelUav;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

const ControllerParams kTable1{};  // Table 1: 100..200 m/s, 30 deg, 20 m/s^2, 20 deg/s

TEST(StartFeasibility, DefaultHorizonIsAHalfTurnAtMaxSpeedPlusTheRollIn) {
  // pi * 200 / (9.81 tan 30 deg) = 110.94 s, + 30 / 20 s of ramp + 0.6 s of lag.
  EXPECT_NEAR(defaultEscapeHorizon(kTable1), 110.94 + 1.5 + 0.6, 0.01);
  const StartFeasibility test({}, kTable1);
  EXPECT_EQ(test.steps(), 227);  // whole periods of 0.5 s
  EXPECT_DOUBLE_EQ(test.separationM(), 41.0);  // 2 d_M + 1 m
}

TEST(StartFeasibility, TheFamilyIsFlownWithTheModelAndTheRateLimits) {
  const std::vector<EscapeManoeuvre>& family = escapeFamily();
  ASSERT_EQ(family.size(), 45u);  // 3 speeds x (level + 2 directions x 7 durations)
  EXPECT_EQ(family[0].turn, 0);
  EXPECT_EQ(family[0].speed, EscapeManoeuvre::Speed::kHold);
  const StartFeasibility test({}, kTable1);
  const EscapeSet e = test.escapes(levelUav(0, 0, 90, 150));  // east at 150 m/s
  // Level at the held speed: 75 m east per period.
  EXPECT_NEAR(e.at(0, 10).x(), 750, 1e-6);
  EXPECT_NEAR(e.at(0, 10).y(), 0, 1e-9);
  int right = -1;  // hard right throughout at the held speed
  for (std::size_t m = 0; m < family.size(); ++m)
    if (family[m].turn == 1 && family[m].speed == EscapeManoeuvre::Speed::kHold &&
        !std::isfinite(family[m].turn_s))
      right = static_cast<int>(m);
  ASSERT_GE(right, 0);
  // The roll command goes 10, 20, 30 deg (rate limit 10 deg a period) and the roll lags 0.6 s:
  // after one period the UAV has hardly turned (roll 5.6 deg at 0.5 s: under 0.2 m sideways).
  EXPECT_GT(e.at(right, 1).y(), -0.5);
  EXPECT_LT(e.at(right, 1).y(), 0);  // right of east is south
  // Settled, it flies a circle of radius v^2 / (g tan 30 deg) = 22500 / 5.664 = 3972 m.
  const Position a = e.at(right, 100), b = e.at(right, 130), c = e.at(right, 160);
  const double ab = (a - b).norm(), bc = (b - c).norm(), ca = (c - a).norm();
  const double cross = std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
  EXPECT_NEAR(ab * bc * ca / (2 * cross), 3972, 2);
}

// A UAV 300 m from a 1 km obstacle, heading straight at it at 170 m/s: it reaches the edge in
// 300 / 170 = 1.8 s flying straight. In 3 s the roll is at most 30 deg, so the heading turns by
// less than g tan 30 / 160 * 3 s = 0.11 rad and the UAV moves less than 30 m sideways, while it
// would have to move about 1 km sideways to miss the circle.
TEST(StartFeasibility, HeadingStraightAtAnObstacle300mAwayFails) {
  const std::vector<Obstacle> obstacles{{0, 1300, 1000}};
  const StartFeasibilityReport r =
      checkStartFeasibility({levelUav(0, 0, 0, 170)}, obstacles, kTable1);
  ASSERT_EQ(r.obstacle_conflicts.size(), 1u);
  EXPECT_FALSE(r.feasible());
  const ObstacleConflict& c = r.obstacle_conflicts[0];
  EXPECT_EQ(c.uav, 0);
  EXPECT_EQ(c.obstacles, std::vector<int>{0});
  EXPECT_GE(c.within_s, 299.0 / 170 - 0.01);  // no escape enters before the straight one
  EXPECT_LT(c.within_s, 2.5);
  const std::string msg = joined(describeConflicts(r, {3}, obstacles));
  EXPECT_TRUE(contains(msg, "UAV 3 and obstacles[0] (centre (0.0, 1300.0), radius 1000.0 m)")) << msg;
  EXPECT_TRUE(contains(msg, "every escape manoeuvre over 113.5 s enters it")) << msg;
}

TEST(StartFeasibility, TheSameUavHeadingAwayPasses) {
  const StartFeasibilityReport r =
      checkStartFeasibility({levelUav(0, 0, 180, 170)}, {{0, 1300, 1000}}, kTable1);
  EXPECT_TRUE(r.feasible());
}

// A UAV heading north at min speed 300 m from the edge of an obstacle of radius 3 km whose
// centre is due east (3300, 0): static, flying level north keeps it 300 m clear, so it passes.
// Crossing its path westwards at 100 m/s, the obstacle covers the UAV's track |y| < 3 km: flying
// north or south it is at most about 750 m from y = 0 by t = 5 s, when the edge there is at
// x = 3300 - 500 - sqrt(3000^2 - 750^2) < 0; turning west it gains speed westwards from 0 while
// the edge comes at 100 m/s (a quarter turn at 100 m/s, radius 1766 m, takes 28 s, by when the
// edge at y = 1766 m is at x = -1895 m, past it). Every escape is caught.
TEST(StartFeasibility, AStaticObstacleBesideTheTrackPasses) {
  const std::vector<Obstacle> obstacles{{3300, 0, 3000}};
  EXPECT_TRUE(checkStartFeasibility({levelUav(0, 0, 0, 100)}, obstacles, kTable1).feasible());
}

TEST(StartFeasibility, TheSameObstacleCrossingThePathAt100mpsCatchesEveryEscape) {
  const std::vector<Obstacle> obstacles{{3300, 0, 3000, -100, 0}};
  const StartFeasibilityReport r =
      checkStartFeasibility({levelUav(0, 0, 0, 100)}, obstacles, kTable1);
  ASSERT_EQ(r.obstacle_conflicts.size(), 1u);
  const ObstacleConflict& c = r.obstacle_conflicts[0];
  EXPECT_EQ(c.obstacles, std::vector<int>{0});
  // Not before the edge, 300 m away and closing at 100 m/s, could reach the UAV flying level.
  EXPECT_GE(c.within_s, 299.0 / 100 - 0.01);
  EXPECT_LT(c.within_s, r.horizon_s);
  const std::string msg = joined(describeConflicts(r, {5}, obstacles));
  EXPECT_TRUE(contains(msg, "UAV 5 and obstacles[0] (centre (3300.0, 0.0), radius 3000.0 m, "
                            "moving at (-100.0, 0.0) m/s): every escape manoeuvre")) << msg;
}

TEST(StartFeasibility, TheSameObstacleMovingAwayPasses) {
  const std::vector<Obstacle> obstacles{{3300, 0, 3000, 100, 0}};
  EXPECT_TRUE(checkStartFeasibility({levelUav(0, 0, 0, 100)}, obstacles, kTable1).feasible());
}

// Entry is judged along the chords relative to the moving centre: a 5 m obstacle 1025 m ahead
// coming head-on at 100 m/s closes at 200 m/s, 100 m a period, so the samples (25 m short at
// 5 s, 75 m past at 5.5 s) miss it and a chord against the centre where it stood at the chord's
// start would enter at 5.19 s; the relative chord enters at (1025 - 6) / 200 = 5.095 s.
TEST(StartFeasibility, AMovingObstacleIsCheckedAlongTheRelativeChords) {
  const StartFeasibility test({{0, 1025, 5, 0, -100}}, kTable1);
  const EscapeSet e = test.escapes(levelUav(0, 0, 0, 100));
  ASSERT_FALSE(e.clearOfObstacles(0));  // level at the held speed
  EXPECT_NEAR(e.entry_s[0], (1025.0 - 6) / 200, 1e-6);
}

// Head-on at 170 m/s each, 400 m apart: they close at 340 m/s and are within 41 m after
// (400 - 41) / 340 = 1.06 s flying straight; in that time neither can move a metre sideways.
TEST(StartFeasibility, TwoUavsHeadOn400mApartFail) {
  const StartFeasibilityReport r =
      checkStartFeasibility({levelUav(0, 0, 0, 170), levelUav(0, 400, 180, 170)}, {}, kTable1);
  ASSERT_EQ(r.pair_conflicts.size(), 1u);
  const PairConflict& c = r.pair_conflicts[0];
  EXPECT_EQ(c.a, 0);
  EXPECT_EQ(c.b, 1);
  EXPECT_FALSE(c.apart_only_through_obstacles);
  EXPECT_GE(c.within_s, 1.0);
  EXPECT_LT(c.within_s, 1.3);
  const std::string msg = joined(describeConflicts(r, {4, 7}, {}));
  EXPECT_TRUE(contains(msg, "UAV 4 and UAV 7: every combination of their escape manoeuvres over "
                            "113.5 s brings them closer than 41.0 m within 1.1 s")) << msg;
}

// Head-on 3 km apart: they meet after 8.8 s; each, turning away at the bound from t = 0, is past
// the 2 s roll-in for 6.8 s at about g tan 30 deg = 5.7 m/s^2 of lateral acceleration, i.e.
// about 1/2 5.7 6.8^2 = 130 m sideways: far more than the 20.5 m each needs.
TEST(StartFeasibility, TwoUavsHeadOn3kmApartPass) {
  EXPECT_TRUE(
      checkStartFeasibility({levelUav(0, 0, 0, 170), levelUav(0, 3000, 180, 170)}, {}, kTable1).feasible());
}

TEST(StartFeasibility, SideBySideParallel400mApartPass) {
  EXPECT_TRUE(
      checkStartFeasibility({levelUav(0, 0, 0, 170), levelUav(400, 0, 0, 170)}, {}, kTable1).feasible());
}

// Head-on 3 km apart (avoidable in the open, above), but in a corridor 20 m wide where they meet:
// two obstacles of radius 5 km whose edges are 10 m either side of the track at y = 1500 m.
// Flying level each is clear of both; any turn leaves the UAV at a heading offset that takes it
// more than 10 m sideways within the corridor, so only manoeuvres into the walls part them.
TEST(StartFeasibility, APairThatPartsOnlyThroughAnObstacleFails) {
  const std::vector<Obstacle> walls{{-5010, 1500, 5000}, {5010, 1500, 5000}};
  const StartFeasibilityReport r =
      checkStartFeasibility({levelUav(0, 0, 0, 170), levelUav(0, 3000, 180, 170)}, walls, kTable1);
  EXPECT_TRUE(r.obstacle_conflicts.empty());
  ASSERT_EQ(r.pair_conflicts.size(), 1u);
  EXPECT_TRUE(r.pair_conflicts[0].apart_only_through_obstacles);
  const std::string msg = joined(describeConflicts(r, {}, walls));
  EXPECT_TRUE(contains(msg, "UAV 1 and UAV 2")) << msg;
  EXPECT_TRUE(contains(msg, "only flying into an obstacle keeps them apart")) << msg;
}

TEST(StartFeasibility, TheCommittedPaperStartsPass) {
  for (const char* name : {"paper_arrow.yaml", "paper_sharp_turn.yaml"}) {
    SCOPED_TRACE(name);
    const Scenario sc = loadScenario(kScenarioDir + "/" + name);
    EXPECT_TRUE(sc.warnings.empty()) << joined(sc.warnings);
    std::vector<VehicleState> starts;
    for (const UavSpec& u : sc.uavs) starts.push_back(u.initial);
    EXPECT_TRUE(checkStartFeasibility(starts, sc.obstacles, sc.controller).feasible());
  }
}

const char* kHandWritten = R"(
name: hand_written
duration_s: 20
dt_s: 0.5
horizon: 5
reference: {x_m: 0, y_m: 0, heading_deg: 0, speed_mps: 150}
obstacles:
  - {x_m: 20000, y_m: 1300, radius_m: 1000}
uavs:
  - {id: 3, offset_m: [0, 0], initial: {x_m: 20000, y_m: 0, heading_deg: 0, speed_mps: 170, roll_deg: 0}}
  - {id: 7, offset_m: [500, 0], initial: {x_m: 0, y_m: 0, heading_deg: 0, speed_mps: 170, roll_deg: 0}}
  - {id: 9, offset_m: [-500, 0], initial: {x_m: 0, y_m: 400, heading_deg: 180, speed_mps: 170, roll_deg: 0}}
  - {id: 11, offset_m: [1000, 0], initial: {x_m: -5000, y_m: 0, heading_deg: 0, speed_mps: 170, roll_deg: 0}}
)";

TEST(StartFeasibility, TheLoaderWarnsNamingTheUavsOfAHandWrittenStart) {
  const Scenario sc = parseScenario(kHandWritten, "hand.yaml");
  ASSERT_EQ(sc.warnings.size(), 2u) << joined(sc.warnings);
  const std::string all = joined(sc.warnings);
  EXPECT_TRUE(contains(sc.warnings[0], "hand.yaml: initial states in unavoidable conflict: UAV 3 "
                                       "and obstacles[0]")) << all;
  EXPECT_TRUE(contains(sc.warnings[1], "UAV 7 and UAV 9")) << all;
  EXPECT_FALSE(contains(all, "UAV 11")) << all;
  // A warning, not an error: the scenario loads and flies as written.
  EXPECT_EQ(sc.uavs.size(), 4u);
}

// A box that invites unavoidable conflicts (any heading, 200 m/s, 400 m apart: a pair that close
// is in conflict when nearly head-on, as above): the rules before the test accept such
// candidates, drawInitialStates redraws them and never returns a start that fails the test.
TEST(StartFeasibility, DrawInitialStatesNeverReturnsAStartThatFailsTheTest) {
  const std::string text = std::string(kHandWritten).substr(0, std::string(kHandWritten).find("obstacles:")) +
                           R"(obstacles:
  - {x_m: 0, y_m: 3000, radius_m: 1000}
uavs:
  - {id: 1, offset_m: [0, 0], initial: {x_m: -9000, y_m: 0, heading_deg: 0, speed_mps: 150, roll_deg: 0}}
  - {id: 2, offset_m: [500, 0], initial: {x_m: -9000, y_m: 1000, heading_deg: 0, speed_mps: 150, roll_deg: 0}}
  - {id: 3, offset_m: [-500, 0], initial: {x_m: -9000, y_m: 2000, heading_deg: 0, speed_mps: 150, roll_deg: 0}}
  - {id: 4, offset_m: [1000, 0], initial: {x_m: -9000, y_m: 3000, heading_deg: 0, speed_mps: 150, roll_deg: 0}}
  - {id: 5, offset_m: [-1000, 0], initial: {x_m: -9000, y_m: 4000, heading_deg: 0, speed_mps: 150, roll_deg: 0}}
random_init: {behind_m: 1500, ahead_m: 0, half_width_m: 1000, heading_spread_deg: 180,
              speed_min_mps: 200, speed_max_mps: 200, min_obstacle_clearance_m: 200}
)";
  const Scenario sc = parseScenario(text, "crowded.yaml");
  const FeasibilityOptions draw = drawFeasibilityOptions();
  EXPECT_GE(draw.separation_margin_m, 10);
  int redrawn = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(seed);
    InitialStateDraw stats;
    const std::vector<VehicleState> states = drawInitialStates(sc, seed, &stats);
    redrawn += stats.rejected_infeasible;
    const StartFeasibilityReport r = checkStartFeasibility(states, sc.obstacles, sc.controller, draw);
    EXPECT_TRUE(r.feasible()) << joined(describeConflicts(r, {}, sc.obstacles));
    for (std::size_t i = 0; i < states.size(); ++i)
      for (std::size_t j = i + 1; j < states.size(); ++j)
        EXPECT_GE(std::hypot(states[i].x_m - states[j].x_m, states[i].y_m - states[j].y_m), 400);
  }
  EXPECT_GT(redrawn, 0) << "the box was meant to produce candidates in unavoidable conflict";
  // Still deterministic per seed.
  const auto a = drawInitialStates(sc, 3), b = drawInitialStates(sc, 3);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x_m, b[i].x_m);
    EXPECT_EQ(a[i].heading_rad, b[i].heading_rad);
  }
}

}  // namespace
}  // namespace skein
