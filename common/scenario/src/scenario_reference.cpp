#include "scenario_reference.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "skein/scenario/scenario_ranges.hpp"  // kMaxFormationGroups

namespace skein::scenario_reference {

namespace {

using namespace yaml_fields;

const std::vector<std::string>& referenceKeys() {
  static const std::vector<std::string> keys = {"x_m", "y_m", "heading_deg", "speed_mps", "turns"};
  return keys;
}

void parseReference(const MapView& m, const ControllerParams& c, ReferenceDefinition& ref) {
  const Ctx& ctx = m.ctx();
  ref.x_m = m.number("x_m", scenarioRange("reference.x_m"));
  ref.y_m = m.number("y_m", scenarioRange("reference.y_m"));
  ref.heading_rad = m.degrees("heading_deg", scenarioRange("reference.heading_deg"));
  ref.speed_mps = m.number("speed_mps", scenarioRange("reference.speed_mps"));
  if (ref.speed_mps < c.bounds.speed_min_mps || ref.speed_mps > c.bounds.speed_max_mps) {
    ctx.bad(m.require("speed_mps"),
            Range::closed(c.bounds.speed_min_mps, c.bounds.speed_max_mps).describe("a number") +
                " (the controller's speed bounds)");
  }

  struct Turn {
    TurnSegment seg;
    std::string path;
    Field from;
  };
  std::vector<Turn> turns;
  ref.turns.clear();
  if (const Field* tf = m.find("turns")) {
    for (const Field& el : parseList(ctx, *tf, true)) {
      const MapView t(ctx, el, {"from_s", "to_s", "rate_radps"}, false);
      TurnSegment s;
      s.from_s = t.number("from_s", scenarioRange("reference.turns[].from_s"));
      Range to_range = scenarioRange("reference.turns[].to_s");
      to_range.lo = s.from_s;
      to_range.lo_open = true;
      to_range.lo_name = "from_s";
      s.to_s = t.number("to_s", to_range);
      s.rate_radps = t.number("rate_radps", scenarioRange("reference.turns[].rate_radps"));
      turns.push_back({s, el.path, t.require("from_s")});
    }
  }
  // Segments are (from, to]; they may touch but not overlap. Stored in time order.
  std::stable_sort(turns.begin(), turns.end(),
                   [](const Turn& a, const Turn& b) { return a.seg.from_s < b.seg.from_s; });
  for (std::size_t i = 1; i < turns.size(); ++i) {
    const Turn& prev = turns[i - 1];
    const Turn& cur = turns[i];
    if (cur.seg.from_s < prev.seg.to_s) {
      ctx.bad(cur.from, "expected turns that do not overlap: (" + fmt(cur.seg.from_s) + ", " +
                            fmt(cur.seg.to_s) + "] overlaps " + prev.path + " (" +
                            fmt(prev.seg.from_s) + ", " + fmt(prev.seg.to_s) + "]");
    }
  }
  for (const Turn& t : turns) ref.turns.push_back(t.seg);
}

}  // namespace

void parseReferences(const MapView& top, const ControllerParams& c, Scenario& sc) {
  parseReference(top.map("reference", referenceKeys()), c, sc.reference);
  sc.group_references.clear();
  const Field* gf = top.find("groups");
  if (gf == nullptr) return;
  const std::vector<Field> list = parseList(top.ctx(), *gf, true);
  if (static_cast<int>(list.size()) > kMaxFormationGroups - 1) {
    top.ctx().bad(*gf, "expected at most " + std::to_string(kMaxFormationGroups - 1) +
                           " groups besides the main formation (" + std::to_string(list.size()) +
                           " given)");
  }
  for (const Field& el : list) {
    const MapView g(top.ctx(), el, {"reference"}, false);
    ReferenceDefinition ref;
    parseReference(g.map("reference", referenceKeys()), c, ref);
    sc.group_references.push_back(std::move(ref));
  }
}

}  // namespace skein::scenario_reference
