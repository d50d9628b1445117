#pragma once
// The fixture of the run metrics' unit tests: a three-UAV scenario with one obstacle and builders
// of hand-made step records (quiet rows far from everything, whole runs with chosen errors).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/eval/metrics.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein::test {

class MetricsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_.name = "metrics_test";
    scenario_.source_file = "synthetic.yaml";
    scenario_.dt_s = 0.5;
    scenario_.controller.dt_s = 0.5;
    scenario_.duration_s = 100;
    scenario_.formation_tolerance_m = 50;
    scenario_.formation_hold_s = 20;
    scenario_.obstacles = {Obstacle{0, 5000, 500}};
    for (int id = 1; id <= 3; ++id) {
      UavSpec u;
      u.id = id;
      u.initial.x_m = 2000.0 * id;
      u.initial.y_m = 0;
      u.initial.heading_rad = 0;
      u.initial.speed_mps = 150;
      u.initial.roll_rad = 0;
      scenario_.uavs.push_back(u);
    }
    info_.mode = "inprocess";
    info_.clock = "lockstep";
    info_.wall_s = 1.25;
  }

  // A quiet row: far from everybody (x = 2 km * id), far from the obstacle, compliant command.
  StepRecord row(std::int64_t step, int id, double error = 100.0) const {
    StepRecord r;
    r.step = step;
    r.t_s = static_cast<double>(step) * scenario_.dt_s;
    r.id = id;
    r.state.x_m = 2000.0 * id;
    r.state.y_m = 75.0 * static_cast<double>(step);
    r.state.heading_rad = 0;
    r.state.speed_mps = 150;
    r.command << 150, 0;
    r.distance_error_m = error;
    r.solve_us = 100;
    r.iterations = 10;
    return r;
  }

  // Steps 0..n-1 for every UAV, errors from f(id, t).
  template <typename F>
  std::vector<StepRecord> run(int n, F error_of) const {
    std::vector<StepRecord> rs;
    for (int k = 0; k < n; ++k)
      for (int id = 1; id <= 3; ++id) rs.push_back(row(k, id, error_of(id, k * scenario_.dt_s)));
    return rs;
  }

  std::vector<StepRecord> quietRun(int n) const {
    return run(n, [](int, double) { return 100.0; });
  }

  nlohmann::json summary(const std::vector<StepRecord>& rs) const {
    return buildSummary(scenario_, rs, info_);
  }

  static const nlohmann::json& uav(const nlohmann::json& s, int id) {
    for (const auto& u : s.at("uavs"))
      if (u.at("id").get<int>() == id) return u;
    ADD_FAILURE() << "no UAV " << id;
    static const nlohmann::json kNull;
    return kNull;
  }

  Scenario scenario_;
  RunInfo info_;
};

}  // namespace skein::test
