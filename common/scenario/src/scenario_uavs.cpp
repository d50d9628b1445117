#include "scenario_uavs.hpp"

#include <cmath>
#include <map>
#include <string>

#include "skein/controller/controller.hpp"  // kMaxNeighbours
#include "skein/scenario/scenario_ranges.hpp"

namespace skein::scenario_uavs {

namespace {

using namespace yaml_fields;

constexpr int kMaxUavs = kMaxNeighbours;  // every neighbour of every UAV must fit the views

// Where each UAV of the list was written, for the pair checks.
struct Written {
  Field offset, initial;
  std::string path;
};

void parseOffset(const Ctx& ctx, const MapView& u, UavSpec& spec) {
  const Field& of = u.require("offset_m");
  const std::vector<Field> off = parseList(ctx, of, false);
  if (off.size() != 2) ctx.bad(of, "expected a list of exactly 2 numbers [right_m, forward_m]");
  const Range& r = scenarioRange("uavs[].offset_m");
  spec.offset.right_m = parseNumber(ctx, off[0], r);
  spec.offset.forward_m = parseNumber(ctx, off[1], r);
}

void parseInitial(const Ctx& ctx, const MapView& u, const ControllerParams& c,
                  const std::vector<Obstacle>& obstacles, VehicleState& s) {
  const MapView in = u.map("initial", {"x_m", "y_m", "heading_deg", "speed_mps", "roll_deg"});
  s.x_m = in.number("x_m", scenarioRange("uavs[].initial.x_m"));
  s.y_m = in.number("y_m", scenarioRange("uavs[].initial.y_m"));
  s.heading_rad = in.degrees("heading_deg", scenarioRange("uavs[].initial.heading_deg"));
  s.speed_mps = in.number("speed_mps");
  if (s.speed_mps < c.bounds.speed_min_mps || s.speed_mps > c.bounds.speed_max_mps) {
    ctx.bad(in.require("speed_mps"),
            Range::closed(c.bounds.speed_min_mps, c.bounds.speed_max_mps).describe("a number") +
                " (the controller's speed bounds)");
  }
  const double roll_deg = in.number("roll_deg");
  s.roll_rad = degToRad(roll_deg);
  if (std::abs(s.roll_rad) > c.bounds.roll_max_rad * (1 + 1e-12)) {
    const double roll_max_deg = radToDeg(c.bounds.roll_max_rad);
    ctx.bad(in.require("roll_deg"), Range::closed(-roll_max_deg, roll_max_deg).describe("a number") +
                                        " (the controller's roll bound)");
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if (std::hypot(s.x_m - o.x_m, s.y_m - o.y_m) <= o.radius_m) {
      ctx.bad(in.self(), "expected a position outside every obstacle, but (" + fmt(s.x_m) + ", " +
                             fmt(s.y_m) + ") is inside obstacles[" + std::to_string(i) +
                             "] (centre (" + fmt(o.x_m) + ", " + fmt(o.y_m) + "), radius " +
                             fmt(o.radius_m) + ")");
    }
  }
}

// Two slots, or two starts, closer than the collision distance 2 d_M (the summary's): the pair
// would collide in formation, or at step 0. Reported at the later UAV, naming both.
void checkPairs(const Ctx& ctx, const ControllerParams& c, const std::vector<UavSpec>& uavs,
                const std::vector<Written>& written) {
  const double min_m = kCollisionRadii * c.inter_uav.collision_radius_m;
  const std::string rule = " (2 collision_radius_m, " + fmt(min_m) + " m)";
  for (std::size_t j = 1; j < uavs.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const UavSpec& a = uavs[i];
      const UavSpec& b = uavs[j];
      const std::string pair = "UAV " + std::to_string(b.id) + " (" + written[j].path +
                               ") and UAV " + std::to_string(a.id) + " (" + written[i].path + ")";
      const double slots_m =
          std::hypot(a.offset.right_m - b.offset.right_m, a.offset.forward_m - b.offset.forward_m);
      if (a.group == b.group && slots_m < min_m) {  // slots of two groups are in two frames
        ctx.bad(written[j].offset, "expected a slot at least" + rule + " from every other slot: " +
                                       pair + " have slots " + fmt(slots_m) + " m apart");
      }
      const double starts_m = std::hypot(a.initial.x_m - b.initial.x_m, a.initial.y_m - b.initial.y_m);
      if (starts_m < min_m) {
        ctx.bad(written[j].initial, "expected a start at least" + rule +
                                        " from every other start: " + pair + " start " +
                                        fmt(starts_m) + " m apart");
      }
    }
  }
}

}  // namespace

void parseUavs(const MapView& top, const ControllerParams& c,
               const std::vector<Obstacle>& obstacles, int groups, std::vector<UavSpec>& out) {
  const Ctx& ctx = top.ctx();
  const Field& lf = top.require("uavs");
  const std::vector<Field> list = parseList(ctx, lf, false);
  if (list.empty() || static_cast<int>(list.size()) > kMaxUavs) {
    ctx.bad(lf, "expected a list of 1 to " + std::to_string(kMaxUavs) + " UAVs");
  }
  out.clear();
  std::vector<Written> written;
  std::map<int, std::string> ids;  // id -> path of the UAV that has it
  for (const Field& el : list) {
    const MapView u(ctx, el, {"id", "group", "offset_m", "initial"}, false);
    UavSpec spec;
    spec.id = u.integer("id", scenarioRange("uavs[].id"));
    const auto seen = ids.find(spec.id);
    if (seen != ids.end()) {
      ctx.bad(u.require("id"), "expected a unique id: two UAVs with id " +
                                   std::to_string(spec.id) + " (" + seen->second + " and " +
                                   el.path + ")");
    }
    ids.emplace(spec.id, el.path);
    Range group_range = scenarioRange("uavs[].group");
    group_range.hi = groups - 1;  // 0 and one per entry of `groups`
    u.integer("group", spec.group, group_range);
    parseOffset(ctx, u, spec);
    parseInitial(ctx, u, c, obstacles, spec.initial);
    out.push_back(spec);
    written.push_back({u.require("offset_m"), u.require("initial"), el.path});
  }
  checkPairs(ctx, c, out, written);
}

}  // namespace skein::scenario_uavs
