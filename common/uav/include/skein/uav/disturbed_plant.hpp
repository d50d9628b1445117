#pragma once
// The simulated vehicle as it differs from the controller's model (2.1) (issue 28,
// DisturbanceParams): its own lags, a mean wind and Dryden gusts added to its velocity over the
// ground, and the noisy state it measures of itself. Seeded by (seed, UAV id) and stateless in
// the step but for the gust filters, which any step can be reached again from (a restarted agent
// flies the same gusts): skein-sim and every agent fly the same bits.
#include <array>
#include <cstdint>

#include "skein/model/disturbance.hpp"
#include "skein/model/vehicle.hpp"

namespace skein {

// The Dryden gusts of MIL-F-8785C along one UAV's path, in its body axes: u along the heading
// (H_u = sigma sqrt(2 L / pi V) / (1 + (L/V) s)) and v across it (H_v = sigma sqrt(L / pi V)
// (1 + sqrt(3) (L/V) s) / (1 + (L/V) s)^2), each of variance sigma^2, driven by normal draws of
// (seed, id, k). V is the airspeed the gust field is crossed at, taken as constant.
class DrydenGusts {
 public:
  DrydenGusts(Turbulence level, double airspeed_mps, std::uint64_t seed, int id, double dt_s);
  // The gust held over control period k (m/s: along, across the heading); steps forward from the
  // last one asked for, or from 0 when k is earlier.
  std::array<double, 2> at(std::int64_t k);

 private:
  void advance();  // from step_ to step_ + 1
  double sigma_ = 0, T_s_ = 1, dt_s_ = 0.5;
  std::uint64_t seed_ = 0;
  int id_ = 0;
  std::int64_t step_ = 0;  // the step state_ is at
  double u_ = 0, x1_ = 0, x2_ = 0;  // u's filter; v's two first-order stages
};

// A normal draw of (seed, tag, id, k): counter-based (splitmix64 and Box-Muller), so that any
// process reproduces it.
double normalDraw(std::uint64_t seed, std::uint64_t tag, int id, std::int64_t k);

class DisturbedPlant {
 public:
  DisturbedPlant(const VehicleParams& model, const DisturbanceParams& d, int id, double dt_s,
                 int substeps, double gust_airspeed_mps);
  // The true state after control period k under command u (zero-order hold).
  StateVector step(const StateVector& truth, const InputVector& u, std::int64_t k);
  // What the UAV measures of itself at step k: the truth plus noise (the roll is not noisy).
  StateVector measure(const StateVector& truth, std::int64_t k) const;

 private:
  // The wind over the ground during period k at heading psi (mean plus gusts), m/s.
  Position windAt(std::int64_t k, double heading_rad);
  DisturbanceParams d_;
  VehicleModel plant_;
  int id_;
  double dt_s_;
  int substeps_;
  Position mean_wind_ = Position::Zero();
  DrydenGusts gusts_;
};

}  // namespace skein
