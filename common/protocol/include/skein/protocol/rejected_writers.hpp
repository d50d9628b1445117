#pragma once
// Samples dropped for who wrote them or the step they claim, per writer and topic: what both
// protocol cores count and report besides invalid samples. Without DDS Security any participant
// on the domain may write any topic; this is how an outsider's well-formed samples are told
// apart, counted and named once (docs/security.md, run integrity).
#include <cstdint>
#include <string>
#include <vector>

#include "skein/protocol/notice.hpp"
#include "skein/protocol/sender_key.hpp"

namespace skein {

struct RejectedWriter {
  SenderKey from;
  std::string topic;   // "obstacle map", "stop tick", "telemetry of UAV 1", ...
  std::string reason;  // the first sample's
  std::uint64_t count = 0;
};

class RejectedWriters {
 public:
  // Counts one sample; true for a writer's first on that topic (the caller names it in its log).
  bool add(const SenderKey& from, const std::string& topic, const std::string& reason);
  // add(), and the writer's first sample on the topic named in `log` (a warning).
  void reject(const SenderKey& from, const std::string& topic, const std::string& reason, Notices& log);
  const std::vector<RejectedWriter>& list() const { return list_; }
  std::uint64_t total() const { return total_; }

 private:
  std::vector<RejectedWriter> list_;
  std::uint64_t total_ = 0;
};

// Two participants claim one UAV id: the holder keeps it, but before the run's first step, where
// the lower key wins, so that the agents and the ground station settle a start-up tie alike.
inline bool claimTakesOver(const SenderKey& holder, const SenderKey& from, bool before_first_step) {
  return before_first_step && from < holder;
}

}  // namespace skein
