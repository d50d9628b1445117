#pragma once
// Samples dropped for who wrote them or the step they claim, per writer and topic: what the
// protocol cores (AgentSession, RunMonitor) count and report besides invalid samples. Without
// DDS Security any participant on the domain may write any topic; this is how an outsider's
// well-formed samples are told apart, counted and named once (README "Run integrity").
#include <cstdint>
#include <string>
#include <vector>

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
  bool add(const SenderKey& from, const std::string& topic, const std::string& reason) {
    ++total_;
    for (RejectedWriter& r : list_)
      if (r.from == from && r.topic == topic) {
        ++r.count;
        return false;
      }
    list_.push_back({from, topic, reason, 1});
    return true;
  }
  const std::vector<RejectedWriter>& list() const { return list_; }
  std::uint64_t total() const { return total_; }

 private:
  std::vector<RejectedWriter> list_;
  std::uint64_t total_ = 0;
};

}  // namespace skein
