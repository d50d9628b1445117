// Safe mode in wind (issue 28): the UAV's estimate of the wind from its own track, and what it
// buys: a UAV in its slot holds it in a steady crosswind, where the paper's controller (whose
// model has no wind) is carried off it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "skein/eval/simulation.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/uav/disturbed_plant.hpp"
#include "skein/uav/wind_estimate.hpp"

namespace skein {
namespace {

StateVector level(double heading_deg, double speed) {
  StateVector s;
  s << 0, 0, degToRad(heading_deg), speed, 0;
  return s;
}

// Flies `steps` periods under a steady command and returns the estimate.
Position estimateAfter(const DisturbanceParams& d, int steps) {
  DisturbedPlant plant(VehicleParams{}, d, 1, 0.5, 20, 150);
  const VehicleModel model;
  WindEstimate w;
  InputVector u;
  u << 150, 0.1;
  StateVector truth = level(30, 150), last = plant.measure(truth, 0);
  for (int k = 0; k < steps; ++k) {
    truth = plant.step(truth, u, k);
    const StateVector measured = plant.measure(truth, k + 1);
    w.update(last, u, measured, model, 0.5, 20);
    last = measured;
  }
  return w.wind();
}

TEST(WindEstimate, ASteadyWindIsFoundWithinAFewSteps) {
  DisturbanceParams d;
  d.wind_mps = 15;
  d.wind_from_deg = 0;  // from the north: (0, -15) m/s over the ground
  const Position w = estimateAfter(d, 4);
  EXPECT_NEAR(w.x(), 0, 1e-6);
  EXPECT_NEAR(w.y(), -15, 1e-6);
}

TEST(WindEstimate, NoWindIsExactlyZeroAndNoiseAveragesOut) {
  EXPECT_TRUE(estimateAfter(DisturbanceParams{}, 50).isZero());  // runs stay bit for bit
  DisturbanceParams d;
  d.wind_mps = 10;
  d.wind_from_deg = 90;  // (-10, 0)
  d.position_noise_m = 2;
  d.heading_noise_deg = 0.5;
  d.speed_noise_mps = 0.5;
  // 2 m of noise in each fix is 5.7 m/s in one step's residual; averaged over ~20 steps, ~1 m/s.
  for (int steps : {200, 400, 800}) {
    const Position w = estimateAfter(d, steps);
    EXPECT_NEAR(w.x(), -10, 2.5) << steps;
    EXPECT_NEAR(w.y(), 0, 2.5) << steps;
  }
}

double finalError(AvoidanceMode mode) {
  // One UAV starting in its slot, a 15 m/s crosswind from the left for 60 s.
  Scenario sc = parseScenario(
      "name: crosswind\nduration_s: 60\ndt_s: 0.5\nhorizon: 5\n"
      "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
      "uavs:\n  - {id: 1, offset_m: [0, 0], initial: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
      "disturbance: {wind_mps: 15, wind_from_deg: 0}\n",
      "crosswind.yaml");
  sc.controller.avoidance = mode;
  InProcessSimulation sim(sc, sc.delay);
  while (!sim.done()) sim.step();
  return sim.records().back().distance_error_m;
}

TEST(WindEstimate, SafeModeHoldsItsSlotInACrosswindThePapersDoesNot) {
  EXPECT_LT(finalError(AvoidanceMode::kSafe), 5.0);
  EXPECT_GT(finalError(AvoidanceMode::kPaper), 30.0);  // its model has no wind (the paper's)
}

}  // namespace
}  // namespace skein
