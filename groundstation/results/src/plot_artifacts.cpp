// makeRunArtifacts: the figures and the report of a run folder.
#include <cstdio>
#include <fstream>

#include "plot_internal.hpp"
#include "skein/results/plots.hpp"

namespace fs = std::filesystem;

namespace skein {

std::vector<std::string> figureNames(int uav_id) {
  return {"trajectories", "uav" + std::to_string(uav_id) + "_inputs", "distance_errors",
          "separations", "solve_times"};
}

RunArtifacts makeRunArtifacts(const fs::path& dir, const PlotOptions& options) {
  plots::RunData data = plots::loadRunData(dir, options);
  if (!options.quiet)
    for (const std::string& w : data.warnings) std::fprintf(stderr, "skein-plot: note: %s\n", w.c_str());

  plots::FigureResult figures = plots::drawFigures(data, options);

  RunArtifacts out;
  out.figures = figures.pngs;
  out.svgs = figures.svgs;
  out.warnings = data.warnings;
  out.scenario_used = data.scenario_path;
  out.report = dir / "report.md";
  {
    std::ofstream f(out.report, std::ios::binary | std::ios::trunc);
    if (!f) throw PlotError("cannot write " + out.report.string());
    f << plots::reportMarkdown(data, options, figures);
    if (!f) throw PlotError("failed writing " + out.report.string());
  }
  if (!figures.failures.empty()) {
    std::string msg = "figures of " + dir.string() + " not drawn (report.md written):";
    for (const std::string& f : figures.failures) msg += "\n  " + f;
    throw PlotError(msg);
  }
  return out;
}

}  // namespace skein
