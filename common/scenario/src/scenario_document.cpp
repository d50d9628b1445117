#include "scenario_document.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <locale>
#include <sstream>
#include <stdexcept>

namespace skein::scenario_document {

namespace {

YAML::Node scalar(const std::string& text) { return YAML::Node(text); }

YAML::Node uavNodes(const Scenario& sc, const std::vector<VehicleState>& init) {
  YAML::Node uavs(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < sc.uavs.size(); ++i) {
    const UavSpec& u = sc.uavs[i];
    const VehicleState& st = init[i];
    YAML::Node n;
    n["id"] = u.id;
    if (u.group != 0) n["group"] = u.group;  // only then: a one-formation file reads as always
    YAML::Node off(YAML::NodeType::Sequence);
    off.push_back(scalar(rounded(u.offset.right_m, 0.1)));
    off.push_back(scalar(rounded(u.offset.forward_m, 0.1)));
    off.SetStyle(YAML::EmitterStyle::Flow);
    n["offset_m"] = off;
    YAML::Node in;
    in["x_m"] = scalar(rounded(st.x_m, 0.1));
    in["y_m"] = scalar(rounded(st.y_m, 0.1));
    in["heading_deg"] = scalar(rounded(radToDeg(st.heading_rad), 0.1));
    in["speed_mps"] = scalar(rounded(st.speed_mps, 0.1));
    in["roll_deg"] = scalar(rounded(radToDeg(st.roll_rad), 0.1));
    in.SetStyle(YAML::EmitterStyle::Flow);
    n["initial"] = in;
    uavs.push_back(n);
  }
  return uavs;
}

YAML::Node obstacleNodes(const std::vector<Obstacle>& obstacles) {
  YAML::Node out(YAML::NodeType::Sequence);
  for (const Obstacle& o : obstacles) {
    YAML::Node n;
    n["x_m"] = scalar(rounded(o.x_m, 0.1));
    n["y_m"] = scalar(rounded(o.y_m, 0.1));
    n["radius_m"] = scalar(rounded(o.radius_m, 0.1));
    if (o.moving()) {  // only then: a static obstacle's entry stays as the loader always read it
      n["vx_mps"] = scalar(rounded(o.vx_mps, 0.01));
      n["vy_mps"] = scalar(rounded(o.vy_mps, 0.01));
    }
    n.SetStyle(YAML::EmitterStyle::Flow);
    out.push_back(n);
  }
  return out;
}

// A reference section as the loader reads it (heading to 0.1 deg: draw it so rounded).
YAML::Node referenceNode(const ReferenceDefinition& r) {
  YAML::Node n;
  n["x_m"] = scalar(rounded(r.x_m, 0.1));
  n["y_m"] = scalar(rounded(r.y_m, 0.1));
  n["heading_deg"] = scalar(rounded(radToDeg(r.heading_rad), 0.1));
  n["speed_mps"] = scalar(rounded(r.speed_mps, 0.1));
  YAML::Node turns(YAML::NodeType::Sequence);
  for (const TurnSegment& t : r.turns) {
    YAML::Node tn;
    tn["from_s"] = scalar(rounded(t.from_s, 0.1));
    tn["to_s"] = scalar(rounded(t.to_s, 0.1));
    tn["rate_radps"] = scalar(rounded(t.rate_radps, 1e-6));
    tn.SetStyle(YAML::EmitterStyle::Flow);
    turns.push_back(tn);
  }
  if (!r.turns.empty()) n["turns"] = turns;
  return n;
}

YAML::Node groupNodes(const Scenario& sc) {
  YAML::Node out(YAML::NodeType::Sequence);
  for (const ReferenceDefinition& r : sc.group_references) {
    YAML::Node g;
    g["reference"] = referenceNode(r);
    out.push_back(g);
  }
  return out;
}

}  // namespace

// The base's keys in the base's order, verbatim, but for these four (and `groups`, written
// after `reference` when the draw added further formations to a base without them).
std::string mergedYaml(const std::string& base_yaml, const Scenario& sc,
                       const std::vector<VehicleState>& init) {
  const YAML::Node root = YAML::Load(base_yaml);
  const YAML::Node uavs = uavNodes(sc, init);
  const YAML::Node obstacles = obstacleNodes(sc.obstacles);
  const RandomInitParams& ri = sc.random_init;
  YAML::Node box(YAML::NodeType::Map);
  if (root["random_init"] && root["random_init"].IsMap()) box = YAML::Clone(root["random_init"]);
  box["behind_m"] = scalar(rounded(ri.behind_m, 1));
  box["ahead_m"] = scalar(rounded(ri.ahead_m, 1));
  box["half_width_m"] = scalar(rounded(ri.half_width_m, 1));

  YAML::Node out(YAML::NodeType::Map);
  bool has_obstacles = false, has_box = false;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key == "name") out["name"] = sc.name;
    else if (key == "uavs") out["uavs"] = uavs;
    else if (key == "obstacles") { out["obstacles"] = obstacles; has_obstacles = true; }
    else if (key == "random_init") { out["random_init"] = box; has_box = true; }
    else out[key] = YAML::Clone(kv.second);  // a base's `groups` too (the draws refuse one)
    if (key == "reference" && !root["groups"] && !sc.group_references.empty())
      out["groups"] = groupNodes(sc);  // drawn (head_on): after `reference`
  }
  if (!has_obstacles && !sc.obstacles.empty()) out["obstacles"] = obstacles;
  if (!has_box) out["random_init"] = box;

  YAML::Emitter e;
  e.SetIndent(2);
  e << out;
  if (!e.good()) throw std::runtime_error("scenario generator: YAML emitter: " + e.GetLastError());
  return e.c_str();
}

