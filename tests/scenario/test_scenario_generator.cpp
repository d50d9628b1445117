// The scenario generator: generated scenarios load with the strict loader,
// keep the base's other keys, start safe, and are deterministic.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_generator.hpp"
#include "skein/eval/simulation.hpp"
#include "support/generator_fixture.hpp"

using namespace skein;
using skein::test::basePath;
using skein::test::gen;
using skein::test::readFile;

namespace {
// How far the slots reach behind, ahead of and to the side of the reference point.
struct Footprint {
  double rear = -1e300, front = -1e300, side = 0;
};
Footprint footprint(const Scenario& sc) {
  Footprint f;
  for (const UavSpec& u : sc.uavs) {
    f.rear = std::max(f.rear, -u.offset.forward_m);
    f.front = std::max(f.front, u.offset.forward_m);
    f.side = std::max(f.side, std::abs(u.offset.right_m));
  }
  return f;
}
// Distances from each UAV's start to its slot at t = 0.
std::vector<double> startToSlot(const Scenario& sc) {
  const ReferencePoint r0 = ReferenceTrajectory(sc.reference).at(0.0);
  std::vector<double> d;
  for (const UavSpec& u : sc.uavs)
    d.push_back((Position(u.initial.x_m, u.initial.y_m) - slotPosition(r0, u.offset)).norm());
  return d;
}

// g written to a file and read back through the file loader, as skein-sim and skein-ground read it.
void loadWritten(const GeneratedScenario& g, int n, FormationLayout layout, Scenario& sc) {
  const std::string path = ::testing::TempDir() + "gen_" + std::to_string(::getpid()) + "_" +
                           toString(layout) + std::to_string(n) + ".yaml";
  {
    std::ofstream out(path, std::ios::binary);
    out << g.yaml;
  }
  ASSERT_NO_THROW(sc = loadScenario(path)) << g.yaml;
  std::remove(path.c_str());
}

// The base's other keys, kept; its obstacles' radii too (the default --obstacles shift).
void expectTheBasesKeys(const Scenario& sc, const Scenario& base, const GeneratedScenario& g) {
  EXPECT_EQ(sc.duration_s, base.duration_s);
  EXPECT_EQ(sc.dt_s, base.dt_s);
  EXPECT_EQ(sc.controller.horizon, base.controller.horizon);
  EXPECT_EQ(sc.seed, base.seed);
  EXPECT_EQ(sc.reference.x_m, base.reference.x_m);
  EXPECT_EQ(sc.reference.heading_rad, base.reference.heading_rad);
  ASSERT_EQ(sc.reference.turns.size(), base.reference.turns.size());
  EXPECT_EQ(sc.reference.turns[0].rate_radps, base.reference.turns[0].rate_radps);
  EXPECT_EQ(sc.delay.max_steps, base.delay.max_steps);
  EXPECT_EQ(sc.delay.seed, base.delay.seed);
  EXPECT_EQ(sc.controller.weights.q_heading, base.controller.weights.q_heading);
  EXPECT_EQ(sc.controller.weights.q_position, base.controller.weights.q_position);
  EXPECT_EQ(sc.controller.inter_uav.weight_per_m, base.controller.inter_uav.weight_per_m);
  EXPECT_EQ(sc.controller.obstacle.weight_per_m, base.controller.obstacle.weight_per_m);
  EXPECT_EQ(sc.controller.solver.max_time_s, base.controller.solver.max_time_s);
  EXPECT_EQ(sc.formation_tolerance_m, base.formation_tolerance_m);
  ASSERT_EQ(sc.obstacles.size(), base.obstacles.size());
  EXPECT_EQ(g.obstacle_scale, 1.0);
  EXPECT_GE(g.obstacle_shift_left_m, 0.0);
  EXPECT_GE(g.obstacle_shift_right_m, 0.0);
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i)
    EXPECT_EQ(sc.obstacles[i].radius_m, base.obstacles[i].radius_m);
}

// Slots: at least the spacing apart (so formed UAVs are outside each other's 2 d_D zone).
void expectSafeSlotsAndStarts(const Scenario& sc, const GeneratedScenario& g, int n) {
  const double d_d = sc.controller.inter_uav.protection_radius_m;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double d = std::hypot(sc.uavs[i].offset.right_m - sc.uavs[j].offset.right_m,
                                  sc.uavs[i].offset.forward_m - sc.uavs[j].offset.forward_m);
      EXPECT_GE(d, g.spacing_m - 0.2) << i + 1 << "-" << j + 1;
      EXPECT_GT(d, 2 * d_d);
    }
  // Starts: 2 d_D apart (to the 0.1 m rounding), clear of every obstacle, speeds within bounds.
  for (int i = 0; i < n; ++i) {
    const VehicleState& a = sc.uavs[i].initial;
    for (int j = i + 1; j < n; ++j) {
      const VehicleState& b = sc.uavs[j].initial;
      EXPECT_GE(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m), 2 * d_d - 0.2) << i + 1 << "-" << j + 1;
    }
    for (const Obstacle& o : sc.obstacles)
      EXPECT_GE(obstacleClearance(Position(a.x_m, a.y_m), o),
                sc.random_init.min_obstacle_clearance_m - 0.2);
    EXPECT_GE(a.speed_mps, sc.controller.bounds.speed_min_mps);
    EXPECT_LE(a.speed_mps, sc.controller.bounds.speed_max_mps);
  }
}
}  // namespace

