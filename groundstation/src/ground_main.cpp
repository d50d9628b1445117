// skein-ground: the ground station of a distributed run (Fast DDS). Publishes the mission, the
// obstacle map, the reference each step and, in lockstep, the tick; collects every UAV's
// telemetry; writes DIR/log.csv and DIR/summary.json with skein-sim's schema ("mode": "dds"), and
// DIR/run_status.json (completed, lost ids, timings). With --spawn it is also the local harness.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>

#include "skein/process/cli.hpp"
#include "skein/dds/allocator.hpp"
#include "ground_resume.hpp"
#include "ground_spawn.hpp"
#include "ground_station.hpp"
#include "skein/dds/participant.hpp"
#include "skein/dds/paths.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/security.hpp"
#include "skein/dds/signals.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/scenario/obstacle_schedule.hpp"
#include "skein/results/plots.hpp"
#include "skein/results/run_files.hpp"
#include "skein/results/run_output.hpp"
#include "skein/results/run_resume.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_ranges.hpp"

namespace {

using skein::kExitBadInput;
using skein::kExitOk;
using skein::kExitOutputFailed;
using skein::kExitRunFailed;

// The distributed run's timings (run_status.json and summary.json "dds").
nlohmann::json timings(const skein::ground::GroundResult& r) {
  return {{"startup_s", r.startup_s},
          {"steps_wall_s", r.steps_s},
          {"step_latency_us", {{"p50", r.step_latency_p50_us}, {"p99", r.step_latency_p99_us},
                               {"max", r.step_latency_max_us}}},
          {"delivery_latency_us", {{"p50", r.delivery_p50_us}, {"p99", r.delivery_p99_us},
                                   {"max", r.delivery_max_us}, {"samples", r.delivery_samples},
                                   {"agents", r.delivery_agents}}}};
}

// The final run_status.json: the outcome over the in-progress document (state, steps in log.csv).
void writeStatus(const std::string& dir, const skein::ground::GroundResult& r, const std::string& clock,
                 std::int64_t steps) {
  nlohmann::json j;
  j["exit_code"] = r.exit_code;
  j["reason"] = r.reason;
  j["output_error"] = r.output_error.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.output_error);
  j["mode"] = "dds";
  j["clock"] = clock;
  j["plan_exchange"] = r.plan_exchange;
  j["lost_ids"] = r.lost_ids;
  j["missing_ids"] = r.missing_ids;
  j["startup_s"] = r.startup_s;
  j["steps_s"] = r.steps_s;
  j["timings"] = timings(r);
  j["telemetry_rows"] = r.records.size();
  j["ground_invalid_samples"] = r.invalid_samples;
  j["ground_invalid_by_source"] = r.invalid_by_source;
  j["run_id"] = r.run_id;
  j["mission_id"] = r.mission_id;
  if (r.start_time_ns > 0) j["start_time_ns"] = r.start_time_ns;  // realtime
  j["ground_outages"] = r.ground_outages;  // --resume
  j["agents"] = r.agents;
  j["refused_claims"] = r.refused_claims;
  j["rejected_writers"] = r.rejected_writers;
  j["ground_participant"] = r.ground_participant;
  j["outages"] = r.outages;
  j["held_slots"] = r.held_slots;
  skein::RunStatusFile(dir, nlohmann::json::object(), steps).finish(j, r.completed, r.steps_logged);
}

// The command line, parsed.
struct Cli {
  skein::ground::GroundOptions opt;
  std::string clock = "lockstep";
  std::vector<std::string> updates;  // --obstacles-at, as given
  bool no_plots = false;
  std::string resume_dir;  // --resume DIR
};

