#include "sweep_run.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "skein/protocol/exit_codes.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_families.hpp"
#include "skein/scenario/scenario_generator.hpp"

namespace fs = std::filesystem;

namespace skein::sweep {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void onStopSignal(int sig) { g_stop_signal = sig; }

// The last non-empty line of a file (a child's error), at most 300 characters.
std::string lastLine(const fs::path& p) {
  std::string text = slurp(p);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  const auto nl = text.rfind('\n');
  std::string line = nl == std::string::npos ? text : text.substr(nl + 1);
  const auto cr = line.rfind('\r');  // the last state of a progress line
  if (cr != std::string::npos) line = line.substr(cr + 1);
  return line.size() > 300 ? line.substr(0, 300) + "..." : line;
}

}  // namespace

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
}

void installStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the wait for a run returns on the signal
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

Sweep::Sweep(const Options& opt, std::string base_yaml)
    : opt_(opt), base_yaml_(std::move(base_yaml)), out_(opt.out_dir), csv_path_(out_ / "sweep.csv"),
      total_(opt.s.seed_to - opt.s.seed_from + 1), progress_("skein-sweep", opt.quiet, "run") {}

bool Sweep::run() {
  csv_.open(csv_path_, std::ios::binary | std::ios::trunc);
  if (!csv_) throw std::runtime_error("cannot write " + csv_path_.string());
  csv_ << csvHeader() << std::flush;
  std::uint64_t launched = 0;
  bool forwarded = false;
  while (true) {
    while (!g_stop_signal && running_.size() < static_cast<std::size_t>(opt_.s.jobs) && launched < total_)
      launch(opt_.s.seed_from + launched++);
    if (g_stop_signal && !forwarded) {
      // Ctrl-C reached the children too; a SIGTERM sent to us alone is passed on.
      for (const auto& [pid, run] : running_) run.sim.signal(SIGTERM);
      forwarded = true;
    }
    if (running_.empty()) break;
    const pid_t pid = process::waitForAnyExit();
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    const auto it = running_.find(pid);
    if (it == running_.end()) {
      ::waitpid(pid, nullptr, 0);  // not a run's: reaped, or it would be named again
      continue;
    }
    Run run = std::move(it->second);
    running_.erase(it);
    finish(run, run.sim.wait().code());
  }
  progress_.finish();
  return !g_stop_signal;
}

void Sweep::rewriteCsvSorted() {
  csv_.close();
  std::sort(rows_.begin(), rows_.end(), [](const RunRow& a, const RunRow& b) { return a.seed < b.seed; });
  std::string text = csvHeader();
  for (const RunRow& r : rows_) text += csvRow(r);
  writeAtomically(csv_path_, text);
}

std::string Sweep::note() const {
  std::size_t failed = 0, unsafe = 0;
  for (const RunRow& r : rows_) {
    failed += !r.completed;
    unsafe += r.unsafe();
  }
  return std::to_string(failed) + " failed, " + std::to_string(unsafe) + " unsafe";
}

// Streams the run's row to sweep.csv and deletes its folder unless it is to be kept.
void Sweep::record(RunRow row, const fs::path& dir) {
  row.kept = opt_.keep_runs || !row.completed || row.unsafe();
  std::error_code ec;
  if (!row.kept) fs::remove_all(dir, ec);
  csv_ << csvRow(row) << std::flush;
  rows_.push_back(std::move(row));
  progress_.update(static_cast<std::int64_t>(rows_.size()), static_cast<std::int64_t>(total_), note());
}

void Sweep::familyArgs(std::uint64_t seed, const fs::path& dir, std::vector<std::string>& args) {
  const FamilyDraw d =
      drawFamily(parseScenario(base_yaml_, opt_.s.scenario_path), parseFamily(opt_.s.family), seed);
  writeAtomically(dir / "scenario.yaml", familyScenarioYaml(base_yaml_, opt_.s.scenario_path, d));
  args.push_back((dir / "scenario.yaml").string());
  if (d.map_update) {
    const std::string map = "obstacles_at_" + std::to_string(d.map_update->step) + ".yaml";
    writeAtomically(dir / map, familyMapYaml(d));
    args.insert(args.end(), {"--obstacles-at", std::to_string(d.map_update->step) + ":" + (dir / map).string()});
  }
}

