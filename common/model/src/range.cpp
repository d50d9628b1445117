#include "skein/model/range.hpp"

#include <locale>
#include <sstream>

namespace skein {

std::string formatNumber(double v) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os.precision(10);
  os << v;
  return os.str();
}

namespace {
std::string bound(double v, const char* name) {
  return name == nullptr ? formatNumber(v) : std::string(name) + " (" + formatNumber(v) + ")";
}
}  // namespace

std::string Range::describe(const char* what) const {
  std::string s = std::string("expected ") + what;
  if (unbounded()) return s;
  if (lo != -kInf && hi != kInf && lo_name == nullptr && hi_name == nullptr) {
    return s + " in " + (lo_open ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) +
           (hi_open ? ")" : "]");
  }
  if (lo != -kInf) s += std::string(lo_open ? " > " : " >= ") + bound(lo, lo_name);
  if (lo != -kInf && hi != kInf) s += " and";
  if (hi != kInf) s += std::string(hi_open ? " < " : " <= ") + bound(hi, hi_name);
  return s;
}

std::string Range::text() const {
  const bool has_lo = lo_name != nullptr || lo != -kInf;
  const bool has_hi = hi_name != nullptr || hi != kInf;
  const std::string l = lo_name != nullptr ? lo_name : formatNumber(lo);
  const std::string h = hi_name != nullptr ? hi_name : formatNumber(hi);
  if (has_lo && has_hi) return (lo_open ? "(" : "[") + l + ", " + h + (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : "≥ ") + l;
  if (has_hi) return (hi_open ? "< " : "≤ ") + h;
  return "any";
}

}  // namespace skein
