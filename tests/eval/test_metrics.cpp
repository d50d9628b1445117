// Run metrics: summary.json from hand-made step records (formation times, separations,
// obstacles, bounds, counts, percentiles).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "skein/controller/nmpc.hpp"
#include "support/metrics_fixture.hpp"

namespace skein::test {
namespace {

TEST_F(MetricsTest, SummaryHasEveryKey) {
  const auto s = summary(quietRun(10));
  for (const char* key :
       {"scenario", "mode", "clock", "qos_profile", "dt_s", "steps", "wall_s",
        "formation_tolerance_m", "min_separation_m", "min_separation_pair", "min_separation_t_s",
        "collisions", "min_obstacle_clearance_m", "obstacle_incursions", "bound_violations", "uavs",
        "uav_count", "obstacle_count", "source_file", "min_separation_sampled_m",
        "min_separation_sampled_pair", "min_separation_sampled_t_s", "collisions_sampled",
        "min_obstacle_clearance_sampled_m", "obstacle_incursions_sampled"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["scenario"], "metrics_test");
  EXPECT_EQ(s["mode"], "inprocess");
  EXPECT_EQ(s["clock"], "lockstep");
  EXPECT_TRUE(s["qos_profile"].is_null());
  EXPECT_DOUBLE_EQ(s["dt_s"].get<double>(), 0.5);
  EXPECT_EQ(s["steps"].get<int>(), 10);
  EXPECT_DOUBLE_EQ(s["wall_s"].get<double>(), 1.25);
  EXPECT_EQ(s["uav_count"].get<int>(), 3);
  EXPECT_EQ(s["obstacle_count"].get<int>(), 1);
  EXPECT_EQ(s["source_file"], "synthetic.yaml");
  ASSERT_EQ(s["uavs"].size(), 3u);
  for (const char* key : {"id", "formation_time_s", "final_distance_error_m",
                          "max_distance_error_after_formation_m", "max_abs_cmd_roll_deg",
                          "obstacle_active_steps", "avoidance_steps", "solver_failures",
                          "time_bound_hits", "iterations_p50", "solve_us", "plan_age_steps"})
    EXPECT_TRUE(s["uavs"][0].contains(key)) << key;
  for (const char* key : {"p50", "p99", "max"}) EXPECT_TRUE(s["uavs"][0]["solve_us"].contains(key));

  info_.qos_profile = "reliable_keep_last";
  EXPECT_EQ(summary(quietRun(2))["qos_profile"], "reliable_keep_last");
}

TEST_F(MetricsTest, UavsSortedByIdAndStepsCountDistinct) {
  auto rs = quietRun(20);
  std::mt19937 rng(7);
  std::shuffle(rs.begin(), rs.end(), rng);
  const auto s = summary(rs);
  EXPECT_EQ(s["steps"].get<int>(), 20);
  ASSERT_EQ(s["uavs"].size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s["uavs"][i]["id"].get<int>(), i + 1);
  EXPECT_EQ(s, summary(quietRun(20)));  // order of the records does not matter
}

TEST_F(MetricsTest, FormationTimeAtKnownConvergence) {
  // UAV 1 dips inside tolerance briefly at 10..15 s (too short), then converges at 30 s.
  const auto rs = run(200, [](int id, double t) {
    if (id != 1) return 100.0;
    if (t >= 10 && t <= 15) return 10.0;
    return t < 30 ? 500.0 - t : 10.0 + 0.01 * t;
  });
  const auto s = summary(rs);
  const auto& u1 = uav(s, 1);
  ASSERT_TRUE(u1["formation_time_s"].is_number());
  EXPECT_DOUBLE_EQ(u1["formation_time_s"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(u1["final_distance_error_m"].get<double>(), 10.0 + 0.01 * 99.5);
  EXPECT_DOUBLE_EQ(u1["max_distance_error_after_formation_m"].get<double>(), 10.0 + 0.01 * 99.5);
  EXPECT_TRUE(uav(s, 2)["formation_time_s"].is_null());
  EXPECT_TRUE(uav(s, 2)["max_distance_error_after_formation_m"].is_null());
}

TEST_F(MetricsTest, FormationTimeNullWhenNeverHeldForTwentySeconds) {
  // Inside tolerance for 19.5 s (39 rows), then one row outside, over and over.
  const auto rs = run(200, [](int, double t) {
    const int k = static_cast<int>(t * 2);
    return k % 40 == 39 ? 80.0 : 10.0;
  });
  const auto s = summary(rs);
  for (int id = 1; id <= 3; ++id) EXPECT_TRUE(uav(s, id)["formation_time_s"].is_null()) << id;
}

TEST_F(MetricsTest, FormationTimeNeedsTheWholeHoldInsideTheRun) {
  // The run ends at t = 99.5 s. UAV 1 converges at 85 s (window ends past the run): null.
  // UAV 2 converges at 79.5 s, whose window ends exactly at the last row: formed.
  const auto rs = run(200, [](int id, double t) {
    if (id == 1) return t < 85 ? 200.0 : 1.0;
    if (id == 2) return t < 79.5 ? 200.0 : 1.0;
    return 200.0;
  });
  const auto s = summary(rs);
  EXPECT_TRUE(uav(s, 1)["formation_time_s"].is_null());
  ASSERT_TRUE(uav(s, 2)["formation_time_s"].is_number());
  EXPECT_DOUBLE_EQ(uav(s, 2)["formation_time_s"].get<double>(), 79.5);
  EXPECT_DOUBLE_EQ(uav(s, 2)["max_distance_error_after_formation_m"].get<double>(), 1.0);
}

// The teleporting rows of these tests count at the samples (the *_sampled figures); between them
// the chords of the jumps would sweep across the others (test_metrics_continuous.cpp).
TEST_F(MetricsTest, CollisionsCountedPerStep) {
  auto rs = quietRun(10);
  auto place = [&rs](std::int64_t step, int id, double x, double y) {
    for (auto& r : rs)
      if (r.step == step && r.id == id) {
        r.state.x_m = x;
        r.state.y_m = y;
      }
  };
  place(3, 1, 3000, 225);  // 1-2 at 30 m
  place(3, 2, 3030, 225);
  place(4, 1, 3000, 300);  // 1-2 at 30 m and 2-3 at 10 m: still one step
  place(4, 2, 3030, 300);
  place(4, 3, 3030, 310);
  place(5, 1, 5000, 375);  // exactly 2 d_M = 40 m: not a collision
  place(5, 2, 5040, 375);
  const auto s = summary(rs);
  EXPECT_EQ(s["collisions_sampled"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(s["min_separation_sampled_m"].get<double>(), 10.0);
  EXPECT_EQ(s["min_separation_sampled_pair"], nlohmann::json::array({2, 3}));
  EXPECT_DOUBLE_EQ(s["min_separation_sampled_t_s"].get<double>(), 2.0);
}

TEST_F(MetricsTest, NoCollisionsWhenFarApart) {
  const auto s = summary(quietRun(10));
  EXPECT_EQ(s["collisions"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(s["min_separation_sampled_m"].get<double>(), 2000.0);
  // In continuous time, 2000 m less the two bounds D = g tan(30 deg) Ts^2 / 8 of parallel chords.
  const double d = 9.81 * std::tan(degToRad(30)) * 0.25 / 8;
  EXPECT_NEAR(s["min_separation_m"].get<double>(), 2000.0 - 2 * d, 1e-9);
}

TEST_F(MetricsTest, MinSeparationPairListsLowerIdFirst) {
  auto rs = quietRun(6);
  for (auto& r : rs) {
    if (r.step == 2 && r.id == 3) r.state.x_m = 2000 + 150;  // 150 m east of UAV 1
  }
  std::reverse(rs.begin(), rs.end());  // UAV 3's row comes before UAV 1's
  const auto s = summary(rs);
  EXPECT_DOUBLE_EQ(s["min_separation_sampled_m"].get<double>(), 150.0);
  EXPECT_EQ(s["min_separation_sampled_pair"], nlohmann::json::array({1, 3}));
  EXPECT_DOUBLE_EQ(s["min_separation_sampled_t_s"].get<double>(), 1.0);
}

TEST_F(MetricsTest, MinSeparationNullWithOneUav) {
  std::vector<StepRecord> rs = {row(0, 1), row(1, 1)};
  scenario_.uavs.resize(1);
  const auto s = summary(rs);
  EXPECT_TRUE(s["min_separation_m"].is_null());
  EXPECT_TRUE(s["min_separation_pair"].is_null());
  EXPECT_TRUE(s["min_separation_t_s"].is_null());
  EXPECT_EQ(s["collisions"].get<int>(), 0);
}

TEST_F(MetricsTest, ObstacleIncursionsAndMinClearance) {
  // Obstacle: centre (0, 5000), R 500.
  auto rs = quietRun(10);
  for (auto& r : rs) {
    if (r.id == 1 && r.step == 2) { r.state.x_m = 0; r.state.y_m = 5000 - 600; }  // +100 m
    if (r.id == 2 && r.step == 3) { r.state.x_m = 400; r.state.y_m = 5000; }       // -100 m
    if (r.id == 2 && r.step == 4) { r.state.x_m = 0; r.state.y_m = 5450; }         // -50 m
    if (r.id == 2 && r.step == 4) r.obstacle_active = true;
  }
  const auto s = summary(rs);
  EXPECT_EQ(s["obstacle_incursions_sampled"].get<int>(), 2);
  EXPECT_NEAR(s["min_obstacle_clearance_sampled_m"].get<double>(), -100.0, 1e-9);
  EXPECT_EQ(uav(s, 2)["obstacle_active_steps"].get<int>(), 1);
  EXPECT_EQ(uav(s, 1)["obstacle_active_steps"].get<int>(), 0);

  // Only the clear pass of UAV 1: no incursion, clearance +100 m.
  for (auto& r : rs)
    if (r.id == 2) r = row(r.step, 2);
  const auto s2 = summary(rs);
  EXPECT_EQ(s2["obstacle_incursions_sampled"].get<int>(), 0);
  EXPECT_NEAR(s2["min_obstacle_clearance_sampled_m"].get<double>(), 100.0, 1e-9);
}

TEST_F(MetricsTest, ObstacleClearanceNullWithoutObstacles) {
  scenario_.obstacles.clear();
  const auto s = summary(quietRun(4));
  EXPECT_TRUE(s["min_obstacle_clearance_m"].is_null());
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 0);
  EXPECT_EQ(s["obstacle_count"].get<int>(), 0);
}

TEST_F(MetricsTest, CompliantCommandsHaveNoBoundViolations) {
  // Ramps at exactly the rate limits (10 m/s and 10 deg per 0.5 s step) up to the box edges.
  std::vector<StepRecord> rs;
  for (int k = 0; k < 12; ++k) {
    StepRecord r = row(k, 1);
    r.command << std::min(150.0 + 10.0 * (k + 1), 200.0), degToRad(std::min(10.0 * (k + 1), 30.0));
    rs.push_back(r);
  }
  for (int k = 0; k < 12; ++k) {
    StepRecord r = row(k, 2);
    r.command << std::max(150.0 - 10.0 * (k + 1), 100.0), degToRad(std::max(-10.0 * (k + 1), -30.0));
    rs.push_back(r);
  }
  EXPECT_EQ(summary(rs)["bound_violations"].get<int>(), 0);
  EXPECT_NEAR(uav(summary(rs), 1)["max_abs_cmd_roll_deg"].get<double>(), 30.0, 1e-9);
}

TEST_F(MetricsTest, OutOfBoxSpeedIsABoundViolation) {
  std::vector<StepRecord> rs;
  const double speeds[] = {160, 170, 180, 190, 200, 205, 200, 200};  // 205 > 200 at a legal rate
  for (int k = 0; k < 8; ++k) {
    StepRecord r = row(k, 1);
    r.command << speeds[k], 0;
    rs.push_back(r);
  }
  EXPECT_EQ(summary(rs)["bound_violations"].get<int>(), 1);

  // Roll beyond 30 deg by a small, legal step.
  for (int k = 0; k < 8; ++k) rs[k].command << 150, degToRad(std::min(10.0 * (k + 1), 30.0));
  rs[5].command(kCmdRoll) = degToRad(31);
  EXPECT_EQ(summary(rs)["bound_violations"].get<int>(), 1);
}

TEST_F(MetricsTest, RateJumpIsABoundViolation) {
  std::vector<StepRecord> rs;
  for (int k = 0; k < 8; ++k) rs.push_back(row(k, 1));
  for (int k = 4; k < 8; ++k) rs[k].command(kCmdSpeed) = 165;  // +15 m/s in one 0.5 s step
  EXPECT_EQ(summary(rs)["bound_violations"].get<int>(), 1);

  for (auto& r : rs) r.command << 150, 0;
  rs[3].command(kCmdRoll) = degToRad(12);  // +12 deg then -12 deg: two jumps
  EXPECT_EQ(summary(rs)["bound_violations"].get<int>(), 2);
}

TEST_F(MetricsTest, FirstCommandIsComparedWithTheInitialState) {
  std::vector<StepRecord> rs = {row(0, 1), row(1, 1)};
  rs[0].command << 170, 0;  // initial speed 150: +20 m/s at once
  rs[1].command << 170, 0;
  EXPECT_EQ(summary(rs)["bound_violations"].get<int>(), 1);

  scenario_.uavs[0].initial.speed_mps = 165;
  EXPECT_EQ(summary(rs)["bound_violations"].get<int>(), 0);
}

TEST_F(MetricsTest, PlanAgeHistogram) {
  auto rs = quietRun(4);
  for (auto& r : rs) {
    if (r.id != 1) continue;
    if (r.step == 0) r.plan_ages_steps = {1, 2};
    if (r.step == 1) r.plan_ages_steps = {1};
    if (r.step == 2) r.plan_ages_steps = {3, 1};
    if (r.step == 3) r.plan_ages_steps = {};
  }
  const auto s = summary(rs);
  EXPECT_EQ(uav(s, 1)["plan_age_steps"], (nlohmann::json{{"1", 3}, {"2", 1}, {"3", 1}}));
  EXPECT_TRUE(uav(s, 2)["plan_age_steps"].is_object());
  EXPECT_TRUE(uav(s, 2)["plan_age_steps"].empty());
}

TEST_F(MetricsTest, AvoidanceAndFailureCounts) {
  auto rs = quietRun(6);
  for (auto& r : rs) {
    if (r.id == 3 && r.step >= 2) r.avoiding_ids = {1};
    if (r.id == 3 && r.step == 5) {
      r.fallback_used = true;
      r.solver_status = SolverStatus::kFailed;
    }
    // Stopped by the CPU time bound, its feasible point flown: counted apart, not a failure.
    if (r.id == 3 && (r.step == 1 || r.step == 3)) r.solver_status = SolverStatus::kMaxTime;
  }
  const auto s = summary(rs);
  EXPECT_EQ(uav(s, 3)["avoidance_steps"].get<int>(), 4);
  EXPECT_EQ(uav(s, 3)["solver_failures"].get<int>(), 1);
  EXPECT_EQ(uav(s, 3)["time_bound_hits"].get<int>(), 2);
  EXPECT_EQ(uav(s, 1)["time_bound_hits"].get<int>(), 0);
  EXPECT_EQ(uav(s, 1)["avoidance_steps"].get<int>(), 0);
  EXPECT_EQ(uav(s, 1)["solver_failures"].get<int>(), 0);
}

TEST_F(MetricsTest, NearestRankPercentiles) {
  std::vector<StepRecord> rs;
  const double us[] = {4, 1, 3, 2};
  const int its[] = {7, 1, 3, 5};
  for (int k = 0; k < 4; ++k) {
    StepRecord r = row(k, 1);
    r.solve_us = us[k];
    r.iterations = its[k];
    rs.push_back(r);
  }
  auto s = summary(rs);
  EXPECT_DOUBLE_EQ(uav(s, 1)["solve_us"]["p50"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(uav(s, 1)["solve_us"]["p99"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(uav(s, 1)["solve_us"]["max"].get<double>(), 4.0);
  EXPECT_EQ(uav(s, 1)["iterations_p50"].get<int>(), 3);

  rs.clear();
  for (int k = 0; k < 100; ++k) {
    StepRecord r = row(k, 1);
    r.solve_us = 100 - k;  // 100 .. 1
    r.iterations = k;
    rs.push_back(r);
  }
  s = summary(rs);
  EXPECT_DOUBLE_EQ(uav(s, 1)["solve_us"]["p50"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(uav(s, 1)["solve_us"]["p99"].get<double>(), 99.0);
  EXPECT_DOUBLE_EQ(uav(s, 1)["solve_us"]["max"].get<double>(), 100.0);
  EXPECT_EQ(uav(s, 1)["iterations_p50"].get<int>(), 49);
  // A UAV of the scenario with no rows: null statistics.
  EXPECT_TRUE(uav(s, 2)["solve_us"]["p50"].is_null());
  EXPECT_TRUE(uav(s, 2)["iterations_p50"].is_null());
  EXPECT_TRUE(uav(s, 2)["final_distance_error_m"].is_null());
}

}  // namespace
}  // namespace skein::test
