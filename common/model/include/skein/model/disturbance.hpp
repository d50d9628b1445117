#pragma once
// What the simulated vehicle meets and the controller's model (2.1) does not (issue 28): a mean
// wind with Dryden turbulence, noise on the state each UAV measures of itself, and plant lags
// other than the model's. The scenario's `disturbance:` section (docs/scenarios.md).
#include <cstdint>
#include <string>

namespace skein {

enum class Turbulence : int { kNone = 0, kLight = 1, kModerate = 2, kSevere = 3 };

struct DisturbanceParams {
  double wind_mps = 0;       // mean wind speed
  double wind_from_deg = 0;  // where it blows from, clockwise from north (as weather reports)
  Turbulence turbulence = Turbulence::kNone;
  double position_noise_m = 0;   // standard deviation of each measured coordinate
  double heading_noise_deg = 0;  // of the measured heading
  double speed_noise_mps = 0;    // of the measured airspeed
  double tau_v_s = 0;      // the plant's speed lag (0: the model's alpha_v)
  double tau_gamma_s = 0;  // the plant's roll lag (0: the model's alpha_gamma)
  std::uint64_t seed = 1;  // with the UAV's id, seeds its gusts and noise
  bool any() const;        // anything but the perfect plant
};

const char* turbulenceName(Turbulence t);                  // "none", "light", ...
bool parseTurbulence(const std::string& name, Turbulence& out);
// Dryden turbulence of MIL-F-8785C at low altitude, taken at its top (h = 1000 ft): the
// horizontal gusts' standard deviation sigma_u = sigma_v = 0.1 W20 (W20 = 15, 30, 45 kt: light,
// moderate, severe) and scale length L_u = L_v = h.
double turbulenceSigma_mps(Turbulence t);
constexpr double kTurbulenceScale_m = 304.8;

}  // namespace skein
