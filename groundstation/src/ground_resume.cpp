#include "ground_resume.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "skein/dds/convert.hpp"
#include "skein/results/run_resume.hpp"

namespace skein::ground {

namespace fs = std::filesystem;

namespace {

// The scenario file's text, fingerprinted (FNV-1a): a resume must fly the run that was started.
std::string fingerprint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t h = 1469598103934665603ull;
  for (char c; in.get(c);) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

}  // namespace

nlohmann::json resumeSettings(const GroundOptions& opt, const std::string& clock) {
  nlohmann::json updates = nlohmann::json::array();
  for (const ObstacleUpdate& u : opt.obstacle_updates)
    updates.push_back(std::to_string(u.step) + ":" + fs::absolute(u.file).string());
  return {{"scenario", fs::absolute(opt.scenario_path).string()},
          {"scenario_fnv1a", fingerprint(opt.scenario_path)},
          {"clock", clock},
          {"time_scale", opt.time_scale},
          {"qos", opt.qos_file},
          {"dds", opt.dds_file},
          {"domain", opt.domain},
          {"spawn", opt.spawn},
          {"step_timeout_s", opt.step_timeout_s},
          {"plan_timeout_s", opt.plan_timeout_s},
          {"heartbeat_timeout_s", opt.heartbeat_timeout_s},
          {"rejoin_timeout_s", opt.rejoin_timeout_s},
          {"plan_exchange", dds::planExchangeName(opt.plan_exchange)},
          {"delay_seed", opt.delay_seed ? nlohmann::json(*opt.delay_seed) : nlohmann::json(nullptr)},
          {"obstacles_at", updates}};
}

void applyResumeSettings(const nlohmann::json& status, const std::string& dir, GroundOptions& opt,
                         std::string& clock, std::string& plan_exchange, std::vector<std::string>& obstacles_at) {
  const std::string file = (fs::path(dir) / "run_status.json").string();
  const nlohmann::json& r = status["resume"];
  const std::string run_id = status["run_id"];
  if (opt.run_id && std::to_string(*opt.run_id) != run_id)
    throw ResumeError(file + ": the run in " + dir + " is run " + run_id + ", not run " +
                      std::to_string(*opt.run_id) + " (--run-id)");
  try {
    // --spawn: its agents died with their ground station (PR_SET_PDEATHSIG); this one starts
    // them again, to rejoin from log.csv's last rows.
    opt.spawn = r.at("spawn").get<bool>();
    clock = r.at("clock").get<std::string>();
    if (clock != "lockstep" && clock != "realtime") throw ResumeError(file + ": \"clock\": '" + clock + "'");
    // Realtime: the agents fly on the lost one's clock; without it, they never started.
    if (clock == "realtime" && !(status.contains("start_time_ns") && status["start_time_ns"].is_number_integer()))
      throw ResumeError(file + ": a realtime run without \"start_time_ns\" (step 0's time): it was lost before "
                               "its clock started, nothing flew yet");
    opt.scenario_path = r.at("scenario").get<std::string>();
    if (fingerprint(opt.scenario_path) != r.at("scenario_fnv1a").get<std::string>())
      throw ResumeError(file + ": the scenario " + opt.scenario_path + " changed since the run started (or is gone)");
    opt.out_dir = dir;
    opt.time_scale = r.at("time_scale").get<double>();
    opt.qos_file = r.at("qos").get<std::string>();
    opt.dds_file = r.at("dds").get<std::string>();
    opt.domain = r.at("domain").get<int>();
    opt.step_timeout_s = r.at("step_timeout_s").get<double>();
    opt.plan_timeout_s = r.at("plan_timeout_s").get<double>();
    opt.heartbeat_timeout_s = r.at("heartbeat_timeout_s").get<double>();
    opt.rejoin_timeout_s = r.value("rejoin_timeout_s", opt.rejoin_timeout_s);  // older files: the default
    plan_exchange = r.at("plan_exchange").get<std::string>();
    if (!r.at("delay_seed").is_null()) opt.delay_seed = r.at("delay_seed").get<std::uint64_t>();
    obstacles_at = r.at("obstacles_at").get<std::vector<std::string>>();
    opt.run_id = std::stoull(run_id);
  } catch (const nlohmann::json::exception& e) {
    throw ResumeError(file + ": \"resume\": " + e.what());
  } catch (const std::logic_error& e) {  // stoull
    throw ResumeError(file + ": run_id '" + run_id + "': not a run id");
  }
}

}  // namespace skein::ground
