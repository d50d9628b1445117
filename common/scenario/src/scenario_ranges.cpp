#include "skein/scenario/scenario_ranges.hpp"

#include <cstring>
#include <stdexcept>

#include "skein/controller/neighbour.hpp"  // kMaxDelaySteps

namespace skein {

static_assert(scenarioRangeHi("delay.max_steps") == kMaxDelaySteps &&
                  scenarioRangeHi("delay.min_steps") == kMaxDelaySteps,
              "the delay model's bound is the plan store's (kMaxDelaySteps)");

const Range& scenarioRange(const char* key) {
  for (const ScenarioKeyRange& k : kScenarioRanges)
    if (std::strcmp(k.key, key) == 0) return k.range;
  throw std::logic_error(std::string("no scenario range for key '") + key + "'");
}

std::string scenarioRangeTable() {
  std::string out =
      "| key | unit | range | why this range |\n"
      "|---|---|---|---|\n";
  for (const ScenarioKeyRange& k : kScenarioRanges) {
    const std::string unit = *k.unit != '\0' ? std::string(" ") + k.unit + " " : " ";
    out += std::string("| `") + k.key + "` |" + unit + "| " +
           (k.rule != nullptr ? std::string(k.rule) : k.range.text()) + " | " + k.why + " |\n";
  }
  return out;
}

bool isValidUtf8(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = p + text.size();
  while (p < end) {
    const unsigned char c = *p;
    int extra = 0;
    unsigned min = 0;
    unsigned cp = 0;
    if (c < 0x80) {
      ++p;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, min = 0x80, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, min = 0x800, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, min = 0x10000, cp = c & 0x07;
    } else {
      return false;  // a continuation byte first, or 0xF8..0xFF
    }
    if (end - p <= extra) return false;
    for (int i = 1; i <= extra; ++i) {
      if ((p[i] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[i] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    p += extra + 1;
  }
  return true;
}

}  // namespace skein