void addOptions(CLI::App& app, Cli& cli, std::string& plan_exchange) {
  skein::ground::GroundOptions& opt = cli.opt;
  app.add_option("--scenario", opt.scenario_path, "Scenario YAML file (required but with --resume)")
      ->check(CLI::ExistingFile);
  app.add_option("--out", opt.out_dir,
                 "Output folder (log.csv, summary.json, run_status.json; required but with --resume)");
  app.add_option("--clock", cli.clock, "lockstep (deterministic, as fast as possible) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--time-scale", opt.time_scale, "realtime: simulated seconds per wall second (default 1)")
      ->check(CLI::Range(1e-3, 1e4));
  app.add_option("--qos", opt.qos_file, "QoS profile file: the communication model (default: the scenario's delay: section, as skein-sim)");
  app.add_option("--dds", opt.dds_file, "Fast DDS participant profile file (default deploy/dds/loopback.xml)");
  app.add_option("--domain", opt.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 231));
  app.add_option("--security", opt.security_dir,
                 "DIR: DDS Security (authentication, access control, encryption) with the ground "
                 "station's files from deploy/security/make_keys.sh (OUTDIR/ground); --spawn gives each "
                 "agent OUTDIR/uav<id>. Default: unsecured")
      ->check(CLI::ExistingDirectory);
  app.add_flag("--spawn", opt.spawn, "Start the scenario's agents as child processes (local harness)");
  app.add_option("--timeout-s", opt.timeout_s, "Seconds for every agent to appear and be ready (default 30)")
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--step-timeout-s", opt.step_timeout_s,
                 "Seconds without a UAV's telemetry after which it is lost (default 10)")
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--plan-timeout-s", opt.plan_timeout_s,
                 "lockstep: longest wait of an agent for a neighbour's plan (default 2)")
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--heartbeat-timeout-s", opt.heartbeat_timeout_s,
                 "Seconds without a sign of life after which an agent (or, for the agents, the ground "
                 "station) is lost (default 3)")
      ->check(CLI::Range(0.5, 3600.0));
  app.add_option("--rejoin-timeout-s", opt.rejoin_timeout_s,
                 "Seconds a lost UAV is waited for to rejoin (an agent of its id restarted: it resumes "
                 "from the UAV's last telemetry) before the run fails naming it; 0: a lost UAV ends the "
                 "run at once (default 10)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--plan-exchange", plan_exchange,
                 "How the UAVs' plans travel: direct (every agent to every other one, skein_plan) or "
                 "relayed (in the telemetry to the ground station and on in the next tick: 2N instead "
                 "of N(N-1) deliveries a step; lockstep only). Default: relayed in lockstep, direct in "
                 "realtime")
      ->check(CLI::IsMember({"direct", "relayed"}));
  app.add_option("--delay-seed", opt.delay_seed, "Seed of the delay model (default: the QoS profile's)");
  app.add_option("--run-id", opt.run_id,
                 "The run's id (a positive 64-bit integer; default random): agents started by hand with "
                 "the same --run-id join only this run. Refused if another ground station holds it")
      ->check(CLI::Range(std::uint64_t{1}, std::numeric_limits<std::uint64_t>::max()));
  app.add_option("--obstacles-at", cli.updates,
                 "STEP:FILE: from step STEP on, the obstacle map is FILE's `obstacles:` (repeatable)");
  app.add_flag("--no-plots", cli.no_plots, "Skip the figures and report.md (default: make them)");
  app.add_flag("--quiet,-q", opt.quiet, "Only print warnings, errors and the result table");
}

// --resume DIR: the options that make the run come from the run, so it excludes them.
void addResumeOption(CLI::App& app, Cli& cli) {
  CLI::Option* resume =
      app.add_option("--resume", cli.resume_dir,
                     "DIR: go on with the run of a ground station that was lost (killed) mid-run: DIR is its "
                     "--out; the run's settings come from DIR/run_status.json, its steps so far from "
                     "DIR/log.csv. Agents started by hand with --ground-timeout-s kept flying (lockstep: "
                     "they hold; realtime: they fly on by the clock) and resume on this one's ticks; a "
                     "--spawn run's agents are started again and rejoin from log.csv's last rows. Refused "
                     "(exit 7) for a run that is complete or ended, or of another --run-id");
  for (const char* name : {"--scenario", "--out", "--clock", "--time-scale", "--qos", "--dds", "--domain", "--spawn",
                           "--step-timeout-s", "--plan-timeout-s", "--heartbeat-timeout-s", "--rejoin-timeout-s",
                           "--plan-exchange",
                           "--delay-seed", "--obstacles-at"})
    resume->excludes(app.get_option(name));
}

