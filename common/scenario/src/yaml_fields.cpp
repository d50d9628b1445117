#include "skein/scenario/yaml_fields.hpp"

#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "skein/scenario/scenario_ranges.hpp"

namespace skein::yaml_fields {

namespace {

// Quoted scalars and !!str are strings, even when they look like numbers.
bool isStringTagged(const YAML::Node& n) {
  const std::string& tag = n.Tag();
  return tag == "!" || tag == "tag:yaml.org,2002:str";
}

bool looksNonFinite(const std::string& text) {
  std::string t = lower(text);
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  if (!t.empty() && t[0] == '.') t.erase(0, 1);
  return t == "nan" || t == "inf" || t == "infinity";
}

template <typename T>
bool parseIntegerText(const std::string& text, T& out) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  auto res = std::from_chars(b, e, out);
  return res.ec == std::errc() && res.ptr == e && b != e;
}

}  // namespace

std::string fmt(double v) { return formatNumber(v); }

std::string lineSuffix(const YAML::Mark& mark) {
  if (mark.is_null() || mark.line < 0) return "";
  return " (line " + std::to_string(mark.line + 1) + ")";
}

std::string render(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "";
  if (node.IsScalar()) {  // a quoted scalar is shown quoted: it is a string, not a number
    return node.Tag() == "!" ? "\"" + node.Scalar() + "\"" : node.Scalar();
  }
  YAML::Emitter e;
  e << YAML::Flow << node;
  std::string s = e.good() ? std::string(e.c_str()) : std::string("?");
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double parseNumber(const Ctx& ctx, const Field& f, const Range& r) {
  const std::string what = "a number";
  if (!f.node.IsScalar() || isStringTagged(f.node)) ctx.bad(f, r.describe(what.c_str()));
  std::string text = f.node.Scalar();
  if (looksNonFinite(text)) ctx.bad(f, "expected a finite number");
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  double v = 0;
  auto res = std::from_chars(b, e, v);
  if (res.ec == std::errc::result_out_of_range) ctx.bad(f, "expected a finite number");
  if (res.ec != std::errc() || res.ptr != e || b == e) ctx.bad(f, r.describe(what.c_str()));
  if (!std::isfinite(v)) ctx.bad(f, "expected a finite number");
  if (!r.contains(v)) ctx.bad(f, r.describe(what.c_str()));
  return v;
}


int parseInt(const Ctx& ctx, const Field& f, const Range& r) {
  if (!f.node.IsScalar() || isStringTagged(f.node)) ctx.bad(f, r.describe("an integer"));
  const std::string& text = f.node.Scalar();
  if (looksNonFinite(text)) ctx.bad(f, "expected a finite integer");
  long long v = 0;
  if (!parseIntegerText(text, v)) ctx.bad(f, r.describe("an integer"));
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max() ||
      !r.contains(static_cast<double>(v))) {
    ctx.bad(f, r.describe("an integer"));
  }
  return static_cast<int>(v);
}

std::uint64_t parseUint64(const Ctx& ctx, const Field& f) {
  const char* expected = "expected a non-negative integer (at most 18446744073709551615)";
  if (!f.node.IsScalar() || isStringTagged(f.node)) ctx.bad(f, expected);
  std::uint64_t v = 0;
  if (!parseIntegerText(f.node.Scalar(), v)) ctx.bad(f, expected);
  return v;
}

bool parseBool(const Ctx& ctx, const Field& f) {
  if (f.node.IsScalar() && !isStringTagged(f.node)) {
    const std::string t = lower(f.node.Scalar());
    if (t == "true") return true;
    if (t == "false") return false;
  }
  ctx.bad(f, "expected a boolean (true or false)");
}