class ScenarioGeneratorTest : public ::testing::TestWithParam<std::tuple<int, FormationLayout>> {};

TEST_P(ScenarioGeneratorTest, LoadsStrictlyKeepsTheBaseAndStartsSafe) {
  const auto [n, layout] = GetParam();
  const Scenario base = loadScenario(basePath());
  const GeneratedScenario g = gen(n, layout, 3);
  Scenario sc;
  ASSERT_NO_FATAL_FAILURE(loadWritten(g, n, layout, sc));

  ASSERT_EQ(static_cast<int>(sc.uavs.size()), n);
  for (int i = 0; i < n; ++i) EXPECT_EQ(sc.uavs[i].id, i + 1);
  ASSERT_NO_FATAL_FAILURE(expectTheBasesKeys(sc, base, g));
  expectSafeSlotsAndStarts(sc, g, n);
  // The start box is the formation's footprint with the base's margins around it.
  const Footprint fb = footprint(base), fs = footprint(sc);
  EXPECT_NEAR(sc.random_init.behind_m, fs.rear + (base.random_init.behind_m - fb.rear), 0.51);
  EXPECT_NEAR(sc.random_init.ahead_m, fs.front + (base.random_init.ahead_m - fb.front), 0.51);
  EXPECT_NEAR(sc.random_init.half_width_m,
              fs.side + (base.random_init.half_width_m - fb.side), 0.51);
  EXPECT_NEAR(g.box_margin_behind_m, base.random_init.behind_m - fb.rear, 1e-9);
  // The file as written passes the loader's start-feasibility test.
  EXPECT_TRUE(sc.warnings.empty()) << sc.warnings.front();
}

INSTANTIATE_TEST_SUITE_P(
    Sizes, ScenarioGeneratorTest,
    ::testing::Combine(::testing::Values(1, 5, 10, 20, 50, 64),
                       ::testing::Values(FormationLayout::kV, FormationLayout::kGrid)),
    [](const auto& info) {
      return std::string(toString(std::get<1>(info.param))) + "_" +
             std::to_string(std::get<0>(info.param));
    });

TEST(ScenarioGenerator, FiveInAVIsThePapersArrowWithThePapersObstacles) {
  const Scenario base = loadScenario(basePath());
  const GeneratedScenario g = gen(5, FormationLayout::kV);
  ASSERT_EQ(g.scenario.uavs.size(), 5u);
  EXPECT_DOUBLE_EQ(g.spacing_m, 500.0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(g.scenario.uavs[i].offset.right_m, base.uavs[i].offset.right_m, 1.0) << i;
    EXPECT_NEAR(g.scenario.uavs[i].offset.forward_m, base.uavs[i].offset.forward_m, 1.0) << i;
  }
  EXPECT_EQ(g.obstacle_scale, 1.0);
  for (std::size_t i = 0; i < base.obstacles.size(); ++i) {
    EXPECT_EQ(g.scenario.obstacles[i].x_m, base.obstacles[i].x_m);
    EXPECT_EQ(g.scenario.obstacles[i].y_m, base.obstacles[i].y_m);
    EXPECT_EQ(g.scenario.obstacles[i].radius_m, base.obstacles[i].radius_m);
  }
}

TEST(ScenarioGenerator, ObstaclesMoveOutFromTheReferencePathByTheHalfWidthGrowth) {
  // paper_arrow flies east along y = 4000 from x = 3000; O1 is on the left (north), O2 and O3
  // on the right. Along-track positions and radii are kept; the side distance grows by the
  // half-width's growth (N = 50 wedge: 10 rows, the last one's ends at +-2250 m; the base's
  // half-width is 500 m).
  const Scenario base = loadScenario(basePath());
  const GeneratedScenario g = gen(50, FormationLayout::kV);
  EXPECT_NEAR(g.obstacle_shift_left_m, 1750, 0.2);
  EXPECT_NEAR(g.obstacle_shift_right_m, 1750, 0.2);
  for (std::size_t i = 0; i < base.obstacles.size(); ++i) {
    const double side = base.obstacles[i].y_m > 4000 ? 1 : -1;  // north = left
    EXPECT_NEAR(g.scenario.obstacles[i].x_m, base.obstacles[i].x_m, 0.06) << i;
    EXPECT_NEAR(g.scenario.obstacles[i].y_m, base.obstacles[i].y_m + side * 1750, 0.06) << i;
    EXPECT_EQ(g.scenario.obstacles[i].radius_m, base.obstacles[i].radius_m) << i;
  }
}

