#include "skein/protocol/rejected_writers.hpp"

#include <fmt/format.h>

namespace skein {

bool RejectedWriters::add(const SenderKey& from, const std::string& topic, const std::string& reason) {
  ++total_;
  for (RejectedWriter& r : list_)
    if (r.from == from && r.topic == topic) {
      ++r.count;
      return false;
    }
  list_.push_back({from, topic, reason, 1});
  return true;
}

void RejectedWriters::reject(const SenderKey& from, const std::string& topic, const std::string& reason,
                             Notices& log) {
  if (!add(from, topic, reason)) return;
  log.warn(fmt::format("dropped a sample from participant {} ({}): {} (further ones from this writer are counted, "
                       "not logged)",
                       from.text(), topic, reason));
}

}  // namespace skein
