// summary.json's world: the `disturbance` the vehicles flew in, and `communication`, what the
// communication model did to the run (issue 28): the plans' ages, the plans lost, and how far
// from where a neighbour really was the plan in use put it (its aligned point at the step,
// against the neighbour's row of that step).
#include <cmath>
#include <map>
#include <vector>

#include "metrics_parts.hpp"
#include "skein/eval/metrics.hpp"

namespace skein::metrics {

namespace {
nlohmann::json spread(std::vector<double> v) {
  return {{"samples", v.size()},
          {"p50", nearestRank(v, 50)},
          {"p99", nearestRank(v, 99)},
          {"max", nearestRank(v, 100)}};
}
}  // namespace

nlohmann::json steadyFormationError(const RowsByStep& by_step, double duration_s) {
  // The run's last quarter: after forming up, where the formation's quality in a disturbed world
  // (wind, gusts, delay) shows, over every UAV's rows.
  const double from = 0.75 * duration_s;
  double sum = 0;
  std::size_t n = 0;
  for (auto it = by_step.rbegin(); it != by_step.rend(); ++it) {
    bool any = false;
    for (const auto& [id, rec] : it->second) {
      if (rec->t_s + 1e-9 < from) continue;
      sum += rec->distance_error_m * rec->distance_error_m;
      ++n;
      any = true;
    }
    if (!any) break;
  }
  return {{"from_t_s", from}, {"rows", n}, {"rms", n ? nlohmann::json(std::sqrt(sum / n)) : nlohmann::json(nullptr)}};
}

nlohmann::json communicationSummary(const RowsByStep& by_step, const RunInfo& info) {
  using nlohmann::json;
  std::map<int, int> ages;
  std::map<int, std::vector<double>> errors;  // per predicting UAV
  std::vector<double> all;
  for (const auto& [step, rows] : by_step) {
    for (const auto& [id, rec] : rows) {
      for (int a : rec->plan_ages_steps) ++ages[a];
      std::vector<double>& mine = errors[id];
      for (const NeighbourPrediction& p : rec->predictions) {
        const auto truth = rows.find(p.id);
        if (truth == rows.end()) continue;  // the neighbour's row of this step is missing
        const Position real(truth->second->state.x_m, truth->second->state.y_m);
        const double e = (p.position - real).norm();
        mine.push_back(e);
        all.push_back(e);
      }
    }
  }
  json out;
  json hist = json::object();
  for (const auto& [age, count] : ages) hist[std::to_string(age)] = count;
  out["plan_age_steps"] = hist;
  std::int64_t lost = 0;
  for (const auto& [id, n] : info.plans_lost) lost += n;
  out["plans_lost"] = info.plans_lost.empty() ? json(nullptr) : json(lost);
  out["prediction_error_m"] = spread(all);
  json per_uav = json::array();
  for (auto& [id, e] : errors) {
    json u = {{"id", id}, {"prediction_error_m", spread(e)}};
    const auto l = info.plans_lost.find(id);
    u["plans_lost"] = l == info.plans_lost.end() ? json(nullptr) : json(l->second);
    per_uav.push_back(u);
  }
  out["uavs"] = per_uav;
  return out;
}

}  // namespace skein::metrics

namespace skein {

nlohmann::json disturbanceJson(const DisturbanceParams& d) {
  return {{"wind_mps", d.wind_mps},
          {"wind_from_deg", d.wind_from_deg},
          {"turbulence", turbulenceName(d.turbulence)},
          {"position_noise_m", d.position_noise_m},
          {"heading_noise_deg", d.heading_noise_deg},
          {"speed_noise_mps", d.speed_noise_mps},
          {"tau_v_s", d.tau_v_s},
          {"tau_gamma_s", d.tau_gamma_s},
          {"seed", d.seed}};
}

}  // namespace skein