TEST(ScenarioGenerator, ObstaclesScaleAboutTheReferencePathOnRequest) {
  const Scenario base = loadScenario(basePath());
  const GeneratedScenario g = gen(50, FormationLayout::kV, 1, ObstacleScaling::kScale);
  const double s = g.obstacle_scale;
  EXPECT_GT(s, 3.0);
  for (std::size_t i = 0; i < base.obstacles.size(); ++i) {
    EXPECT_NEAR(g.scenario.obstacles[i].x_m, base.obstacles[i].x_m, 0.06) << i;
    EXPECT_NEAR(g.scenario.obstacles[i].y_m - 4000, s * (base.obstacles[i].y_m - 4000), 0.06) << i;
    EXPECT_NEAR(g.scenario.obstacles[i].radius_m, s * base.obstacles[i].radius_m, 0.06) << i;
  }
}

// The start box grows with the formation's footprint, not with sqrt(N): the distance from a
// start to its slot stays about the base's (before: N = 50's UAVs started up to 10 km from their
// slots, mean 5.8 km; N = 5: mean 1.9 km, at most 3.5 km).
TEST(ScenarioGenerator, StartToSlotDistancesStayTheBasesAsNGrows) {
  for (FormationLayout layout : {FormationLayout::kV, FormationLayout::kGrid}) {
    double base_mean = 0, mean = 0, worst = 0;
    int base_count = 0, count = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      for (double d : startToSlot(gen(5, layout, seed).scenario)) {
        base_mean += d;
        ++base_count;
      }
      for (double d : startToSlot(gen(50, layout, seed).scenario)) {
        mean += d;
        ++count;
        worst = std::max(worst, d);
      }
    }
    base_mean /= base_count;
    mean /= count;
    SCOPED_TRACE(toString(layout));
    EXPECT_LT(mean, 1.3 * base_mean) << "N = 5: " << base_mean << " m, N = 50: " << mean << " m";
    EXPECT_LT(worst, 5000);
  }
}

// Up to 64 UAVs, both layouts, seeds 1..20: the draw succeeds in the box, and the start it
// returns passes the start-feasibility test (with the draw's margins).
TEST(ScenarioGenerator, TheDrawSucceedsUpTo64UavsAndIsFeasible) {
  for (FormationLayout layout : {FormationLayout::kV, FormationLayout::kGrid}) {
    const Scenario sc = gen(64, layout, 1).scenario;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      SCOPED_TRACE(std::string(toString(layout)) + " seed " + std::to_string(seed));
      std::vector<VehicleState> states;
      ASSERT_NO_THROW(states = drawInitialStates(sc, seed));
      ASSERT_EQ(states.size(), 64u);
      const StartFeasibilityReport r =
          checkStartFeasibility(states, sc.obstacles, sc.controller, drawFeasibilityOptions());
      EXPECT_TRUE(r.feasible()) << describeConflicts(r, {}, sc.obstacles).front();
    }
  }
}

TEST(ScenarioGenerator, SlotLayouts) {
  // V: rows of r + 1, filled from the ends; the reference point at the wedge's centroid.
  const auto v = formationSlots(6, FormationLayout::kV, 500);
  ASSERT_EQ(v.size(), 6u);
  EXPECT_EQ(v[0].right_m, 0);
  EXPECT_LT(v[1].right_m, 0);
  EXPECT_GT(v[2].right_m, 0);
  EXPECT_EQ(v[5].right_m, 0);  // the middle of row 2 comes last
  double mean_fwd = 0;
  for (const auto& o : v) mean_fwd += o.forward_m / 6;
  EXPECT_NEAR(mean_fwd, 0, 0.2);
  // grid: 3 x 3 for 9, centred.
  const auto g = formationSlots(9, FormationLayout::kGrid, 500);
  ASSERT_EQ(g.size(), 9u);
  EXPECT_EQ(g[0].right_m, -500);
  EXPECT_EQ(g[0].forward_m, 500);
  EXPECT_EQ(g[4].right_m, 0);
  EXPECT_EQ(g[4].forward_m, 0);
  EXPECT_EQ(g[8].forward_m, -500);
}

TEST(ScenarioGenerator, SeededAndDeterministic) {
  EXPECT_EQ(gen(20, FormationLayout::kGrid, 7).yaml, gen(20, FormationLayout::kGrid, 7).yaml);
  EXPECT_NE(gen(20, FormationLayout::kGrid, 7).yaml, gen(20, FormationLayout::kGrid, 8).yaml);
}

TEST(ScenarioGenerator, BadOptionsAreNamed) {
  GeneratorOptions o;
  const std::string text = readFile(basePath());
  auto message = [&](const GeneratorOptions& opt) {
    try {
      generateScenario(text, basePath(), opt);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  o.uavs = 0;
  EXPECT_NE(message(o).find("--uavs"), std::string::npos) << message(o);
  o.uavs = 129;
  EXPECT_NE(message(o).find("1 to 128"), std::string::npos) << message(o);
  o.uavs = 10;
  o.spacing_m = 350;  // below 2 d_D = 400 m
  EXPECT_NE(message(o).find("--spacing-m"), std::string::npos) << message(o);
  EXPECT_THROW(parseFormationLayout("arrow"), std::invalid_argument);
  EXPECT_THROW(parseObstacleScaling("grow"), std::invalid_argument);
  EXPECT_THROW(generateScenario("name: [", "bad.yaml", GeneratorOptions{}), ScenarioError);
}
