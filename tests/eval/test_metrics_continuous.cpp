// Safety figures in continuous time (issue 27): closest approach and clearance over the flown
// path between the 0.5 s samples of log.csv, against hand-computed encounters and against a
// finely re-integrated VehicleModel flight.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "skein/model/vehicle.hpp"
#include "support/metrics_fixture.hpp"

namespace skein::test {
namespace {

// Two UAVs and no obstacle; rows built by the tests, flying at 200 m/s (100 m a step) with
// their speed commanded (no longitudinal acceleration) and wings level.
class ContinuousMetricsTest : public MetricsTest {
 protected:
  void SetUp() override {
    MetricsTest::SetUp();
    scenario_.uavs.resize(2);
    scenario_.obstacles.clear();
  }

  StepRecord at(std::int64_t step, int id, double x, double y, double speed = 200) const {
    StepRecord r = row(step, id);
    r.state.x_m = x;
    r.state.y_m = y;
    r.state.speed_mps = speed;
    r.command << speed, 0;
    return r;
  }

  // UAV 1 east along `y` from x = -150 at 100 m a step, UAV 2 the same 5 km north, out of reach.
  std::vector<StepRecord> eastAlong(double y, int steps) const {
    std::vector<StepRecord> rs;
    for (int k = 0; k < steps; ++k) {
      rs.push_back(at(k, 1, -150.0 + 100.0 * k, y));
      rs.push_back(at(k, 2, -150.0 + 100.0 * k, y + 5000));
    }
    return rs;
  }

