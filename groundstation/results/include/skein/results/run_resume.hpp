#pragma once
// What a lost ground station left in its --out folder, read back for skein-ground --resume DIR:
// run_status.json (the run's identity and settings, still "starting" or "running") and log.csv
// (streamed a whole step at a time: its rows, the steps they complete, where they end). A folder
// that cannot be resumed is refused with the file and the reason.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/uav/uav.hpp"

namespace skein {

// The folder cannot be resumed: "FILE: why".
class ResumeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// DIR/run_status.json of a run that can be resumed: it parses, carries "resume" (the settings the
// run was started with) and says the run is still going (state "starting" or "running"). Throws
// ResumeError naming the file and why not (missing, not JSON, completed, failed).
nlohmann::json readResumableStatus(const std::filesystem::path& dir);

// DIR/log.csv's whole steps.
struct LoggedSteps {
  std::vector<StepRecord> records;  // every row of steps [0, steps), in the file's order
  std::int64_t steps = 0;           // steps 0 .. steps - 1 hold a row of every roster UAV (or are gaps)
  std::uint64_t bytes = 0;          // the file's length up to the end of those steps
  double last_write_unix_s = 0;     // its modification time: when the lost ground station last wrote
};

// Reads DIR/log.csv as skein-ground writes it (logCsvHeader, logCsvRow): the header exact, every
// row whole and of a roster UAV, steps ascending from 0 without a gap. A last step with rows
// missing (cut by a crash) is left out. Throws ResumeError "FILE:LINE: why".
// gaps (a realtime run's log): a step may lack rows (an agent's outage, rows lost while no ground
// station listened) or have none; steps and roster order still ascend. Only the file's last step
// must be whole to be taken.
LoggedSteps readLoggedSteps(const std::filesystem::path& dir, const std::vector<int>& roster_ids,
                            bool gaps = false);

}  // namespace skein
