// The disturbed plant (issue 28): Dryden gusts against their spectra, the mean wind's drift, the
// measurement noise's statistics, the plant's own lags, and draws any process reproduces.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "skein/uav/disturbed_plant.hpp"

namespace skein {
namespace {

struct GustStats {
  double var_u = 0, var_v = 0, corr_u = 0, corr_v = 0;  // variance; correlation at one step
};

GustStats measureGusts(Turbulence level, int steps, double dt_s, double airspeed_mps) {
  DrydenGusts g(level, airspeed_mps, 42, 3, dt_s);
  std::vector<double> u(steps), v(steps);
  for (int k = 0; k < steps; ++k) {
    const auto w = g.at(k + 200);  // past the filters' start from rest
    u[k] = w[0];
    v[k] = w[1];
  }
  GustStats s;
  for (int k = 0; k < steps; ++k) {
    s.var_u += u[k] * u[k] / steps;
    s.var_v += v[k] * v[k] / steps;
  }
  for (int k = 0; k + 1 < steps; ++k) {
    s.corr_u += u[k] * u[k + 1] / (steps - 1) / s.var_u;
    s.corr_v += v[k] * v[k + 1] / (steps - 1) / s.var_v;
  }
  return s;
}

class DrydenGustsTest : public ::testing::TestWithParam<Turbulence> {};

TEST_P(DrydenGustsTest, VarianceAndCorrelationAreMilF8785Cs) {
  // sigma = 0.1 W20 (15, 30, 45 kt); L = 1000 ft; crossed at 150 m/s: T = L / V = 2.03 s. The
  // along-track gust is first order, R_u(tau) = sigma^2 exp(-tau / T); the cross-track one has
  // R_v(tau) = sigma^2 (1 - tau / 2T) exp(-tau / T) (MIL-HDBK-1797's Dryden forms).
  const double dt = 0.5, V = 150, T = kTurbulenceScale_m / V;
  const double sigma = turbulenceSigma_mps(GetParam());
  const GustStats s = measureGusts(GetParam(), 200000, dt, V);
  EXPECT_NEAR(std::sqrt(s.var_u), sigma, 0.03 * sigma);
  EXPECT_NEAR(std::sqrt(s.var_v), sigma, 0.03 * sigma);
  EXPECT_NEAR(s.corr_u, std::exp(-dt / T), 0.01);
  EXPECT_NEAR(s.corr_v, (1 - dt / (2 * T)) * std::exp(-dt / T), 0.015);
}

INSTANTIATE_TEST_SUITE_P(Levels, DrydenGustsTest,
                         ::testing::Values(Turbulence::kLight, Turbulence::kModerate,
                                           Turbulence::kSevere));

TEST(DrydenGusts, LevelsAreTheStandardsIntensities) {
  EXPECT_EQ(turbulenceSigma_mps(Turbulence::kNone), 0.0);
  EXPECT_NEAR(turbulenceSigma_mps(Turbulence::kLight), 0.7717, 1e-4);     // 1.5 kt
  EXPECT_NEAR(turbulenceSigma_mps(Turbulence::kModerate), 1.5433, 1e-4);  // 3 kt
  EXPECT_NEAR(turbulenceSigma_mps(Turbulence::kSevere), 2.3150, 1e-4);    // 4.5 kt
}

TEST(DrydenGusts, AnyStepIsReachedAgainWithTheSameBits) {
  // A restarted agent asks for step k first: the same gust as a run that flew up to it.
  DrydenGusts flown(Turbulence::kModerate, 150, 7, 2, 0.5), fresh(Turbulence::kModerate, 150, 7, 2, 0.5);
  std::array<double, 2> at100{};
  for (int k = 0; k <= 300; ++k) {
    const auto w = flown.at(k);
    if (k == 100) at100 = w;
  }
  EXPECT_EQ(flown.at(100), at100);  // back to an earlier step
  EXPECT_EQ(fresh.at(100), at100);
  DrydenGusts other_uav(Turbulence::kModerate, 150, 7, 3, 0.5);
  EXPECT_NE(other_uav.at(100), at100);
}

StateVector level(double heading_deg, double speed) {
  StateVector s;
  s << 0, 0, degToRad(heading_deg), speed, 0;
  return s;
}

TEST(DisturbedPlant, MeanWindAddsItsDriftExactly) {
  DisturbanceParams d;
  d.wind_mps = 10;
  d.wind_from_deg = 0;  // from the north: blows towards the south, -y
  DisturbedPlant plant(VehicleParams{}, d, 1, 0.5, 20, 150);
  VehicleModel model;
  StateVector truth = level(90, 150), still = truth;
  InputVector u;
  u << 150, 0;
  for (int k = 0; k < 40; ++k) {
    truth = plant.step(truth, u, k);
    still = model.step(still, u, 0.5, 20);
  }
  EXPECT_NEAR(truth[kX], still[kX], 1e-9);
  EXPECT_NEAR(truth[kY] - still[kY], -10 * 40 * 0.5, 1e-9);
  EXPECT_EQ(truth[kHeading], still[kHeading]);  // airspeed and heading are the model's
  EXPECT_EQ(truth[kSpeed], still[kSpeed]);
}

TEST(DisturbedPlant, NoDisturbanceIsThePerfectPlantBitForBit) {
  DisturbedPlant plant(VehicleParams{}, DisturbanceParams{}, 1, 0.5, 20, 150);
  VehicleModel model;
  const StateVector s = level(30, 140);
  InputVector u;
  u << 160, 0.2;
  EXPECT_EQ(plant.step(s, u, 5), model.step(s, u, 0.5, 20));
  EXPECT_EQ(plant.measure(s, 5), s);
  EXPECT_FALSE(DisturbanceParams{}.any());
}

TEST(DisturbedPlant, MeasurementNoiseHasItsStandardDeviation) {
  DisturbanceParams d;
  d.position_noise_m = 3;
  d.heading_noise_deg = 0.5;
  d.speed_noise_mps = 0.8;
  const DisturbedPlant plant(VehicleParams{}, d, 4, 0.5, 20, 150);
  const StateVector s = level(45, 150);
  const int n = 40000;
  double sx = 0, sy = 0, sh = 0, sv = 0, mx = 0, cxy = 0;
  for (int k = 0; k < n; ++k) {
    const StateVector m = plant.measure(s, k) - s;
    EXPECT_EQ(m[kRoll], 0.0);
    mx += m[kX] / n;
    sx += m[kX] * m[kX] / n;
    sy += m[kY] * m[kY] / n;
    cxy += m[kX] * m[kY] / n;
    sh += m[kHeading] * m[kHeading] / n;
    sv += m[kSpeed] * m[kSpeed] / n;
  }
  EXPECT_NEAR(mx, 0, 0.05);
  EXPECT_NEAR(std::sqrt(sx), 3, 0.06);
  EXPECT_NEAR(std::sqrt(sy), 3, 0.06);
  EXPECT_NEAR(cxy / 9, 0, 0.02);  // the coordinates' draws are independent
  EXPECT_NEAR(std::sqrt(sh), degToRad(0.5), degToRad(0.01));
  EXPECT_NEAR(std::sqrt(sv), 0.8, 0.016);
  EXPECT_EQ(plant.measure(s, 17), plant.measure(s, 17));  // a function of the step
}

TEST(DisturbedPlant, ItsOwnLagsReplaceTheModels) {
  // A 20 m/s step in the speed command: the model (alpha_v = 3.2 s) gets 63 % of it in 3.2 s;
  // a plant with tau_v_s = 6.4 s only 39 %.
  DisturbanceParams d;
  d.tau_v_s = 6.4;
  DisturbedPlant slow(VehicleParams{}, d, 1, 0.4, 20, 150);
  DisturbedPlant same(VehicleParams{}, DisturbanceParams{}, 1, 0.4, 20, 150);
  StateVector a = level(0, 130), b = a;
  InputVector u;
  u << 150, 0;
  for (int k = 0; k < 8; ++k) {
    a = slow.step(a, u, k);
    b = same.step(b, u, k);
  }
  EXPECT_NEAR(b[kSpeed] - 130, 20 * (1 - std::exp(-1.0)), 0.05);
  EXPECT_NEAR(a[kSpeed] - 130, 20 * (1 - std::exp(-0.5)), 0.05);
}

}  // namespace
}  // namespace skein
