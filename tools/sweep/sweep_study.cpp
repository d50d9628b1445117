// The study of several communication models (sweep_study.hpp): a row per model from its sweep's
// totals, the table of report.md and the degradation figure.
#include "sweep_study.hpp"

#include <sstream>

#include "plot_internal.hpp"

namespace fs = std::filesystem;

namespace skein::sweep {

namespace {

using nlohmann::json;
using plots::g;
using plots::q;

constexpr const char* kFigure = "degradation";

// A number of `j` at the JSON pointer `ptr`, or NaN.
double at(const json& j, const char* ptr) {
  const json::json_pointer p(ptr);
  return j.contains(p) && j[p].is_number() ? j[p].get<double>() : std::nan("");
}

// The row of one model: the figures the study compares.
json rowOf(const StudyEntry& e) {
  const json& t = e.totals;
  const double runs = at(t, "/runs");
  const auto share = [&](double n) { return runs > 0 ? json(100.0 * n / runs) : json(nullptr); };
  const auto num = [](double v) { return std::isnan(v) ? json(nullptr) : json(v); };
  return {{"model", e.model},
          {"qos", e.qos_path},
          {"exit_code", e.exit_code},
          {"runs", runs},
          {"runs_with_collisions", at(t, "/runs_with_collisions")},
          {"runs_with_incursions", at(t, "/runs_with_incursions")},
          {"unsafe_pct", share(at(t, "/unsafe_runs"))},
          {"worst_min_separation_m", num(at(t, "/worst_min_separation/min_separation_m"))},
          {"worst_min_separation_seed", num(at(t, "/worst_min_separation/seed"))},
          {"formed_by_pct", share(at(t, "/runs_all_formed_by"))},
          {"formation_time_p50_s", num(at(t, "/formation_time_s/p50"))},
          {"steady_error_p50_m", num(at(t, "/steady_formation_error_rms_m/p50"))},
          {"steady_error_max_m", num(at(t, "/steady_formation_error_rms_m/max"))},
          {"steady_error_max_seed", num(at(t, "/steady_formation_error_rms_m/max_seed"))},
          {"prediction_error_p50_m", num(at(t, "/prediction_error_m/p50_of_runs_p50"))},
          {"prediction_error_p99_max_m", num(at(t, "/prediction_error_m/max_of_runs_p99"))},
          {"plans_lost_per_run", runs > 0 ? json(at(t, "/plans_lost") / runs) : json(nullptr)}};
}

std::string cell(const json& row, const char* key, const char* f) {
  return row.contains(key) && row[key].is_number() ? plots::fmt(f, row[key].get<double>()) : "-";
}

}  // namespace

json studyJson(const SweepSettings& s, const std::vector<StudyEntry>& entries) {
  json rows = json::array();
  for (const StudyEntry& e : entries) rows.push_back(rowOf(e));
  return {{"scenario", s.scenario_path},
          {"avoidance", s.avoidance.empty() ? json(nullptr) : json(s.avoidance)},
          {"disturbance", s.disturbance.empty() ? json(nullptr) : json(s.disturbance)},
          {"seeds", {{"from", s.seed_from}, {"to", s.seed_to}}},
          {"formed_by_s", s.formed_by_s},
          {"models", rows}};
}

std::string studyCsv(const std::vector<StudyEntry>& entries) {
  const char* keys[] = {"model", "runs", "runs_with_collisions", "runs_with_incursions", "unsafe_pct",
                        "worst_min_separation_m", "formed_by_pct", "formation_time_p50_s", "steady_error_p50_m",
                        "steady_error_max_m", "prediction_error_p50_m", "prediction_error_p99_max_m",
                        "plans_lost_per_run"};
  std::ostringstream os;
  for (std::size_t i = 0; i < std::size(keys); ++i) os << (i ? "," : "") << keys[i];
  os << "\n";
  for (const StudyEntry& e : entries) {
    const json row = rowOf(e);
    for (std::size_t i = 0; i < std::size(keys); ++i) {
      const json& v = row[keys[i]];
      os << (i ? "," : "") << (v.is_string() ? v.get<std::string>() : v.is_null() ? "" : v.dump());
    }
    os << "\n";
  }
  return os.str();
}

std::string studyMarkdown(const SweepSettings& s, const std::vector<StudyEntry>& entries,
                          const std::vector<std::string>& figures, const std::vector<std::string>& notes) {
  std::ostringstream os;
  os << "# Communication study: " << s.scenario_name << "\n\n"
     << "Seeds " << s.seed_from << ".." << s.seed_to << " under each communication model (one sweep per "
     << "model, in its folder), avoidance " << (s.avoidance.empty() ? "of the scenario" : s.avoidance)
     << ", disturbance " << (s.disturbance.empty() ? "of the scenario" : "`" + s.disturbance + "`")
     << ". Safety in continuous time; steady error: RMS distance error over the run's last quarter; "
     << "prediction error: where the plans in use put a neighbour against where it was.\n\n"
     << "| model | runs | collision runs | incursion runs | worst min separation [m] | formed by "
     << plots::fmt("%g", s.formed_by_s) << " s [%] | steady error p50 / max [m] | prediction error "
     << "p50 / worst p99 [m] | plans lost per run |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const StudyEntry& e : entries) {
    const json r = rowOf(e);
    os << "| [" << e.model << "](" << e.model << "/report.md) | " << cell(r, "runs", "%.0f") << " | "
       << cell(r, "runs_with_collisions", "%.0f") << " | " << cell(r, "runs_with_incursions", "%.0f") << " | "
       << cell(r, "worst_min_separation_m", "%.1f") << " (seed " << cell(r, "worst_min_separation_seed", "%.0f")
       << ") | " << cell(r, "formed_by_pct", "%.0f") << " | " << cell(r, "steady_error_p50_m", "%.1f") << " / "
       << cell(r, "steady_error_max_m", "%.1f") << " | " << cell(r, "prediction_error_p50_m", "%.1f") << " / "
       << cell(r, "prediction_error_p99_max_m", "%.1f") << " | " << cell(r, "plans_lost_per_run", "%.0f") << " |\n";
  }
  os << "\n";
  for (const std::string& f : figures) os << "![Degradation](" << f << ")\n\n";
  for (const std::string& n : notes) os << "- Figure not drawn: " << n << "\n";
  return os.str();
}

