#pragma once
// What both halves of the conversion (convert.cpp, convert_mission.cpp) share: the check that
// names the first bad field of a received sample, and the small field helpers. Internal to
// skein_dds.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>

#include "skein/dds/text.hpp"
#include "skein/scenario/scenario_ranges.hpp"  // isValidUtf8: what the JSON writers accept
#include "skein/model/types.hpp"
#include "skein.h"

namespace skein::dds::detail {
inline constexpr double kCoordinateLimitM = 1e8;  // as checkPlan: farther is garbage, not a UAV
inline constexpr std::int64_t kMaxSteps = 100'000'000;

// Collects the first problem of a sample: "key: value (expected ...)".
class Check {
 public:
  explicit Check(std::string prefix) : prefix_(std::move(prefix)) {}
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  template <typename T>
  void that(bool good, const std::string& key, T value, const char* expected) {
    if (good || !error_.empty()) return;
    std::ostringstream os;
    os.precision(17);
    os << prefix_ << key << ": " << value << " (expected " << expected << ")";
    error_ = os.str();
  }
  void finite(const std::string& key, double v) { that(std::isfinite(v), key, v, "finite"); }
  void coordinate(const std::string& key, double v) {
    that(std::isfinite(v) && std::abs(v) <= kCoordinateLimitM, key, v, "finite, |.| <= 1e8 m");
  }
  void positive(const std::string& key, double v) {
    that(std::isfinite(v) && v > 0, key, v, "a positive number");
  }
  // Speeds and roll angles of a fixed-wing UAV, flown or commanded.
  void speed(const std::string& key, double v) {
    that(std::isfinite(v) && v > 0 && v < 1000, key, v, "in (0, 1000) m/s");
  }
  void roll(const std::string& key, double v) {
    that(std::isfinite(v) && std::abs(v) < kPi / 2, key, v, "in (-pi/2, pi/2)");
  }
  void utf8(const std::string& key, const std::string& text) {
    that(isValidUtf8(text), key, "(" + std::to_string(text.size()) + " bytes)", "UTF-8 text");
  }
  void size(const std::string& key, std::size_t n, std::size_t max) {
    that(n <= max, key + " length", n, ("at most " + std::to_string(max)).c_str());
  }

 private:
  std::string prefix_;
  std::string error_;
};

template <std::size_t N>
void setString(eprosima::fastrtps::fixed_string<N>& dst, const std::string& src) {
  dst = utf8Prefix(src, N).c_str();
}

inline void checkState(Check& c, const std::string& key, const msg::UavState& s) {
  c.coordinate(key + ".x_m", s.x_m());
  c.coordinate(key + ".y_m", s.y_m());
  c.that(std::isfinite(s.heading_rad()) && std::abs(s.heading_rad()) <= 1e3, key + ".heading_rad",
         s.heading_rad(), "finite, |.| <= 1000 rad");
  c.speed(key + ".speed_mps", s.speed_mps());
  c.roll(key + ".roll_rad", s.roll_rad());
}

inline msg::UavState toState(const VehicleState& s) {
  msg::UavState m;
  m.x_m(s.x_m);
  m.y_m(s.y_m);
  m.heading_rad(s.heading_rad);
  m.speed_mps(s.speed_mps);
  m.roll_rad(s.roll_rad);
  return m;
}

inline VehicleState fromState(const msg::UavState& m) {
  VehicleState s;
  s.x_m = m.x_m();
  s.y_m = m.y_m();
  s.heading_rad = m.heading_rad();
  s.speed_mps = m.speed_mps();
  s.roll_rad = m.roll_rad();
  return s;
}

inline bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Enumerations travel as their enumerator's number.
template <typename T>
auto toWire(T v) {
  if constexpr (std::is_enum_v<T>) return static_cast<std::int32_t>(v);
  else return v;
}

}  // namespace skein::dds::detail
