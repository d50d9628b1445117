// libFuzzer target: the scenario loader (YAML text -> Scenario). Every input must either be
// refused with an exception the programs report (std::exception: ScenarioError, yaml-cpp's) or
// give a scenario without a non-finite value that the run could not hold.
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_support.hpp"
#include "skein/controller/params_table.hpp"
#include "skein/scenario/scenario.hpp"

namespace {

using skein::fuzz::requireFinite;

void requireState(const skein::VehicleState& s) {
  requireFinite(s.x_m, "uav initial x_m");
  requireFinite(s.y_m, "uav initial y_m");
  requireFinite(s.heading_rad, "uav initial heading");
  requireFinite(s.speed_mps, "uav initial speed");
  requireFinite(s.roll_rad, "uav initial roll");
}

void requireAccepted(const skein::Scenario& sc) {
  requireFinite(sc.duration_s, "duration_s");
  requireFinite(sc.dt_s, "dt_s");
  SKEIN_FUZZ_REQUIRE(sc.dt_s > 0 && sc.duration_s > 0, "a run of positive length");
  SKEIN_FUZZ_REQUIRE(sc.steps() >= 1, "at least one step");
  SKEIN_FUZZ_REQUIRE(!sc.uavs.empty(), "at least one UAV");
  SKEIN_FUZZ_REQUIRE(static_cast<double>(sc.steps()) * static_cast<double>(sc.uavs.size()) <=
                         static_cast<double>(skein::kMaxUavSteps),
                     "UAV-steps within kMaxUavSteps");
  requireFinite(sc.reference.x_m, "reference.x_m");
  requireFinite(sc.reference.y_m, "reference.y_m");
  requireFinite(sc.reference.heading_rad, "reference.heading");
  requireFinite(sc.reference.speed_mps, "reference.speed_mps");
  for (const auto& t : sc.reference.turns) {
    requireFinite(t.from_s, "turn from_s");
    requireFinite(t.to_s, "turn to_s");
    requireFinite(t.rate_radps, "turn rate");
  }
  for (const auto& o : sc.obstacles) {
    requireFinite(o.x_m, "obstacle x_m");
    requireFinite(o.y_m, "obstacle y_m");
    requireFinite(o.radius_m, "obstacle radius");
  }
  for (const auto& u : sc.uavs) {
    requireFinite(u.offset.right_m, "uav offset right_m");
    requireFinite(u.offset.forward_m, "uav offset forward_m");
    requireState(u.initial);
  }
  requireFinite(sc.formation_tolerance_m, "formation_tolerance_m");
  requireFinite(sc.formation_hold_s, "formation_hold_s");
  requireFinite(sc.delay.drop_probability, "delay drop_probability");
  SKEIN_FUZZ_REQUIRE(sc.delay.min_steps >= 0 && sc.delay.min_steps <= sc.delay.max_steps, "delay steps ordered");
  for (const skein::ParamSpec& p : skein::kControllerParams) requireFinite(p.get(sc.controller), p.key);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  skein::Scenario sc;
  try {
    sc = skein::parseScenario(text, "fuzz.yaml");
  } catch (const std::exception&) {
    return 0;  // refused: what every program reports and exits 2 on
  }
  requireAccepted(sc);
  return 0;
}