std::vector<std::string> drawStudyFigure(const fs::path& dir, const SweepSettings& s,
                                         const std::vector<StudyEntry>& entries, const std::string& gnuplot,
                                         std::vector<std::string>& failures) {
  const fs::path plots = dir / "plots";
  plots::preparePlotsFolder(plots);
  std::ostringstream data;
  data << "# index model unsafe_pct worst_sep_m formed_pct steady_p50_m steady_max_m\n";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const json r = rowOf(entries[i]);
    const auto v = [&](const char* k) { return r[k].is_number() ? g(r[k].get<double>()) : std::string("NaN"); };
    data << i << ' ' << entries[i].model << ' ' << v("unsafe_pct") << ' ' << v("worst_min_separation_m") << ' '
         << v("formed_by_pct") << ' ' << v("steady_error_p50_m") << ' ' << v("steady_error_max_m") << '\n';
  }
  plots::writeFile(plots / "data" / "degradation.dat", data.str());
  const std::string file = "'data/degradation.dat'";
  std::ostringstream os;
  os << "set multiplot layout 2,2 title " << q("Degradation by communication model, " + s.scenario_name + ", seeds " +
                                               std::to_string(s.seed_from) + ".." + std::to_string(s.seed_to))
     << "\nset grid lc rgb '#dddddd'\nset xtics rotate by -30 nomirror\nset offsets 0.3, 0.3, 0, 0\nunset key\n"
     << "set ylabel 'runs with a collision or incursion [%]'\nset yrange [0:*]\n"
     << "plot " << file << " using 1:3:xtic(2) with linespoints lw 2 pt 7 lc rgb '#d62728'\n"
     << "set ylabel 'worst min separation [m]'\nset yrange [0:*]\n"
     << "set arrow 1 from graph 0, first " << g(s.collision_distance_m) << " to graph 1, first "
     << g(s.collision_distance_m) << " nohead dt 2 lc rgb '#d62728'\n"
     << "plot " << file << " using 1:4:xtic(2) with linespoints lw 2 pt 7 lc rgb '#1f77b4'\nunset arrow 1\n"
     << "set ylabel " << q("runs all formed by " + plots::fmt("%g", s.formed_by_s) + " s [%]")
     << "\nset yrange [0:105]\n"
     << "plot " << file << " using 1:5:xtic(2) with linespoints lw 2 pt 7 lc rgb '#2ca02c'\n"
     << "set ylabel 'steady formation error, RMS [m]'\nset yrange [0:*]\nset key top left\n"
     << "plot " << file << " using 1:6:xtic(2) with linespoints lw 2 pt 7 title 'median run', " << file
     << " using 1:7 with linespoints lw 2 pt 5 dt 2 title 'worst run'\nunset multiplot\n";
  PlotOptions o;
  o.gnuplot = gnuplot;
  o.png_width = 1400;
  o.png_height = 1000;
  plots::writeFigureScript(plots, o, "# Generated by skein-sweep (several --qos files).\n", kFigure, os.str());
  const plots::FigureResult res = plots::runGnuplot(gnuplot, plots, {kFigure});
  failures.insert(failures.end(), res.failures.begin(), res.failures.end());
  std::vector<std::string> out;
  for (const fs::path& p : res.pngs) out.push_back((fs::path("plots") / p.filename()).string());
  return out;
}

}  // namespace skein::sweep
