#pragma once
// Strict reading of YAML documents for the scenario loader (and skein-fleet's fleet file): every
// value carries its full key path and line, so an error names the file, the key, the value as
// written and what was expected; maps accept only their known keys (with a suggestion for a
// misspelt one). Errors are ScenarioError (the file named first).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "skein/model/range.hpp"
#include "skein/model/obstacle.hpp"
#include "skein/scenario/scenario_error.hpp"
#include "skein/model/types.hpp"

namespace skein::yaml_fields {

std::string fmt(double v);
std::string lineSuffix(const YAML::Mark& mark);
// A value as the user wrote it, for messages: scalars verbatim, collections in flow style.
std::string render(const YAML::Node& node);

// One value in the document: the node, where it is, and its full key path.
struct Field {
  YAML::Node node;
  YAML::Mark mark;
  std::string path;
};

class Ctx {
 public:
  explicit Ctx(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  [[noreturn]] void fail(const std::string& msg,
                         const YAML::Mark& mark = YAML::Mark::null_mark()) const {
    throw ScenarioError(source_ + ": " + msg + lineSuffix(mark));
  }
  [[noreturn]] void bad(const Field& f, const std::string& expected) const {
    fail("key '" + f.path + "': value '" + render(f.node) + "': " + expected, f.mark);
  }

 private:
  std::string source_;
};

// Scalars: each fails through ctx.bad with what was expected.
double parseNumber(const Ctx& ctx, const Field& f, const Range& r);
int parseInt(const Ctx& ctx, const Field& f, const Range& r);
std::uint64_t parseUint64(const Ctx& ctx, const Field& f);
bool parseBool(const Ctx& ctx, const Field& f);
std::string parseString(const Ctx& ctx, const Field& f);
std::vector<Field> parseList(const Ctx& ctx, const Field& f, bool null_is_empty);

std::string lower(std::string s);
std::size_t editDistance(const std::string& a, const std::string& b);

// A YAML map with a fixed set of allowed keys: unknown and duplicate keys are errors.
class MapView {
 public:
  MapView(const Ctx& ctx, const Field& f, std::vector<std::string> allowed, bool null_is_empty)
      : ctx_(&ctx), self_(f), allowed_(std::move(allowed)) {
    if (null_is_empty && f.node.IsNull()) return;
    if (!f.node.IsMap()) ctx.bad(f, "expected a map");
    for (auto it = f.node.begin(); it != f.node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) {
        ctx.fail("in '" + (f.path.empty() ? std::string("<top level>") : f.path) +
                     "': key '" + render(key) + "': expected a plain key name",
                 key.Mark());
      }
      const std::string name = key.Scalar();
      const std::string path = pathOf(name);
      if (std::find(allowed_.begin(), allowed_.end(), name) == allowed_.end()) {
        ctx.fail("unknown key '" + path + "'" + suggestion(name), key.Mark());
      }
      if (entries_.count(name) != 0) ctx.fail("duplicate key '" + path + "'", key.Mark());
      entries_.emplace(name, Field{it->second, key.Mark(), path});
    }
  }

  std::string pathOf(const std::string& key) const {
    return self_.path.empty() ? key : self_.path + "." + key;
  }
  const Field& self() const { return self_; }
  const Ctx& ctx() const { return *ctx_; }

  const Field* find(const char* key) const {
    auto it = entries_.find(key);
    return it == entries_.end() ? nullptr : &it->second;
  }
  const Field& require(const char* key) const {
    if (const Field* f = find(key)) return *f;
    std::string where;
    if (!self_.path.empty()) where = lineSuffix(self_.mark);
    ctx_->fail("missing key '" + pathOf(key) + "'" + where);
  }

  // Required values.
  double number(const char* key, const Range& r = Range::any()) const {
    return parseNumber(*ctx_, require(key), r);
  }
  double degrees(const char* key, const Range& r_deg = Range::any()) const {
    return degToRad(number(key, r_deg));
  }
  int integer(const char* key, const Range& r) const { return parseInt(*ctx_, require(key), r); }
  std::string string(const char* key) const { return parseString(*ctx_, require(key)); }

  // Optional values: `out` keeps its default when the key is absent.
  void number(const char* key, double& out, const Range& r) const {
    if (const Field* f = find(key)) out = parseNumber(*ctx_, *f, r);
  }
  void degrees(const char* key, double& out_rad, const Range& r_deg) const {
    if (const Field* f = find(key)) out_rad = degToRad(parseNumber(*ctx_, *f, r_deg));
  }
  void integer(const char* key, int& out, const Range& r) const {
    if (const Field* f = find(key)) out = parseInt(*ctx_, *f, r);
  }
  void uint64(const char* key, std::uint64_t& out) const {
    if (const Field* f = find(key)) out = parseUint64(*ctx_, *f);
  }
  void boolean(const char* key, bool& out) const {
    if (const Field* f = find(key)) out = parseBool(*ctx_, *f);
  }

  MapView map(const char* key, std::vector<std::string> allowed) const {
    return MapView(*ctx_, require(key), allowed, false);
  }
  // An absent or empty (null) optional map reads as a map without keys.
  MapView optionalMap(const char* key, std::vector<std::string> allowed) const {
    if (const Field* f = find(key)) return MapView(*ctx_, *f, allowed, true);
    return MapView(*ctx_, Field{YAML::Node(YAML::NodeType::Null), self_.mark, pathOf(key)},
                   allowed, true);
  }

 private:
  std::string suggestion(const std::string& name) const {
    std::string best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    for (const std::string& a : allowed_) {
      const std::size_t d = editDistance(lower(name), a);
      if (d < best_d) {
        best_d = d;
        best = a;
      }
    }
    if (!best.empty() && best_d <= std::max<std::size_t>(2, best.size() / 3)) {
      return " (did you mean '" + best + "'?)";
    }
    std::string all;
    for (const std::string& a : allowed_) all += (all.empty() ? "" : ", ") + a;
    return " (expected one of: " + all + ")";
  }

  const Ctx* ctx_;
  Field self_;
  std::vector<std::string> allowed_;
  std::map<std::string, Field> entries_;
};

// The whole text of a file (`what` names it in the error: "scenario file"), at most
// kMaxDocumentBytes, and the one YAML document of a text (a second document, or a tag outside
// YAML's core schema, is refused). Both throw ScenarioError naming `source`.
inline constexpr std::size_t kMaxDocumentBytes = std::size_t{16} << 20;
std::string readDocumentFile(const std::string& path, const std::string& what);
YAML::Node loadDocument(const std::string& yaml_text, const std::string& source);

// `parse(ctx, root)` of the document `yaml_text`; yaml-cpp's own exceptions (not expected: every
// access is checked first) become ScenarioError naming `source`.
template <typename Parse>
auto parseDocumentText(const std::string& yaml_text, const std::string& source, Parse parse) {
  const Ctx ctx(source);
  const YAML::Node root = loadDocument(yaml_text, source);
  try {
    return parse(ctx, root);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ": " + e.what());
  }
}

// Sections that obstacle map files share with scenarios (scenario.cpp): the top-level keys and
// the `obstacles:` list (absent: none).
const std::vector<std::string>& scenarioKeys();
void parseObstacles(const MapView& top, std::vector<Obstacle>& out);

}  // namespace skein::yaml_fields
