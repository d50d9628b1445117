#pragma once
// Samples dropped as invalid (what the conversion found wrong with them), per kind and sender:
// counted, and the first of each named, by both protocol cores alike.
#include <cstdint>
#include <map>
#include <string>

#include "skein/protocol/notice.hpp"

namespace skein {

class InvalidSamples {
 public:
  // One sample of `kind` ("plan", "telemetry", ...) from UAV `sender` (-1: the ground station's).
  void add(const std::string& kind, int sender, const std::string& why, Notices& log);
  std::uint64_t total() const { return total_; }
  // Per "kind:sender" ("telemetry:1", "status:3"), how many.
  const std::map<std::string, std::uint64_t>& bySource() const { return by_source_; }

 private:
  std::uint64_t total_ = 0;
  std::map<std::string, std::uint64_t> by_source_;
};

}  // namespace skein
