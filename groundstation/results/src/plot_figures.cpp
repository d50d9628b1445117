// The figures of a run (the paper's Figs. 4-11 and the solver's times), drawn by gnuplot from
// generated data files and scripts in DIR/plots/.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "plot_figure_parts.hpp"
#include "plot_internal.hpp"
#include "skein/process/process.hpp"
#include "skein/model/types.hpp"

namespace fs = std::filesystem;

namespace skein::plots {

namespace {

// ---------------------------------------------------------------- running gnuplot

struct Job {
  std::string name;
  process::Child gnuplot;  // none when it could not be started
  std::string spawn_error;
};

Job spawnGnuplot(const std::string& program, const fs::path& plots_dir_in, const std::string& name) {
  Job job;
  job.name = name;
  // Absolute: gnuplot changes to the plots folder before it loads the script, so a path
  // relative to our working directory (--out results/demo) would not be found from there.
  std::error_code ec;
  fs::path plots_dir = fs::absolute(plots_dir_in, ec);
  if (ec) plots_dir = plots_dir_in;
  const std::string cd = "cd " + sq(plots_dir.string());
  const std::string script = "gnuplot/" + name + ".gp";
  process::SpawnOptions o;
  o.output_file = (plots_dir / "gnuplot" / (name + ".log")).string();
  o.search_path = true;
  try {
    job.gnuplot = process::spawn({program, "-e", cd, (plots_dir / script).string()}, o);
  } catch (const process::SpawnError& e) {
    job.spawn_error = e.error == ENOENT ? "'" + program + "' not found: install gnuplot (Debian: gnuplot-nox)"
                                        : e.what();
  }
  return job;
}

std::string tail(const fs::path& file, std::size_t max_chars) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

FigureResult runGnuplot(const std::string& program, const fs::path& plots,
                        const std::vector<std::string>& names) {
  FigureResult res;
  std::error_code ec;
  // All figures at once, each its own gnuplot.
  std::vector<Job> jobs;
  for (const std::string& name : names) jobs.push_back(spawnGnuplot(program, plots, name));
  for (Job& job : jobs) {
    const fs::path log = plots / "gnuplot" / (job.name + ".log");
    if (job.gnuplot.pid() < 0) {
      res.failures.push_back(job.name + ": " + job.spawn_error);
      continue;
    }
    const int status = job.gnuplot.wait().status;
    const fs::path png = plots / (job.name + ".png"), svg = plots / (job.name + ".svg");
    const bool ok_exit = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    const bool have_png = fs::is_regular_file(png, ec) && fs::file_size(png, ec) > 0;
    const bool have_svg = fs::is_regular_file(svg, ec) && fs::file_size(svg, ec) > 0;
    if (!ok_exit || !have_png || !have_svg) {
      std::string msg = job.name + ": gnuplot " +
                        (ok_exit ? std::string("wrote no ") + (have_png ? "SVG" : "PNG")
                                 : "failed (status " + std::to_string(status) + ")") +
                        "; script " + (plots / "gnuplot" / (job.name + ".gp")).string() +
                        ", log " + log.string();
      const std::string t = tail(log, 600);
      if (!t.empty()) msg += ":\n" + t;
      res.failures.push_back(msg);
    }
    if (have_png) res.pngs.push_back(png);
    if (have_svg) res.svgs.push_back(svg);
  }
  return res;
}

FigureResult drawFigures(const RunData& d, const PlotOptions& o) {
  const fs::path plots = d.dir / "plots";
  preparePlotsFolder(plots);
  const Layout lay = writeData(d, o, plots / "data");

  const std::vector<std::string> names = figureNames(d.uav_id);
  std::vector<std::string> bodies = {trajectoriesBody(d, o, lay), inputsBody(d, o),
                                     distanceErrorsBody(d, o), separationsBody(d, o),
                                     solveTimesBody(d, o, lay)};
  for (std::size_t i = 0; i < names.size(); ++i)
    writeFigureScript(plots, o, scriptHeader(d), names[i], bodies[i]);
  return runGnuplot(o.gnuplot, plots, names);
}

}  // namespace skein::plots