std::string parseString(const Ctx& ctx, const Field& f) {
  if (!f.node.IsScalar() || f.node.Scalar().empty()) ctx.bad(f, "expected a non-empty string");
  const std::string& text = f.node.Scalar();
  if (!isValidUtf8(text)) {
    // The message shows the bytes escaped, so that it is valid UTF-8 itself.
    std::string shown;
    for (const char c : text) {
      const auto b = static_cast<unsigned char>(c);
      if (b < 0x80) {
        shown += c;
        continue;
      }
      static const char* hex = "0123456789abcdef";
      shown += std::string("\\x") + hex[b >> 4] + hex[b & 15];
    }
    ctx.fail("key '" + f.path + "': value '" + shown + "': expected a string of valid UTF-8",
             f.mark);
  }
  return text;
}

std::vector<Field> parseList(const Ctx& ctx, const Field& f, bool null_is_empty) {
  std::vector<Field> out;
  if (null_is_empty && f.node.IsNull()) return out;
  if (!f.node.IsSequence()) ctx.bad(f, "expected a list");
  out.reserve(f.node.size());
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const YAML::Node el = f.node[i];
    out.push_back({el, el.Mark(), f.path + "[" + std::to_string(i) + "]"});
  }
  return out;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string readDocumentFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ScenarioError(path + ": cannot open " + what +
                        (err != 0 ? std::string(": ") + std::strerror(err) : std::string()));
  }
  // At most kMaxDocumentBytes + 1 are read: /dev/zero or a mistaken log file is refused at once,
  // not read into memory whole.
  std::string text;
  char buf[65536];
  while (text.size() <= kMaxDocumentBytes && in.read(buf, sizeof buf).gcount() > 0)
    text.append(buf, static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxDocumentBytes)
    throw ScenarioError(path + ": more than " + std::to_string(kMaxDocumentBytes >> 20) + " MB: not a " + what +
                        " (those are a few kB)");
  if (in.bad()) throw ScenarioError(path + ": cannot read " + what);  // a directory opens on Linux
  return text;
}

namespace {
// Tags a document may carry: none, or YAML's core schema's own. An unknown tag ("!python/...",
// "!include") would be read as if it were not there.
bool knownTag(const std::string& tag) {
  static const char* const kCore[] = {"", "?", "!", "tag:yaml.org,2002:str", "tag:yaml.org,2002:int",
                                      "tag:yaml.org,2002:float", "tag:yaml.org,2002:bool", "tag:yaml.org,2002:null",
                                      "tag:yaml.org,2002:seq", "tag:yaml.org,2002:map"};
  for (const char* t : kCore)
    if (tag == t) return true;
  return false;
}

void refuseUnknownTags(const YAML::Node& node, const std::string& source, int depth) {
  if (!knownTag(node.Tag()))
    throw ScenarioError(source + ": unknown YAML tag '" + node.Tag() + "'" + lineSuffix(node.Mark()) +
                        ": expected plain values (no tags)");
  if (depth > 64) throw ScenarioError(source + ": nested more than 64 levels deep" + lineSuffix(node.Mark()));
  if (node.IsSequence())
    for (const YAML::Node& item : node) refuseUnknownTags(item, source, depth + 1);
  if (node.IsMap())
    for (const auto& kv : node) {
      refuseUnknownTags(kv.first, source, depth + 1);
      refuseUnknownTags(kv.second, source, depth + 1);
    }
}
}  // namespace

YAML::Node loadDocument(const std::string& yaml_text, const std::string& source) {
  try {
    const std::vector<YAML::Node> docs = YAML::LoadAll(yaml_text);
    if (docs.size() > 1)
      throw ScenarioError(source + ": " + std::to_string(docs.size()) +
                          " YAML documents (separated by ---): expected one" + lineSuffix(docs[1].Mark()));
    const YAML::Node root = docs.empty() ? YAML::Node() : docs.front();
    refuseUnknownTags(root, source, 0);
    return root;
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source + ": YAML syntax error: " + e.msg + lineSuffix(e.mark));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ": " + e.what());
  }
}

}  // namespace skein::yaml_fields
