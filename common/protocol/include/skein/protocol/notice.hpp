#pragma once
// A line for the log, from a protocol core (AgentSession, RunMonitor, the identity rules): the
// adapter prints it as it is, at its level.
#include <string>
#include <utility>
#include <vector>

namespace skein {

struct Notice {
  enum class Level { kInfo, kWarn, kError } level;
  std::string text;
};

// Where a core collects its notices until the adapter takes them.
class Notices {
 public:
  void add(Notice::Level level, std::string text) { list_.push_back({level, std::move(text)}); }
  void info(std::string text) { add(Notice::Level::kInfo, std::move(text)); }
  void warn(std::string text) { add(Notice::Level::kWarn, std::move(text)); }
  // Moves every notice of `other` to the end of this list.
  void takeFrom(Notices& other) {
    for (Notice& n : other.list_) list_.push_back(std::move(n));
    other.list_.clear();
  }
  std::vector<Notice> take() {
    std::vector<Notice> out;
    out.swap(list_);
    return out;
  }

 private:
  std::vector<Notice> list_;
};

}  // namespace skein
