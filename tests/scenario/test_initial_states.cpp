// The seeded draw of random initial states (drawInitialStates): valid, deterministic, the same on
// every platform, and an error when the box cannot hold the UAVs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "support/expect_contains.hpp"
#include "support/scenario_fixture.hpp"

namespace skein::test {
namespace {

using InitialStateDraw = ScenarioTest;

void expectValidDraw(const Scenario& s, const std::vector<VehicleState>& states) {
  ASSERT_EQ(states.size(), s.uavs.size());
  const RandomInitParams& ri = s.random_init;
  const double sep = 2 * s.controller.inter_uav.protection_radius_m;
  const double psi = s.reference.heading_rad;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const VehicleState& a = states[i];
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_GE(std::hypot(a.x_m - states[j].x_m, a.y_m - states[j].y_m), sep) << i << "," << j;
    }
    for (const Obstacle& o : s.obstacles) {
      EXPECT_GE(std::hypot(a.x_m - o.x_m, a.y_m - o.y_m) - o.radius_m,
                ri.min_obstacle_clearance_m);
    }
    // Inside the box, in the reference frame (forward f = (sin, cos), right r = (cos, -sin)).
    const double dx = a.x_m - s.reference.x_m, dy = a.y_m - s.reference.y_m;
    const double along = dx * std::sin(psi) + dy * std::cos(psi);
    const double across = dx * std::cos(psi) - dy * std::sin(psi);
    EXPECT_GE(along, -ri.behind_m - 1e-6);
    EXPECT_LE(along, ri.ahead_m + 1e-6);
    EXPECT_LE(std::abs(across), ri.half_width_m + 1e-6);
    EXPECT_LE(std::abs(a.heading_rad - psi), degToRad(ri.heading_spread_deg) + 1e-12);
    EXPECT_GE(a.speed_mps, std::max(ri.speed_min_mps, s.controller.bounds.speed_min_mps));
    EXPECT_LE(a.speed_mps, std::min(ri.speed_max_mps, s.controller.bounds.speed_max_mps));
    EXPECT_EQ(a.roll_rad, 0);
  }
}

bool sameStates(const std::vector<VehicleState>& a, const std::vector<VehicleState>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].x_m != b[i].x_m || a[i].y_m != b[i].y_m || a[i].heading_rad != b[i].heading_rad ||
        a[i].speed_mps != b[i].speed_mps || a[i].roll_rad != b[i].roll_rad) {
      return false;
    }
  }
  return true;
}

TEST_F(InitialStateDraw, DrawInitialStatesIsDeterministicAndValid) {
  const Scenario s = parseScenario(yaml_, "test.yaml");
  const auto a = drawInitialStates(s, 42);
  const auto b = drawInitialStates(s, 42);
  const auto c = drawInitialStates(s, 43);
  EXPECT_TRUE(sameStates(a, b));
  EXPECT_FALSE(sameStates(a, c));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    expectValidDraw(s, drawInitialStates(s, seed));
  }
}

TEST_F(InitialStateDraw, DrawInitialStatesIsPlatformIndependent) {
  // The draw uses mt19937_64 (fully specified by the standard) and the 53-bit mapping, never
  // std::uniform_real_distribution. Seed 1, first UAV, first attempt: the position it gives is
  // recomputed here from the raw generator, so a change of the algorithm is noticed.
  const Scenario s = parseScenario(yaml_, "test.yaml");
  std::mt19937_64 rng(1);
  const double u0 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double u1 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double along = -s.random_init.behind_m + (s.random_init.ahead_m + s.random_init.behind_m) * u0;
  const double across = -s.random_init.half_width_m + 2 * s.random_init.half_width_m * u1;
  const auto states = drawInitialStates(s, 1);
  // heading 90 deg: forward is +x, right is -y.
  const double x = s.reference.x_m + along, y = s.reference.y_m - across;
  const bool clear = std::hypot(x - 5000, y - 6000) - 1000 >= s.random_init.min_obstacle_clearance_m &&
                     std::hypot(x - 3000, y - 2000) - 500 >= s.random_init.min_obstacle_clearance_m;
  if (clear) {  // the first attempt was accepted; slot assignment may give it to any UAV
    bool found = false;
    for (const auto& st : states)
      found = found || (std::abs(st.x_m - x) < 1e-9 && std::abs(st.y_m - y) < 1e-9);
    EXPECT_TRUE(found) << "first draw (" << x << ", " << y << ") not among the states";
  }
  // The standard pins the 10000th output of mt19937_64 seeded with the default seed.
  std::mt19937_64 ref;
  ref.discard(9999);
  EXPECT_EQ(ref(), 9981545732273789042ull);
}

TEST_F(InitialStateDraw, DrawInitialStatesFailsWhenTheBoxIsTooSmall) {
  const std::string text = with("delay: {max_steps: 2}\n",
                                "random_init: {behind_m: 100, ahead_m: 100, half_width_m: 100, "
                                "max_attempts: 50}\n");
  const Scenario s = parseScenario(text, "small.yaml");
  try {
    drawInitialStates(s, 1);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "small.yaml");
    EXPECT_CONTAINS(std::string(e.what()), "50 attempts");
  }
}

TEST_F(InitialStateDraw, DrawInitialStatesOnShippedPaperArrow) {
  if (!std::filesystem::exists(kPaperArrow)) GTEST_SKIP() << kPaperArrow << " not shipped yet";
  const Scenario s = loadScenario(kPaperArrow);
  EXPECT_EQ(s.uavs.size(), 5u);
  EXPECT_TRUE(sameStates(drawInitialStates(s, 5), drawInitialStates(s, 5)));
  EXPECT_FALSE(sameStates(drawInitialStates(s, 5), drawInitialStates(s, 6)));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    expectValidDraw(s, drawInitialStates(s, seed));
  }
}

}  // namespace
}  // namespace skein::test
