// The figures of a run (the paper's Figs. 4-11 and the solver's times), drawn by gnuplot from
// generated data files and scripts in DIR/plots/.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "plot_figure_parts.hpp"
#include "plot_internal.hpp"
#include "skein/types.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace skein::plots {

namespace {

// ---------------------------------------------------------------- running gnuplot

struct Job {
  std::string name;
  pid_t pid = -1;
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
  const std::string log = (plots_dir / "gnuplot" / (name + ".log")).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> args = {program, "-e", cd, (plots_dir / script).string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawnp(&job.pid, program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    job.pid = -1;
    job.spawn_error = rc == ENOENT ? "'" + program +
                                         "' not found: install gnuplot (Debian: gnuplot-nox)"
                                   : "cannot start '" + program + "': " + std::strerror(rc);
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
    if (job.pid < 0) {
      res.failures.push_back(job.name + ": " + job.spawn_error);
      continue;
    }
    int status = 0;
    while (waitpid(job.pid, &status, 0) < 0 && errno == EINTR) {
    }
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