// The scenario, the obstacle updates and the profile files (absolute, checked). False: logged.
bool loadInputs(Cli& cli, skein::Scenario& scenario) {
  skein::ground::GroundOptions& opt = cli.opt;
  try {
    scenario = skein::loadScenario(opt.scenario_path);
    for (const std::string& w : scenario.warnings) spdlog::warn("{}", w);
    for (const std::string& w : scenario.formation_warnings) spdlog::warn("{}", w);
    for (const std::string& u : cli.updates) opt.obstacle_updates.push_back(skein::parseObstacleUpdate(u, scenario.steps()));
    std::stable_sort(opt.obstacle_updates.begin(), opt.obstacle_updates.end(),
                     [](const auto& a, const auto& b) { return a.step < b.step; });
    if (opt.dds_file.empty()) opt.dds_file = skein::dds::findDeployFile("dds/loopback.xml");
    // Children get absolute paths: they may not share our working directory's meaning.
    opt.dds_file = std::filesystem::absolute(opt.dds_file).string();
    skein::dds::loadProfileFile(opt.dds_file, "--dds");
    skein::dds::participantQosFromProfile(opt.dds_file);  // before any agent is spawned
    if (opt.qos_file.empty()) {  // the scenario's delay: section, as skein-sim takes it
      skein::dds::loadEndpointsOnly();
    } else {
      opt.qos_file = std::filesystem::absolute(opt.qos_file).string();
      skein::dds::loadQosFiles(opt.qos_file);
      skein::dds::checkQosProfiles(opt.qos_file);
      const std::string bad = skein::delayModelProblem(skein::dds::delayModelFromQosFile(opt.qos_file),
                                                       scenario.controller.dt_s);
      if (!bad.empty()) throw std::invalid_argument("--qos " + opt.qos_file + ": " + bad);
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return false;
  }
  return true;
}

// The run itself; the exit code when it could not be carried out.
std::optional<int> runStation(const Cli& cli, const skein::Scenario& scenario, skein::dds::Wakeup& wakeup,
                              skein::dds::SignalWatcher& signals, skein::ground::GroundResult& result) {
  skein::ground::AgentProcesses children;  // stops and reaps the agents on every way out
  try {
    skein::ground::GroundStation station(cli.opt, scenario, wakeup, signals, cli.opt.spawn ? &children : nullptr);
    result = station.run();
  } catch (const skein::dds::DdsError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const skein::OutputError& e) {  // log.csv or run_status.json, before anything flew
    result.reason = result.output_error = e.what();
    result.exit_code = kExitOutputFailed;
    return std::nullopt;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRunFailed;
  }
  return std::nullopt;
}

// summary.json (and the result table), the final run_status.json, the figures; the closing line.
// (log.csv was streamed during the run.) A summary that cannot be written is in run_status.json.
void writeOutputs(const Cli& cli, const skein::Scenario& scenario, skein::ground::GroundResult& result) {
  const skein::ground::GroundOptions& opt = cli.opt;
  skein::RunInfo info;
  info.mode = "dds";
  info.clock = cli.clock;
  if (!opt.qos_file.empty()) info.qos_profile = skein::dds::profileName(opt.qos_file);  // else the scenario's
  info.wall_s = result.steps_s;
  info.obstacle_updates = opt.obstacle_updates;
  for (const auto& [id, c] : result.agents.items())  // the agents' counters, as last reported
    if (c.contains("dropped_plans")) info.plans_lost[std::stoi(id)] = c["dropped_plans"].get<std::int64_t>();
  if (!result.records.empty() || result.completed) {
    nlohmann::json dds = timings(result);
    dds["plan_exchange"] = result.plan_exchange;
    nlohmann::json extra = {{"dds", dds}};
    if (!result.ground_outages.empty()) extra["ground_outages"] = result.ground_outages;  // --resume
    try {
      extra["outages"] = result.outages;  // agents lost and rejoined
      extra["held_slots"] = result.held_slots;  // realtime: slots held while telemetry lagged
      const auto summary = skein::writeSummary(opt.out_dir, scenario, result.records, info, extra);
      if (result.completed) {
        std::printf("%s", skein::formatResultTable(summary).c_str());
        std::fflush(stdout);
      }
    } catch (const skein::OutputError& e) {
      result.reason = result.output_error = e.what();
      result.exit_code = kExitOutputFailed;
      result.completed = false;
    }
  }
  writeStatus(opt.out_dir, result, cli.clock, scenario.steps());
  if (result.completed && !cli.no_plots) {
    skein::PlotOptions popt;
    popt.quiet = opt.quiet;
    popt.scenario = &scenario;
    skein::makeRunArtifacts(opt.out_dir, popt);
  }
  if (result.completed) {
    spdlog::info("start-up {:.2f} s, {} steps in {:.2f} s ({:.2f} ms/step); results in {}/ (log.csv, "
                 "summary.json, run_status.json{})",
                 result.startup_s, scenario.steps(), result.steps_s,
                 1e3 * result.steps_s / std::max(1, scenario.steps()), opt.out_dir,
                 cli.no_plots ? "" : ", report.md, plots/");
  } else {
    spdlog::error("run not completed: {}{}", result.reason,
                  result.lost_ids.empty() ? std::string()
                                          : fmt::format(" (lost UAV ids: {})", fmt::join(result.lost_ids, ", ")));
  }
}

// --resume DIR: the run's settings from DIR/run_status.json. The exit code when refused.
std::optional<int> takeResumeSettings(Cli& cli, std::string& plan_exchange, nlohmann::json& status) {
  if (cli.resume_dir.empty()) {
    if (!cli.opt.scenario_path.empty() && !cli.opt.out_dir.empty()) return std::nullopt;
    spdlog::error("--scenario and --out are required (but with --resume DIR)");
    return kExitBadInput;
  }
  try {
    status = skein::readResumableStatus(cli.resume_dir);
    skein::ground::applyResumeSettings(status, cli.resume_dir, cli.opt, cli.clock, plan_exchange, cli.updates);
  } catch (const skein::ResumeError& e) {
    spdlog::error("--resume: {}", e.what());
    return skein::kExitResumeRefused;
  }
  return std::nullopt;
}

// --resume DIR: the steps of DIR/log.csv. The exit code when refused.
std::optional<int> resumeLog(Cli& cli, const skein::Scenario& scenario, const nlohmann::json& status) {
  if (cli.resume_dir.empty()) return std::nullopt;
  std::vector<int> roster;
  for (const skein::UavSpec& u : scenario.uavs) roster.push_back(u.id);
  try {
    // A realtime log has gaps: rows lost in agents' outages or while no ground station listened.
    skein::LoggedSteps logged = skein::readLoggedSteps(cli.resume_dir, roster, cli.opt.realtime);
    skein::ground::GroundOptions::Resume r;
    r.mission_id = status.value("mission_id", std::string());
    r.steps_logged = logged.steps;
    r.log_bytes = logged.bytes;
    r.records = std::move(logged.records);
    r.lost_unix_s = logged.last_write_unix_s;
    if (status.contains("ground_outages") && status["ground_outages"].is_array()) r.outages = status["ground_outages"];
    r.respawn = cli.opt.spawn;
    if (cli.opt.realtime) r.start_time_ns = status.at("start_time_ns").get<std::int64_t>();  // checked
    spdlog::info("resuming run {} from {}: {} of {} steps in log.csv", status["run_id"].get<std::string>(),
                 cli.resume_dir, r.steps_logged, scenario.steps());
    cli.opt.resume = std::move(r);
  } catch (const skein::ResumeError& e) {
    spdlog::error("--resume: {}", e.what());
    return skein::kExitResumeRefused;
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  const bool heap_kept = skein::dds::keepFreedHeapMemory();  // before the first allocation worth keeping
  CLI::App app{"skein-ground: the ground station of a distributed Skein run (Fast DDS)"};
  Cli cli;
  std::string plan_exchange;
  addOptions(app, cli, plan_exchange);
  addResumeOption(app, cli);
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] ground: %v");
  nlohmann::json resumed_status;
  if (const std::optional<int> code = takeResumeSettings(cli, plan_exchange, resumed_status)) return *code;
  skein::ground::GroundOptions& opt = cli.opt;
  opt.realtime = cli.clock == "realtime";
  if (opt.quiet) spdlog::set_level(spdlog::level::warn);
  if (!heap_kept) spdlog::warn("glibc refused the heap settings (mallopt): freed memory goes back to the kernel every step");
  if (opt.security_dir.empty()) spdlog::warn("{}", skein::dds::kUnsecuredNotice);
  if (plan_exchange.empty()) plan_exchange = opt.realtime ? "direct" : "relayed";
  if (plan_exchange == "relayed" && opt.realtime) {
    spdlog::error("--plan-exchange relayed needs --clock lockstep (the ticks carry the plans); "
                  "realtime runs exchange plans directly");
    return kExitBadInput;
  }
  opt.plan_exchange = plan_exchange == "relayed" ? skein::dds::PlanExchange::kRelayed
                                                 : skein::dds::PlanExchange::kDirect;

  // A file size limit reads as a write error naming the file (EFBIG), not as a kill.
  std::signal(SIGXFSZ, SIG_IGN);
  // Before any other thread exists: signals (and child exits) go to one watcher thread.
  skein::dds::Wakeup wakeup;
  skein::dds::SignalWatcher signals(wakeup, opt.spawn);

  skein::Scenario scenario;
  if (!loadInputs(cli, scenario)) return kExitBadInput;
  if (const std::optional<int> code = resumeLog(cli, scenario, resumed_status)) return *code;
  opt.resume_settings = skein::ground::resumeSettings(opt, cli.clock);
  try {
    skein::checkOutputFolder(opt.out_dir);  // before anything flies
  } catch (const skein::OutputError& e) {
    spdlog::error("--out: {}", e.what());
    return kExitBadInput;
  }
  skein::ground::GroundResult result;
  if (const std::optional<int> code = runStation(cli, scenario, wakeup, signals, result)) return *code;
  try {
    writeOutputs(cli, scenario, result);
  } catch (const skein::OutputError& e) {
    spdlog::error("{}", e.what());
    return kExitOutputFailed;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRunFailed;
  }
  if (!result.output_error.empty()) return kExitOutputFailed;
  return result.exit_code;
}
