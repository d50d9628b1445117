// skein::DisturbanceParams <-> msg::DisturbanceModel (the Mission's `disturbance`), each value
// checked against the scenario loader's range on receipt.
#include <cmath>

#include "skein/dds/convert.hpp"
#include "skein/scenario/scenario_ranges.hpp"
#include "convert_checks.hpp"

namespace skein::dds {

using detail::Check;

msg::DisturbanceModel toDisturbance(const DisturbanceParams& d) {
  msg::DisturbanceModel m;
  m.wind_mps(d.wind_mps);
  m.wind_from_deg(d.wind_from_deg);
  m.turbulence(static_cast<std::int32_t>(d.turbulence));
  m.position_noise_m(d.position_noise_m);
  m.heading_noise_deg(d.heading_noise_deg);
  m.speed_noise_mps(d.speed_noise_mps);
  m.tau_v_s(d.tau_v_s);
  m.tau_gamma_s(d.tau_gamma_s);
  m.seed(d.seed);
  return m;
}

std::string fromDisturbance(const msg::DisturbanceModel& m, DisturbanceParams& out) {
  Check c("mission.disturbance.");
  const auto in = [&](const char* key, double v) {
    const Range r = scenarioRange((std::string("disturbance.") + key).c_str());
    c.that(std::isfinite(v) && r.contains(v), key, v, "within the scenario loader's range");
  };
  in("wind_mps", m.wind_mps());
  in("wind_from_deg", m.wind_from_deg());
  c.that(m.turbulence() >= 0 && m.turbulence() <= static_cast<std::int32_t>(Turbulence::kSevere),
         "turbulence", m.turbulence(), "0 none, 1 light, 2 moderate or 3 severe");
  in("position_noise_m", m.position_noise_m());
  in("heading_noise_deg", m.heading_noise_deg());
  in("speed_noise_mps", m.speed_noise_mps());
  in("tau_v_s", m.tau_v_s());
  in("tau_gamma_s", m.tau_gamma_s());
  if (!c.ok()) return c.error();
  DisturbanceParams d;
  d.wind_mps = m.wind_mps();
  d.wind_from_deg = m.wind_from_deg();
  d.turbulence = static_cast<Turbulence>(m.turbulence());
  d.position_noise_m = m.position_noise_m();
  d.heading_noise_deg = m.heading_noise_deg();
  d.speed_noise_mps = m.speed_noise_mps();
  d.tau_v_s = m.tau_v_s();
  d.tau_gamma_s = m.tau_gamma_s();
  d.seed = m.seed();
  out = d;
  return {};
}

}  // namespace skein::dds