  // The bound D = A h^2 / 8 of a level, constant-speed segment: A = g tan(roll_max).
  double steadyDeviation() const {
    const double a = scenario_.controller.vehicle.gravity_mps2 *
                     std::tan(scenario_.controller.bounds.roll_max_rad);
    return a * scenario_.dt_s * scenario_.dt_s / 8.0;
  }
};

// Head on along y = 0, 100 m apart at steps 2 and 3 on either side of x = 0: they pass through
// each other at t = 1.25 s, between the samples.
TEST_F(ContinuousMetricsTest, HeadOnBetweenSamplesIsACollision) {
  std::vector<StepRecord> rs;
  for (int k = 0; k < 6; ++k) {
    rs.push_back(at(k, 1, -250.0 + 100.0 * k, 0));
    rs.push_back(at(k, 2, 250.0 - 100.0 * k, 0));
  }
  const auto s = summary(rs);
  EXPECT_DOUBLE_EQ(s["min_separation_sampled_m"].get<double>(), 100.0);
  EXPECT_EQ(s["collisions_sampled"].get<int>(), 0);
  EXPECT_NEAR(s["min_separation_m"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(s["min_separation_t_s"].get<double>(), 1.25, 1e-9);
  EXPECT_EQ(s["min_separation_pair"], nlohmann::json::array({1, 2}));
  EXPECT_EQ(s["collisions"].get<int>(), 1);  // step 2's segment only
}

// UAV 1 east along y = 0 (x = -100 + 100 k), UAV 2 north along x = 30 (y = -170 + 100 k). Over
// step 1's segment (tau in [0, 1]) d = p1 - p2 = (100 tau - 30, 70 - 100 tau): |d|^2 is least
// at tau = 0.5, d = (20, 20), 20 sqrt(2) = 28.28 m at t = 0.75 s; the samples see 76.16 m.
TEST_F(ContinuousMetricsTest, CrossingAtAnAngleMatchesTheHandComputedApproach) {
  std::vector<StepRecord> rs;
  for (int k = 0; k < 5; ++k) {
    rs.push_back(at(k, 1, -100.0 + 100.0 * k, 0));
    rs.push_back(at(k, 2, 30, -170.0 + 100.0 * k));
  }
  const auto s = summary(rs);
  EXPECT_NEAR(s["min_separation_sampled_m"].get<double>(), std::hypot(30.0, 70.0), 1e-9);
  EXPECT_EQ(s["collisions_sampled"].get<int>(), 0);
  const double exact_chords = 20.0 * std::sqrt(2.0);
  const double d = s["min_separation_m"].get<double>();
  EXPECT_NEAR(d, exact_chords - 2.0 * steadyDeviation(), 1e-9);
  EXPECT_LT(2.0 * steadyDeviation(), 0.4);  // Table 1's roll bound at Ts = 0.5 s: tight
  EXPECT_NEAR(s["min_separation_t_s"].get<double>(), 0.75, 1e-9);
  EXPECT_EQ(s["collisions"].get<int>(), 1);  // 28 m < 2 d_M = 40 m
}

// An obstacle of R 30 m at the origin; UAV 1 flies east along y = 10, the samples at x = -50
// and x = 50 (both 21 m outside), the chord between them 20 m inside. From step 2 on a map
// without the obstacle: the segment from step 1 is judged against the map of step 1.
TEST_F(ContinuousMetricsTest, AChordThroughAnObstacleIsAnIncursion) {
  scenario_.obstacles = {Obstacle{0, 0, 30}};
  const std::vector<StepRecord> rs = eastAlong(10, 4);
  auto s = summary(rs);
  EXPECT_EQ(s["obstacle_incursions_sampled"].get<int>(), 0);
  EXPECT_NEAR(s["min_obstacle_clearance_sampled_m"].get<double>(), std::hypot(50.0, 10.0) - 30, 1e-9);
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 1);
  EXPECT_NEAR(s["min_obstacle_clearance_m"].get<double>(), 10.0 - 30.0 - steadyDeviation(), 1e-9);

  info_.obstacle_updates = {{2, "empty.yaml", {}}};
  s = summary(rs);
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 1);  // the segment starts under the first map
  EXPECT_EQ(s["obstacle_maps"][0]["obstacle_incursions"].get<int>(), 1);
  EXPECT_EQ(s["obstacle_maps"][0]["obstacle_incursions_sampled"].get<int>(), 0);
  info_.obstacle_updates = {{1, "empty.yaml", {}}};
  s = summary(rs);
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 0);  // gone before the segment began
  // Step 0's segment, under the first map, ends 21 m outside.
  EXPECT_NEAR(s["min_obstacle_clearance_m"].get<double>(), std::hypot(50.0, 10.0) - 30 - steadyDeviation(),
              1e-9);
}

// UAV 1 east along y = 0 at 200 m/s (x = -150 + 200 t); an obstacle of R 20 m moves north
// across its path at 100 m/s, its centre at (30, -75 + 100 t). Over step 1's segment (t in
// [0.5, 1]) the chord relative to the centre is r = (-80, 25) + tau (100, -50): least at
// tau = 9250 / 12500 = 0.74 (t = 0.87 s), r = (-6, -12), |r| = sqrt(180) = 13.42 m, 6.6 m inside.
// The samples see it at t = 1 s, (50, 0) against (30, 25): 32.0 m from the centre, 12 m clear.
// Left where it was at t = 0, the same obstacle would be 45 m from the chord: never entered.
TEST_F(ContinuousMetricsTest, AMovingObstacleCrossingBetweenSamplesIsAnIncursion) {
  scenario_.obstacles = {Obstacle{30, -75, 20, 0, 100}};
  const std::vector<StepRecord> rs = eastAlong(0, 4);
  auto s = summary(rs);
  EXPECT_EQ(s["obstacle_incursions_sampled"].get<int>(), 0);
  EXPECT_NEAR(s["min_obstacle_clearance_sampled_m"].get<double>(), std::hypot(20.0, 25.0) - 20, 1e-9);
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 1);
  EXPECT_NEAR(s["min_obstacle_clearance_m"].get<double>(), std::sqrt(180.0) - 20 - steadyDeviation(), 1e-9);
  // The summary's map lists the velocity beside the centre at t = 0.
  const auto& listed = s["obstacle_maps"][0]["obstacles"][0];
  EXPECT_EQ(listed["x_m"].get<double>(), 30);
  EXPECT_EQ(listed["y_m"].get<double>(), -75);
  EXPECT_EQ(listed["vx_mps"].get<double>(), 0);
  EXPECT_EQ(listed["vy_mps"].get<double>(), 100);

  scenario_.obstacles = {Obstacle{30, -75, 20}};  // static: the same entry without velocity
  s = summary(rs);
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 0);
  EXPECT_NEAR(s["min_obstacle_clearance_m"].get<double>(), 75 - 20 - steadyDeviation(), 1e-9);
  EXPECT_EQ(s["obstacle_maps"][0]["obstacles"][0].size(), 3u);  // x_m, y_m, radius_m only
}

