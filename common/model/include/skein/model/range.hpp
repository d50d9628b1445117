#pragma once
// An interval of admissible values and how error messages and docs/scenarios.md describe it.
#include <limits>
#include <string>

namespace skein {

struct Range {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  const char* lo_name = nullptr;  // when a bound is another key's value ("speed_min_mps")
  const char* hi_name = nullptr;

  static constexpr Range any() { return {}; }
  static constexpr Range positive() { return above(0); }
  static constexpr Range nonNegative() { return atLeast(0); }
  static constexpr Range above(double v) {
    Range r;
    r.lo = v;
    r.lo_open = true;
    return r;
  }
  static constexpr Range atLeast(double v) {
    Range r;
    r.lo = v;
    return r;
  }
  static constexpr Range atMost(double v) {
    Range r;
    r.hi = v;
    return r;
  }
  static constexpr Range leftOpen(double a, double b) {  // (a, b]
    Range r = closed(a, b);
    r.lo_open = true;
    return r;
  }
  static constexpr Range closed(double a, double b) {
    Range r;
    r.lo = a;
    r.hi = b;
    return r;
  }
  static constexpr Range open(double a, double b) {
    Range r = closed(a, b);
    r.lo_open = r.hi_open = true;
    return r;
  }

  constexpr bool contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  constexpr bool unbounded() const { return lo == -kInf && hi == kInf; }

  // "expected a number in [100, 200]", "expected an integer >= 0", ... (`what`: "a number").
  std::string describe(const char* what) const;
  // The form of docs/scenarios.md's tables: "(0, 80)", "[1, 20]", "> 0", "≤ 500", "[model_substeps, 200]", "any".
  std::string text() const;
};

// A number for messages: 10 significant digits, the classic locale.
std::string formatNumber(double v);

}  // namespace skein
