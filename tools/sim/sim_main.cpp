// skein-sim: runs a scenario in one process, every UAV its own controller, plans exchanged only
// through the delay model (the reference for the distributed runs).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>

#include "skein/process/cli.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/results/plots.hpp"
#include "skein/results/run_files.hpp"
#include "skein/results/run_output.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/eval/simulation.hpp"
#ifdef SKEIN_HAVE_DDS
#include "skein/dds/profiles.hpp"
#endif

namespace {

// The scenario with --avoidance and --random-init applied. Throws on a bad file or override.
skein::Scenario loadScenario(const std::string& path, const std::string& avoidance,
                             const std::optional<std::uint64_t>& random_init,
                             const std::string& disturbance) {
  skein::Scenario scenario = skein::loadScenario(path);
  if (!disturbance.empty())
    scenario.disturbance = skein::parseDisturbanceSection(disturbance, scenario.seed, "--disturbance");
  if (!avoidance.empty()) {
    scenario.controller.avoidance = avoidance == "paper" ? skein::AvoidanceMode::kPaper : skein::AvoidanceMode::kSafe;
    const std::string bad = skein::validate(scenario.controller);
    if (!bad.empty()) throw skein::ScenarioError(path + ": with --avoidance " + avoidance + ": " + bad);
  }
  if (random_init) {
    const auto states = skein::drawInitialStates(scenario, *random_init);
    for (std::size_t i = 0; i < states.size(); ++i) scenario.uavs[i].initial = states[i];
    spdlog::info("initial states drawn with seed {}", *random_init);
  } else {
    for (const std::string& w : scenario.warnings) spdlog::warn("{}", w);  // the file's start
  }
  for (const std::string& w : scenario.formation_warnings) spdlog::warn("{}", w);
  return scenario;
}

// --qos: the delay model and profile name as skein-agent reads them. False: logged.
bool delayFromQos(const std::string& qos_file, skein::DelayModelParams& delay,
                  std::optional<std::string>& qos_profile) {
#ifdef SKEIN_HAVE_DDS
  try {
    delay = skein::dds::delayModelFromQosFile(qos_file);
    qos_profile = skein::dds::profileName(qos_file);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return false;
  }
  return true;
#else
  (void)delay;
  (void)qos_profile;
  spdlog::error("--qos {}: this skein-sim was built without Fast DDS (SKEIN_WITH_DDS=OFF)", qos_file);
  return false;
#endif
}

// Flies the run, log.csv streamed a step at a time and run_status.json kept current; then
// summary.json (and the result table), the final run_status.json, the figures. Returns the exit
// code: kExitOutputFailed, the message naming the file and the reason, when a file cannot be
// written (the run stops there).
int flyAndWrite(const std::string& out_dir, const skein::Scenario& scenario, const skein::DelayModelParams& delay,
                skein::RunInfo info, bool quiet, bool no_plots) {
  const auto t0 = std::chrono::steady_clock::now();
  skein::InProcessSimulation sim(scenario, delay, info.obstacle_updates);
  std::vector<int> roster;
  for (const skein::UavSpec& u : scenario.uavs) roster.push_back(u.id);
  const nlohmann::json base = {{"mode", "inprocess"}, {"clock", "lockstep"}};
  skein::RunStatusFile status(out_dir, base, sim.steps());
  std::int64_t steps_logged = 0;
  try {
    skein::RunLogWriter log(out_dir, roster);
    status.progress("running", 0);
    skein::ProgressLine progress("skein-sim", quiet);
    while (!sim.done()) {
      const std::size_t before = sim.records().size();
      sim.step();
      for (std::size_t i = before; i < sim.records().size(); ++i) log.add(sim.records()[i]);
      log.writeSteps(sim.currentStep());
      steps_logged = log.stepsWritten();
      status.progress("running", steps_logged);
      progress.update(sim.currentStep(), sim.steps());
    }
    progress.finish();
    info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& uav : sim.uavs()) info.plans_lost[uav->id()] = uav->counters().dropped_plans;
    const auto summary = skein::writeSummary(out_dir, scenario, sim.records(), info);
    status.finish({{"exit_code", skein::kExitOk}, {"reason", "mission complete"}}, true, steps_logged);
    if (!quiet) std::printf("%s", skein::formatResultTable(summary).c_str());
  } catch (const skein::OutputError& e) {
    spdlog::error("{}", e.what());
    try {  // the file that failed may be another one than run_status.json
      status.finish({{"exit_code", skein::kExitOutputFailed}, {"reason", e.what()}, {"output_error", e.what()}},
                    false, steps_logged);
    } catch (const skein::OutputError&) {
    }
    return skein::kExitOutputFailed;
  }
  if (!no_plots) {
    skein::PlotOptions popt;
    popt.quiet = quiet;
    popt.scenario = &scenario;
    skein::makeRunArtifacts(out_dir, popt);
  }
  spdlog::info("results in {}/ (log.csv, summary.json, run_status.json{})", out_dir,
               no_plots ? "" : ", report.md, plots/");
  return skein::kExitOk;
}