// Head on: the obstacle (R 10 m) comes west at 100 m/s along the UAV's line, the UAV east at
// 200 m/s; the relative motion closes 150 m a step: centre at (235 - 100 t, 0), UAV at
// (-150 + 200 t, 0): r = -385 + 300 t, zero at t = 1.2833 s, between the samples 1 and 1.5 s
// where |r| is 85 and 65 m.
TEST_F(ContinuousMetricsTest, AMovingObstacleHeadOnMeetsTheUavBetweenSamples) {
  scenario_.obstacles = {Obstacle{235, 0, 10, -100, 0}};
  const std::vector<StepRecord> rs = eastAlong(0, 4);
  const auto s = summary(rs);
  EXPECT_NEAR(s["min_obstacle_clearance_sampled_m"].get<double>(), 65 - 10, 1e-9);
  EXPECT_NEAR(s["min_obstacle_clearance_m"].get<double>(), 0 - 10 - steadyDeviation(), 1e-9);
  EXPECT_EQ(s["obstacle_incursions"].get<int>(), 1);
}

// UAV 1 turns at the roll bound (a circle of radius v^2 / (g tan 30 deg) = 3.97 km at 150 m/s),
// flown by VehicleModel; UAV 2 sits at the turn's centre, then (far away) an obstacle does. The continuous figures
// are lower bounds of the exact ones (from the flight re-integrated at 1000 points a step) and
// at most the stated bound below them: 2 D + D_2 for the pair, 2 D for the obstacle.
TEST_F(ContinuousMetricsTest, TurnAtTheRollBoundStaysWithinTheStatedBound) {
  const VehicleModel model(scenario_.controller.vehicle);
  const double roll = scenario_.controller.bounds.roll_max_rad, v = 150;
  const double radius = v * v / (scenario_.controller.vehicle.gravity_mps2 * std::tan(roll));
  const Position centre(radius, 0);  // heading north from the origin, turning right (east)
  VehicleState s0;
  s0.speed_mps = v;
  s0.roll_rad = roll;
  InputVector u;
  u << v, roll;
  std::vector<StepRecord> rs;
  double exact_min = std::numeric_limits<double>::infinity();
  StateVector x = s0.vector();
  const int steps = 20, fine = 1000;
  for (int k = 0; k < steps; ++k) {
    StepRecord r = row(k, 1);
    r.state = VehicleState::fromVector(x);
    r.command = u;
    rs.push_back(r);
    StepRecord c = row(k, 2);
    c.state.x_m = centre.x();
    c.state.y_m = centre.y();
    c.command << 150, 0;
    rs.push_back(c);
    StateVector f = x;
    for (int i = 0; i < fine && k + 1 < steps; ++i) {
      f = model.step(f, u, scenario_.dt_s / fine, 1);
      exact_min = std::min(exact_min, (Position(f[kX], f[kY]) - centre).norm());
    }
    x = model.step(x, u, scenario_.dt_s, scenario_.controller.solver.plant_substeps);
  }
  auto s = summary(rs);
  const double d = steadyDeviation();  // A = g tan(roll_max): the turn's own acceleration
  const double sep = s["min_separation_m"].get<double>();
  EXPECT_LE(sep, exact_min);
  EXPECT_GE(sep, exact_min - 3.0 * d);
  EXPECT_LE(s["min_separation_sampled_m"].get<double>(), exact_min + 1e-6);  // a circle: ~equal
  scenario_.obstacles = {Obstacle{centre.x(), centre.y(), 100}};
  for (auto& r : rs)
    if (r.id == 2) r.state.x_m = 1e6;
  s = summary(rs);
  const double clearance = s["min_obstacle_clearance_m"].get<double>();
  EXPECT_LE(clearance, exact_min - 100);
  EXPECT_GE(clearance, exact_min - 100 - 2.0 * d);
  // The chord's sagitta is the bound's worst case: the chords dip ~ D inside the arc.
  EXPECT_GT(exact_min - 100 - clearance, 1.5 * d);
}

// The summary's figures in continuous time never exceed the sampled ones.
TEST_F(ContinuousMetricsTest, ContinuousFiguresNeverExceedSampledOnes) {
  scenario_.obstacles = {Obstacle{0, 5000, 500}};
  const auto s = MetricsTest::summary(quietRun(10));
  EXPECT_LE(s["min_separation_m"].get<double>(), s["min_separation_sampled_m"].get<double>());
  EXPECT_LE(s["min_obstacle_clearance_m"].get<double>(),
            s["min_obstacle_clearance_sampled_m"].get<double>());
  EXPECT_GE(s["collisions"].get<int>(), s["collisions_sampled"].get<int>());
}

}  // namespace
}  // namespace skein::test
