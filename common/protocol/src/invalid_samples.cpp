#include "skein/protocol/invalid_samples.hpp"

#include <fmt/format.h>

namespace skein {

void InvalidSamples::add(const std::string& kind, int sender, const std::string& why, Notices& log) {
  ++total_;
  if (++by_source_[fmt::format("{}:{}", kind, sender)] > 1) return;
  log.warn(fmt::format("dropped an invalid {} sample{}: {} (further ones from this sender are counted, not logged)",
                       kind, sender >= 0 ? fmt::format(" from UAV {}", sender) : std::string(), why));
}

}  // namespace skein
