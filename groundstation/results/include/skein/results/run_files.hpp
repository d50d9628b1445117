#pragma once
// A run's result files as the run goes (skein-sim and skein-ground): log.csv streamed a whole
// step at a time, run_status.json replaced atomically, the output folder checked before anything
// flies. A SIGKILL then loses at most the step in flight and leaves files that parse; a failed
// write names the file and the OS reason (ENOSPC, EACCES, ...) so the run can end at once.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/uav/uav.hpp"

namespace skein {

// A result file could not be written: "FILE: REASON" (strerror of the OS error).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// DIR is created if missing and must take a file (one is created and removed). Throws
// OutputError "output folder DIR: REASON" otherwise.
void checkOutputFolder(const std::filesystem::path& dir);

// Replaces `path` by `text`: a temporary file in the same folder, written, fsynced and renamed
// over it, so that a reader (or a crash) sees the old file or the new one, never a part. On
// failure the old file is left as it was, the temporary removed, and OutputError thrown.
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

// DIR/log.csv, written as steps complete. Rows are buffered until their step is complete, then
// a whole step's rows go out in one write(2), in step and roster order (the order of the file
// skein-sim writes), so that the file always ends on a complete row.
class RunLogWriter {
 public:
  // Creates (truncates) DIR/log.csv and writes its header. Throws OutputError.
  RunLogWriter(const std::filesystem::path& dir, const std::vector<int>& roster_ids);
  // A resumed run (skein-ground --resume): DIR/log.csv is kept up to `bytes`, the end of its
  // first `steps_logged` whole steps (run_resume.hpp), and the rows to come are appended.
  RunLogWriter(const std::filesystem::path& dir, const std::vector<int>& roster_ids, std::int64_t steps_logged,
               std::uint64_t bytes);
  ~RunLogWriter();
  RunLogWriter(const RunLogWriter&) = delete;
  RunLogWriter& operator=(const RunLogWriter&) = delete;

  void add(const StepRecord& r);
  // Writes the buffered rows of the steps before `steps_complete`. Throws OutputError; the file
  // is then cut back to its last whole step where the OS allows, and every later call throws.
  void writeSteps(std::int64_t steps_complete);
  // The rest of the buffer (a run that ended with steps incomplete), in the same order.
  void writeAll();
  std::int64_t stepsWritten() const { return steps_written_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void writeRows(std::vector<StepRecord>& rows);
  void writeText(const std::string& text);

  std::filesystem::path path_;
  std::map<int, std::size_t> roster_index_;  // UAV id -> its place in the roster
  int fd_ = -1;
  std::vector<StepRecord> pending_;  // rows of steps not yet complete
  std::int64_t steps_written_ = 0;   // every row of the steps before this one is in the file
  std::uint64_t bytes_written_ = 0;  // the file's size after its last whole write
  std::string failed_;               // the first error (every later write repeats it)
};

// DIR/run_status.json while the run goes: `base` (what the program knows of the run: run id,
// clock, ...) with the state ("starting", "running"), completed: false and the steps complete,
// replaced atomically at most every `period` (an fsync each time), and at the end the final
// document. After a SIGKILL the file parses and says the run did not finish.
class RunStatusFile {
 public:
  RunStatusFile(const std::filesystem::path& dir, nlohmann::json base, std::int64_t steps_total,
                std::chrono::milliseconds period = std::chrono::milliseconds(1000));
  // Written when `state` changed or `period` passed since the last write. Throws OutputError.
  void progress(const std::string& state, std::int64_t steps_complete);
  // A key of the base from the next write on (skein-ground's "ground_outages").
  void set(const std::string& key, nlohmann::json value) { base_[key] = std::move(value); last_state_.clear(); }
  // The final document: `result`'s keys over the base, with state "completed" or "failed".
  void finish(const nlohmann::json& result, bool completed, std::int64_t steps_complete);
  const std::filesystem::path& path() const { return path_; }

 private:
  nlohmann::json document(const std::string& state, std::int64_t steps_complete) const;

  std::filesystem::path path_;
  nlohmann::json base_;
  std::int64_t steps_total_;
  std::chrono::milliseconds period_;
  std::string last_state_;
  std::chrono::steady_clock::time_point last_write_{};
};

}  // namespace skein
