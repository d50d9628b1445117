#include "skein/model/disturbance.hpp"

namespace skein {

bool DisturbanceParams::any() const {
  return wind_mps != 0 || turbulence != Turbulence::kNone || position_noise_m != 0 ||
         heading_noise_deg != 0 || speed_noise_mps != 0 || tau_v_s != 0 || tau_gamma_s != 0;
}

const char* turbulenceName(Turbulence t) {
  switch (t) {
    case Turbulence::kLight: return "light";
    case Turbulence::kModerate: return "moderate";
    case Turbulence::kSevere: return "severe";
    case Turbulence::kNone: break;
  }
  return "none";
}

bool parseTurbulence(const std::string& name, Turbulence& out) {
  for (Turbulence t : {Turbulence::kNone, Turbulence::kLight, Turbulence::kModerate,
                       Turbulence::kSevere}) {
    if (name == turbulenceName(t)) {
      out = t;
      return true;
    }
  }
  return false;
}

double turbulenceSigma_mps(Turbulence t) {
  constexpr double kKnot_mps = 1852.0 / 3600.0;
  return 0.1 * 15.0 * static_cast<int>(t) * kKnot_mps;
}

}  // namespace skein
