// The Mission's world: skein::DisturbanceParams <-> msg::DisturbanceModel (`disturbance`) and
// skein::DelayModelParams <-> msg::DelayModel (`delay`), each value checked against the scenario
// loader's range on receipt.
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

msg::DelayModel toDelayModel(const DelayModelParams& d) {
  msg::DelayModel m;
  m.min_steps(d.min_steps);
  m.max_steps(d.max_steps);
  m.drop_probability(d.drop_probability);
  m.seed(d.seed);
  msg::LinkModel& l = m.link();
  l.latency_ms(d.latency_ms);
  l.jitter_ms(d.jitter_ms);
  l.burst_loss(d.burst_loss);
  l.burst_s(d.burst_s);
  l.outage_every_s(d.outage_every_s);
  l.outage_s(d.outage_s);
  l.range_half_loss_m(d.range_half_loss_m);
  l.range_width_m(d.range_width_m);
  return m;
}

std::string fromDelayModel(const msg::DelayModel& m, double dt_s, DelayModelParams& out) {
  Check c("mission.delay.");
  c.that(m.min_steps() >= 0 && m.min_steps() <= kMaxDelaySteps, "min_steps", m.min_steps(),
         ("in [0, " + std::to_string(kMaxDelaySteps) + "]").c_str());
  c.that(m.max_steps() >= m.min_steps() && m.max_steps() <= kMaxDelaySteps, "max_steps",
         m.max_steps(), ("in [min_steps, " + std::to_string(kMaxDelaySteps) + "]").c_str());
  c.that(std::isfinite(m.drop_probability()) && m.drop_probability() >= 0 && m.drop_probability() <= 1,
         "drop_probability", m.drop_probability(), "in [0, 1]");
  if (!c.ok()) return c.error();
  DelayModelParams d;
  d.min_steps = m.min_steps();
  d.max_steps = m.max_steps();
  d.drop_probability = m.drop_probability();
  d.seed = m.seed();
  const msg::LinkModel& l = m.link();
  d.latency_ms = l.latency_ms();
  d.jitter_ms = l.jitter_ms();
  d.burst_loss = l.burst_loss();
  d.burst_s = l.burst_s();
  d.outage_every_s = l.outage_every_s();
  d.outage_s = l.outage_s();
  d.range_half_loss_m = l.range_half_loss_m();
  d.range_width_m = l.range_width_m();
  if (const std::string bad = delayModelProblem(d, dt_s); !bad.empty()) return "mission." + bad;
  out = d;
  return {};
}

}  // namespace skein::dds