std::string obstaclesYaml(const std::vector<Obstacle>& obstacles) {
  YAML::Node out(YAML::NodeType::Map);
  out["obstacles"] = obstacleNodes(obstacles);
  YAML::Emitter e;
  e.SetIndent(2);
  e << out;
  if (!e.good()) throw std::runtime_error("obstacle map: YAML emitter: " + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

std::string rounded(double v, double quantum) {
  double r = std::round(v / quantum) * quantum;
  if (r == 0) r = 0;  // no "-0"
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << std::setprecision(12) << r;
  return os.str();
}

std::string text(const std::string& base_yaml, const std::string& base_source,
                 const GeneratorOptions& opt, const GeneratedScenario& g, const Scenario& sc,
                 const std::vector<VehicleState>& init) {
  std::ostringstream doc;
  doc.imbue(std::locale::classic());
  doc << "# " << sc.name << ": generated by skein-scenario from " << base_source << "\n"
      << "#   --uavs " << opt.uavs << " --layout " << toString(opt.layout) << " --obstacles "
      << toString(opt.obstacles) << " --seed " << opt.seed << " (spacing "
      << rounded(g.spacing_m, 0.1) << " m)\n"
      << "# Slots: " << (opt.layout == FormationLayout::kV
                             ? "the base's arrow extended row by row (a wedge on the triangular "
                               "lattice, rows filled from their ends inwards)"
                             : "a square grid, rows filled front to back, the last one centred")
      << "; extent " << rounded(g.extent_m, 0.1) << " m.\n"
      << (opt.obstacles == ObstacleScaling::kScale
              ? "# Obstacles: offsets from the reference path and radii times " +
                    rounded(g.obstacle_scale, 1e-4) +
                    " (formation extent / the base's, at least 1).\n"
              : "# Obstacles: the base's radii, moved out from the reference path by the growth of "
                "the formation's half-width on their side (left " +
                    rounded(g.obstacle_shift_left_m, 0.1) + " m, right " +
                    rounded(g.obstacle_shift_right_m, 0.1) +
                    " m): the gaps between the formation's outer tracks and the obstacles stay "
                    "the base's.\n")
      << "# random_init box: this formation's footprint (its rearmost, foremost and outermost "
         "slots) grown by the base's\n"
      << "#   margins around the base's formation (behind " << rounded(g.box_margin_behind_m, 1)
      << " m, ahead " << rounded(g.box_margin_ahead_m, 1) << " m, to each side "
      << rounded(g.box_margin_side_m, 1) << " m), so the start-to-slot\n"
      << "#   distances stay about the base's at any N.\n"
      << "# Initial states: drawInitialStates(seed " << opt.seed
      << ") from that box (2 d_D apart, clear of the obstacles, none in\n"
      << "#   unavoidable conflict: start_feasibility.hpp), rounded to 0.1 m, 0.1 deg, 0.1 m/s.\n"
      << "# Every other key is the base's, verbatim (its comments are not copied).\n"
      << mergedYaml(base_yaml, sc, init) << "\n";
  return doc.str();
}

}  // namespace skein::scenario_document