// The run's communication model: the --qos file's, else the scenario's (in `delay`), with
// --delay-seed's seed; checked at the scenario's period. False: logged.
bool communicationModel(const std::string& qos_file, const std::optional<std::uint64_t>& delay_seed,
                        double dt_s, skein::DelayModelParams& delay, std::optional<std::string>& qos_profile) {
  if (!qos_file.empty() && !delayFromQos(qos_file, delay, qos_profile)) return false;
  if (delay_seed) delay.seed = *delay_seed;
  if (const std::string bad = skein::delayModelProblem(delay, dt_s); !bad.empty()) {
    spdlog::error("{}{}", qos_file.empty() ? "" : "--qos " + qos_file + ": ", bad);
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skein-sim: run a Skein scenario in one process (in-process reference simulator)"};
  std::string scenario_path, out_dir, qos_file;
  std::optional<std::uint64_t> random_init, delay_seed;
  std::vector<std::string> updates;
  bool quiet = false, no_plots = false;
  app.add_option("--scenario", scenario_path, "Scenario YAML file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "Output folder (log.csv, summary.json, run_status.json)")->required();
  app.add_option("--random-init", random_init,
                 "Replace the initial states by a seeded random draw (scenario's random_init box)");
  std::string avoidance;
  app.add_option("--avoidance", avoidance,
                 "Override the scenario's controller.avoidance: safe (hard separation and clearance, "
                 "the default) or paper (the paper's soft penalties, (3.3)-(3.8))")
      ->check(CLI::IsMember({"safe", "paper"}));
  std::string disturbance;
  app.add_option("--disturbance", disturbance,
                 "Replace the scenario's disturbance section by this YAML flow map, e.g. "
                 "'{wind_mps: 15, wind_from_deg: 270, turbulence: light}' (docs/scenarios.md)");
  app.add_option("--delay-seed", delay_seed, "Seed of the delay model (default: the scenario's delay.seed)");
  app.add_option("--qos", qos_file,
                 "QoS profile file of the communication model (its delay_model properties), read "
                 "exactly as skein-agent reads it (default: the scenario's delay)");
  app.add_option("--obstacles-at", updates,
                 "STEP:FILE: from step STEP on, the obstacle map is FILE's `obstacles:` (repeatable), as "
                 "skein-ground publishes it");
  app.add_flag("--quiet,-q", quiet, "Only print errors");
  app.add_flag("--no-plots", no_plots, "Skip the figures and report.md (default: make them)");
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;
  if (quiet) spdlog::set_level(spdlog::level::warn);
  std::signal(SIGXFSZ, SIG_IGN);  // a file size limit reads as a write error naming the file

  skein::Scenario scenario;
  skein::RunInfo info;
  try {
    scenario = loadScenario(scenario_path, avoidance, random_init, disturbance);
    for (const std::string& u : updates)
      info.obstacle_updates.push_back(skein::parseObstacleUpdate(u, scenario.steps()));
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return skein::kExitBadInput;
  }
  skein::DelayModelParams delay = scenario.delay;
  if (!communicationModel(qos_file, delay_seed, scenario.controller.dt_s, delay, info.qos_profile))
    return skein::kExitBadInput;

  try {
    skein::checkOutputFolder(out_dir);  // before anything flies
  } catch (const skein::OutputError& e) {
    spdlog::error("--out: {}", e.what());
    return skein::kExitBadInput;
  }
  spdlog::info("scenario '{}' ({}): {} UAVs, {} steps of {} s, avoidance {}, communication {}",
               scenario.name, scenario_path, scenario.uavs.size(), scenario.steps(),
               scenario.dt_s, skein::toString(scenario.controller.avoidance), skein::describeDelayModel(delay));
  return flyAndWrite(out_dir, scenario, delay, info, quiet, no_plots);
}
