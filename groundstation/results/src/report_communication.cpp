// The report's "## Communication": what the communication model did (summary.json's
// `communication`): the plans' ages, the plans lost, and how far from where a neighbour really
// was the plan in use put it.
#include "report_parts.hpp"

namespace skein::plots::report {

void communicationSection(std::ostringstream& os, const json& s) {
  if (!s.contains("communication") || !s["communication"].is_object()) return;
  const json& c = s["communication"];
  os << "## Communication\n\n";
  os << "- Plan ages (steps of " << num(s, "dt_s", "%g") << " s, every usable neighbour plan at every step): ";
  const json& ages = c.contains("plan_age_steps") && c["plan_age_steps"].is_object() ? c["plan_age_steps"] : json::object();
  double total = 0;
  for (const auto& [age, n] : ages.items()) total += n.is_number() ? n.get<double>() : 0;
  if (total <= 0) os << "none";
  bool first = true;
  for (const auto& [age, n] : ages.items()) {
    if (!n.is_number()) continue;
    os << (first ? "" : ", ") << age << ": " << fmt("%.1f", 100.0 * n.get<double>() / total) << " %";
    first = false;
  }
  os << "\n- Plans lost by the communication model: " << integer(c, "plans_lost") << "\n";
  const json e = c.contains("prediction_error_m") ? c["prediction_error_m"] : json::object();
  os << "- A neighbour's position as the plan in use predicted it (plans in interaction range), "
        "against where it was: p50 "
     << num(e, "p50", "%.2f") << " m, p99 " << num(e, "p99", "%.2f") << " m, max " << num(e, "max", "%.2f")
     << " m over " << integer(e, "samples") << " predictions\n\n";
  if (!c.contains("uavs") || !c["uavs"].is_array() || c["uavs"].empty()) return;
  os << "| UAV | plans lost | predictions | error p50 [m] | error p99 [m] | error max [m] |\n"
     << "|---:|---:|---:|---:|---:|---:|\n";
  for (const json& u : c["uavs"]) {
    const json ue = u.contains("prediction_error_m") ? u["prediction_error_m"] : json::object();
    os << "| " << integer(u, "id") << " | " << integer(u, "plans_lost") << " | " << integer(ue, "samples")
       << " | " << num(ue, "p50", "%.2f") << " | " << num(ue, "p99", "%.2f") << " | " << num(ue, "max", "%.2f")
       << " |\n";
  }
  os << "\n";
}

}  // namespace skein::plots::report
