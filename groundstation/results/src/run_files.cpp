#include "skein/results/run_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>

#include "skein/eval/metrics.hpp"

namespace skein {

namespace fs = std::filesystem;

namespace {

OutputError osError(const fs::path& path, int err, const std::string& doing = {}) {
  return OutputError(path.string() + ": " + (doing.empty() ? "" : doing + ": ") + std::strerror(err));
}

// The whole text or an errno: write(2) may take only part of it.
int writeFully(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    if (n == 0) return EIO;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

void checkOutputFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("output folder " + dir.string() + ": " + ec.message());
  if (!fs::is_directory(dir, ec)) throw OutputError("output folder " + dir.string() + ": " + std::strerror(ENOTDIR));
  // Permissions alone do not tell (root, read-only mounts, ACLs): try.
  std::string probe = (dir / ".skein-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) throw OutputError("output folder " + dir.string() + ": " + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

void writeFileAtomically(const fs::path& path, const std::string& text) {
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string tmp = (folder / ("." + path.filename().string() + ".XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw osError(path, errno, "cannot create a temporary file beside it");
  auto fail = [&](int err, const char* doing) {
    ::close(fd);
    ::unlink(tmp.c_str());
    return osError(path, err, doing);
  };
  if (const int err = writeFully(fd, text)) throw fail(err, "");
  if (::fchmod(fd, 0644) != 0) throw fail(errno, "");  // mkstemp makes it 0600
  if (::fsync(fd) != 0) throw fail(errno, "");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw osError(path, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw osError(path, err);
  }
}

RunLogWriter::RunLogWriter(const fs::path& dir, const std::vector<int>& roster_ids)
    : path_(dir / "log.csv") {
  for (std::size_t i = 0; i < roster_ids.size(); ++i) roster_index_[roster_ids[i]] = i;
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw osError(path_, errno);
  writeText(logCsvHeader());
}

RunLogWriter::RunLogWriter(const fs::path& dir, const std::vector<int>& roster_ids, std::int64_t steps_logged,
                           std::uint64_t bytes)
    : path_(dir / "log.csv"), steps_written_(steps_logged), bytes_written_(bytes) {
  for (std::size_t i = 0; i < roster_ids.size(); ++i) roster_index_[roster_ids[i]] = i;
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) throw osError(path_, errno);
  // A row cut by the crash goes: the file ends on its last whole step.
  if (::ftruncate(fd_, static_cast<off_t>(bytes)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw osError(path_, err);
  }
}

RunLogWriter::~RunLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void RunLogWriter::add(const StepRecord& r) { pending_.push_back(r); }

void RunLogWriter::writeText(const std::string& text) {
  if (!failed_.empty()) throw OutputError(failed_);
  if (const int err = writeFully(fd_, text)) {
    // A part of the text may be in: cut back to the last whole write (not possible on every
    // file, /dev/full for one; then the part stays).
    if (::ftruncate(fd_, static_cast<off_t>(bytes_written_)) == 0)
      ::lseek(fd_, static_cast<off_t>(bytes_written_), SEEK_SET);
    failed_ = osError(path_, err).what();
    throw OutputError(failed_);
  }
  bytes_written_ += text.size();
}

void RunLogWriter::writeRows(std::vector<StepRecord>& rows) {
  if (rows.empty()) return;
  // Ids off the roster (none in a run's own records) after it, in id order.
  const auto rank = [&](int id) {
    const auto it = roster_index_.find(id);
    return it != roster_index_.end() ? std::pair<std::size_t, int>(it->second, 0)
                                     : std::pair<std::size_t, int>(roster_index_.size(), id);
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const StepRecord& a, const StepRecord& b) {
    return a.step != b.step ? a.step < b.step : rank(a.id) < rank(b.id);
  });
  std::string text;
  text.reserve(rows.size() * 256);
  for (const StepRecord& r : rows) text += logCsvRow(r);
  writeText(text);
}

void RunLogWriter::writeSteps(std::int64_t steps_complete) {
  if (!failed_.empty()) throw OutputError(failed_);
  if (steps_complete <= steps_written_) return;
  std::vector<StepRecord> ready, later;
  for (StepRecord& r : pending_) (r.step < steps_complete ? ready : later).push_back(std::move(r));
  pending_.swap(later);
  writeRows(ready);
  steps_written_ = steps_complete;
}

void RunLogWriter::writeAll() {
  if (!failed_.empty()) throw OutputError(failed_);
  writeRows(pending_);
  pending_.clear();
}

RunStatusFile::RunStatusFile(const fs::path& dir, nlohmann::json base, std::int64_t steps_total,
                             std::chrono::milliseconds period)
    : path_(dir / "run_status.json"), base_(std::move(base)), steps_total_(steps_total), period_(period) {}

nlohmann::json RunStatusFile::document(const std::string& state, std::int64_t steps_complete) const {
  nlohmann::json j = base_;
  j["state"] = state;
  j["completed"] = false;
  j["steps_total"] = steps_total_;
  j["steps_complete"] = steps_complete;
  j["last_complete_step"] = steps_complete > 0 ? nlohmann::json(steps_complete - 1) : nlohmann::json(nullptr);
  return j;
}

void RunStatusFile::progress(const std::string& state, std::int64_t steps_complete) {
  const auto now = std::chrono::steady_clock::now();
  if (state == last_state_ && now - last_write_ < period_) return;
  last_state_ = state;
  last_write_ = now;
  writeFileAtomically(path_, document(state, steps_complete).dump(2) + "\n");
}

void RunStatusFile::finish(const nlohmann::json& result, bool completed, std::int64_t steps_complete) {
  nlohmann::json j = document(completed ? "completed" : "failed", steps_complete);
  for (const auto& [key, value] : result.items()) j[key] = value;
  j["completed"] = completed;
  last_state_ = j["state"];
  writeFileAtomically(path_, j.dump(2) + "\n");
}

}  // namespace skein
