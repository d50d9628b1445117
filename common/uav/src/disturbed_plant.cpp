#include "skein/uav/disturbed_plant.hpp"

#include <cmath>

#include "skein/model/counter_hash.hpp"

namespace skein {

namespace {
double unitOpen(std::uint64_t h) { return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53; }
// Tags of the draws, one per use.
constexpr std::uint64_t kTagGustU = 0x6775737475ULL, kTagGustV = 0x6775737476ULL;
constexpr std::uint64_t kTagNoise = 0x6e6f697365ULL;
constexpr int kGustSubsteps = 10;  // the filters' steps per control period
}  // namespace

double normalDraw(std::uint64_t seed, std::uint64_t tag, int id, std::int64_t k) {
  std::uint64_t h = splitmix64(seed ^ tag);
  h = hashIn(h, static_cast<std::uint32_t>(id));
  h = hashIn(h, static_cast<std::uint64_t>(k));
  const double u1 = unitOpen(h), u2 = unitOpen(splitmix64(h));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

DrydenGusts::DrydenGusts(Turbulence level, double airspeed_mps, std::uint64_t seed, int id,
                         double dt_s)
    : sigma_(turbulenceSigma_mps(level)), T_s_(kTurbulenceScale_m / airspeed_mps), dt_s_(dt_s),
      seed_(seed), id_(id) {}

void DrydenGusts::advance() {
  // Each filter stage 1 / (1 + T s) over a substep h, exactly: x <- a x + (1 - a) input; the
  // white input of intensity q is a draw of variance q / h held over the substep. u: q = 2 sigma^2
  // T (variance sigma^2); v: q = sigma^2 T through both stages, then y = x2 + sqrt(3) (x1 - x2).
  const double h = dt_s_ / kGustSubsteps, a = std::exp(-h / T_s_);
  const double in_u = sigma_ * std::sqrt(2.0 * T_s_ / h), in_v = sigma_ * std::sqrt(T_s_ / h);
  for (int j = 0; j < kGustSubsteps; ++j) {
    const std::int64_t n = step_ * kGustSubsteps + j;
    u_ = a * u_ + (1 - a) * in_u * normalDraw(seed_, kTagGustU, id_, n);
    x2_ = a * x2_ + (1 - a) * x1_;
    x1_ = a * x1_ + (1 - a) * in_v * normalDraw(seed_, kTagGustV, id_, n);
  }
  ++step_;
}

std::array<double, 2> DrydenGusts::at(std::int64_t k) {
  if (sigma_ == 0) return {0.0, 0.0};
  if (k < step_) {
    step_ = 0;
    u_ = x1_ = x2_ = 0;
  }
  while (step_ < k) advance();
  return {u_, x2_ + std::sqrt(3.0) * (x1_ - x2_)};
}

DisturbedPlant::DisturbedPlant(const VehicleParams& model, const DisturbanceParams& d, int id,
                               double dt_s, int substeps, double gust_airspeed_mps)
    : d_(d),
      plant_([&] {
        VehicleParams p = model;
        if (d.tau_v_s > 0) p.speed_lag_s = d.tau_v_s;
        if (d.tau_gamma_s > 0) p.roll_lag_s = d.tau_gamma_s;
        return p;
      }()),
      id_(id),
      dt_s_(dt_s),
      substeps_(substeps),
      gusts_(d.turbulence, gust_airspeed_mps, d.seed, id, dt_s) {
  // Blowing from wind_from_deg: towards the opposite heading, (sin, cos) of it negated.
  const double from = d.wind_from_deg * kPi / 180.0;
  mean_wind_ = -d.wind_mps * Position(std::sin(from), std::cos(from));
}

Position DisturbedPlant::windAt(std::int64_t k, double heading_rad) {
  const std::array<double, 2> g = gusts_.at(k);
  const Position along(std::sin(heading_rad), std::cos(heading_rad));
  const Position right(std::cos(heading_rad), -std::sin(heading_rad));
  return mean_wind_ + g[0] * along + g[1] * right;
}

StateVector DisturbedPlant::step(const StateVector& truth, const InputVector& u, std::int64_t k) {
  StateVector next = plant_.step(truth, u, dt_s_, substeps_);
  if (d_.wind_mps != 0 || d_.turbulence != Turbulence::kNone) {
    // x and y do not feed back into (2.1): the wind held over the period adds its drift exactly.
    const Position w = windAt(k, truth[kHeading]);
    next[kX] += w.x() * dt_s_;
    next[kY] += w.y() * dt_s_;
  }
  return next;
}

StateVector DisturbedPlant::measure(const StateVector& truth, std::int64_t k) const {
  if (d_.position_noise_m == 0 && d_.heading_noise_deg == 0 && d_.speed_noise_mps == 0) return truth;
  StateVector m = truth;
  const std::int64_t n = 4 * k;
  m[kX] += d_.position_noise_m * normalDraw(d_.seed, kTagNoise, id_, n);
  m[kY] += d_.position_noise_m * normalDraw(d_.seed, kTagNoise, id_, n + 1);
  m[kHeading] += d_.heading_noise_deg * kPi / 180.0 * normalDraw(d_.seed, kTagNoise, id_, n + 2);
  m[kSpeed] += d_.speed_noise_mps * normalDraw(d_.seed, kTagNoise, id_, n + 3);
  return m;
}

}  // namespace skein