bool Sweep::scenarioArgs(std::uint64_t seed, const fs::path& dir, std::vector<std::string>& args) {
  if (opt_.s.generate.empty() && opt_.s.family.empty()) {
    args.insert(args.end(), {opt_.s.scenario_path, "--random-init", std::to_string(seed)});
    return true;
  }
  try {
    if (!opt_.s.family.empty()) {
      familyArgs(seed, dir, args);
      return true;
    }
    GeneratorOptions g;
    g.uavs = opt_.s.generate_uavs;
    g.layout = parseFormationLayout(opt_.s.generate);
    g.seed = seed;
    writeAtomically(dir / "scenario.yaml", generateScenario(base_yaml_, opt_.s.scenario_path, g).yaml);
  } catch (const std::exception& e) {
    std::ofstream(dir / "sim.log") << "skein-sweep: generating the scenario of seed " << seed << ": " << e.what()
                                   << "\n";
    RunRow row;
    row.seed = seed;
    row.exit_code = kExitBadInput;
    row.error = std::string("scenario not generated: ") + e.what();
    record(std::move(row), dir);
    return false;
  }
  args.push_back((dir / "scenario.yaml").string());
  return true;
}

void Sweep::launch(std::uint64_t seed) {
  const fs::path dir = out_ / "runs" / std::to_string(seed);
  std::error_code ec;
  fs::remove_all(dir, ec);  // nothing of an earlier sweep is read as this run's
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());

  std::vector<std::string> args = {opt_.s.sim_path, "--scenario"};
  if (!scenarioArgs(seed, dir, args)) return;
  args.insert(args.end(), {"--out", dir.string(), "--no-plots", "--quiet"});
  if (!opt_.s.qos_path.empty()) args.insert(args.end(), {"--qos", opt_.s.qos_path});
  if (!opt_.s.avoidance.empty()) args.insert(args.end(), {"--avoidance", opt_.s.avoidance});
  if (!opt_.s.disturbance.empty()) args.insert(args.end(), {"--disturbance", opt_.s.disturbance});
  if (opt_.s.delay_seed) args.insert(args.end(), {"--delay-seed", std::to_string(*opt_.s.delay_seed)});

  process::SpawnOptions o;
  o.output_file = (dir / "sim.log").string();
  Run run{seed, dir, std::chrono::steady_clock::now(), {}};
  try {
    run.sim = process::spawn(args, o);
  } catch (const process::SpawnError& e) {
    RunRow row;
    row.seed = seed;
    row.exit_code = 127;
    row.error = "cannot start " + opt_.s.sim_path + ": " + std::strerror(e.error);
    record(std::move(row), dir);
    return;
  }
  const pid_t pid = run.sim.pid();
  running_.emplace(pid, std::move(run));
}

void Sweep::finish(const Run& run, int exit_code) {
  std::error_code ec;
  if (g_stop_signal && exit_code != 0) {  // stopped by the interruption: not a failed run
    fs::remove_all(run.dir, ec);
    return;
  }
  RunRow row;
  row.seed = run.seed;
  row.exit_code = exit_code;
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run.start).count();
  const fs::path summary = run.dir / "summary.json";
  if (exit_code != 0) {
    const std::string why = lastLine(run.dir / "sim.log");
    row.error = (exit_code > 128 ? "killed by signal " + std::to_string(exit_code - 128)
                                 : "skein-sim exited with " + std::to_string(exit_code)) +
                (why.empty() ? "" : ": " + why);
  } else {
    try {
      std::ifstream in(summary, std::ios::binary);
      if (!in) throw std::runtime_error("no summary.json");
      readSummary(nlohmann::json::parse(in), row);
    } catch (const std::exception& e) {
      row.completed = false;
      row.error = std::string("summary not read: ") + e.what();
    }
  }
  record(std::move(row), run.dir);
}

}  // namespace skein::sweep
