#pragma once
// skein-ground --resume DIR: the settings a run was started with, kept in its run_status.json
// ("resume"), and a restarted ground station's options made from them. Agents started by hand
// kept flying (lockstep: holding; realtime: by the clock); agents spawned by the lost ground
// station died with it and are spawned again (they rejoin from log.csv's last rows).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ground_station.hpp"

namespace skein::ground {

// The options that make the run, as run_status.json "resume" keeps them (paths absolute).
nlohmann::json resumeSettings(const GroundOptions& opt, const std::string& clock);

// `status` (readResumableStatus) into `opt`, `clock` and `plan_exchange`; out_dir is `dir`.
// --run-id, if given, must be the run's. Throws ResumeError naming the file and why not.
void applyResumeSettings(const nlohmann::json& status, const std::string& dir, GroundOptions& opt,
                         std::string& clock, std::string& plan_exchange, std::vector<std::string>& obstacles_at);

}  // namespace skein::ground
