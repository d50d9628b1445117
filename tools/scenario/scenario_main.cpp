// skein-scenario: generates a scenario of N UAVs (V or grid of slots, the base's obstacles scaled
// to the formation, a start box around the formation with the base's margins, seeded initial
// states) from a base scenario such as deploy/scenarios/paper_arrow.yaml. The output loads with
// loadScenario.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "skein/process/cli.hpp"
#include "skein/protocol/exit_codes.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_families.hpp"
#include "skein/scenario/scenario_generator.hpp"

namespace {

// To `out_path` ('-': standard output); the exit code.
int writeScenario(const std::string& out_path, const std::string& yaml) {
  if (out_path == "-") {
    std::cout << yaml;
    std::cout.flush();
    if (!std::cout) {
      std::fprintf(stderr, "skein-scenario: error: cannot write to standard output\n");
      return skein::kExitRunFailed;
    }
  } else {
    // Written next to the target and renamed, so a reader never sees half a file.
    const std::string tmp = out_path + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << yaml;
      out.close();
      if (!out) {
        std::fprintf(stderr, "skein-scenario: error: %s: cannot write\n", tmp.c_str());
        std::remove(tmp.c_str());
        return skein::kExitBadInput;
      }
    }
    if (std::rename(tmp.c_str(), out_path.c_str()) != 0) {
      std::fprintf(stderr, "skein-scenario: error: %s: cannot write\n", out_path.c_str());
      std::remove(tmp.c_str());
      return skein::kExitBadInput;
    }
  }
  return skein::kExitOk;
}

// --help's description.
const char* const kDescription =
    "skein-scenario: generate a scenario of N UAVs from a base scenario.\n"
    "Slots: --layout v extends the base's arrow row by row (a wedge on the triangular lattice of "
    "the base's slot spacing; N = 5 is paper_arrow's arrow), --layout grid a square grid. "
    "Obstacles (--obstacles shift, default): the base's radii, moved out from the reference path by "
    "the growth of the formation's half-width on their side; --obstacles scale multiplies their "
    "offsets from the path and radii by max(1, formation extent / the base's). Start box (random_init): "
    "the formation's footprint grown by the base's margins around its own formation, so the "
    "distances from the starts to the slots stay the base's at any N. Initial states: "
    "drawInitialStates(--seed), at least 2 d_D apart, clear of every obstacle and in no "
    "unavoidable conflict. Every other key of the base is kept.\n"
    "--family NAME instead draws a sweep family's world for --seed from the base (no --uavs): "
    "large_obstacles, obstacle_field, popup, moving, tight_start or head_on (ranges: skein-sweep --help and "
    "docs/campaigns.md); its starts are not screened by the start-feasibility test (the loader's "
    "warnings name the conflicts). popup also writes its map update, obstacles_at_STEP.yaml, in the "
    "folder of --out (the current folder with '-'), for skein-sim --obstacles-at STEP:FILE.\n"
    "Exit code 0 on success, 2 for bad input.";

// The command line.
struct Command {
  std::string base_path, out_path, layout_name = "v", obstacles_name = "shift", name, family;
  int uavs = 0;
  std::uint64_t seed = 1;
  double spacing_m = 0;
  bool quiet = false;
};

void addOptions(CLI::App& app, Command& c) {
  app.add_option("--base", c.base_path, "Base scenario YAML (e.g. deploy/scenarios/paper_arrow.yaml)")
      ->required();
  app.add_option("--uavs,-n", c.uavs, "Number of UAVs, 1 to 128 (required unless --family)");
  app.add_option("--family", c.family, "A sweep family's world instead (see above)");
  app.add_option("--layout", c.layout_name, "Slot layout: v or grid (default v)");
  app.add_option("--obstacles", c.obstacles_name,
                 "Obstacles for the bigger formation: shift (default) or scale");
  app.add_option("--seed", c.seed, "Seed of the initial-state draw (default 1)");
  app.add_option("--spacing-m", c.spacing_m,
                 "Slot spacing in m (default: the base's smallest slot distance; must exceed 2 d_D)");
  app.add_option("--name", c.name, "Scenario name (default <base>_<layout>_n<N>_s<seed>)");
  app.add_option("--out,-o", c.out_path, "Output YAML file ('-' for standard output)")->required();
  app.add_flag("--quiet,-q", c.quiet, "Print only errors");
}

std::string slurpBase(const Command& c) {
  std::ifstream in(c.base_path, std::ios::binary);
  if (!in) throw skein::ScenarioError(c.base_path + ": cannot open scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// --family: the scenario to --out and the map update beside it; the exit code.
int writeFamily(const Command& c) {
  std::string yaml, map_path, map_yaml;
  skein::Scenario written;
  try {
    if (c.uavs != 0) throw std::invalid_argument("--uavs " + std::to_string(c.uavs) + ": not with --family");
    const std::string base = slurpBase(c);
    const skein::FamilyDraw d =
        skein::drawFamily(skein::parseScenario(base, c.base_path), skein::parseFamily(c.family), c.seed);
    yaml = skein::familyScenarioYaml(base, c.base_path, d);
    written = skein::parseScenario(yaml, c.out_path);  // loads back (warnings: its conflicts)
    if (d.map_update) {
      const std::string dir = c.out_path == "-" ? "." : std::filesystem::path(c.out_path).parent_path().string();
      map_path = (dir.empty() ? std::string(".") : dir) + "/obstacles_at_" + std::to_string(d.map_update->step) + ".yaml";
      map_yaml = skein::familyMapYaml(d);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-scenario: error: --family %s: %s\n", c.family.c_str(), e.what());
    return skein::kExitBadInput;
  }
  if (const int rc = writeScenario(c.out_path, yaml); rc != skein::kExitOk) return rc;
  if (!map_path.empty()) {
    if (const int rc = writeScenario(map_path, map_yaml); rc != skein::kExitOk) return rc;
    if (!c.quiet) std::fprintf(stderr, "skein-scenario: map update: %s\n", map_path.c_str());
  }
  for (const std::string& w : written.warnings) std::fprintf(stderr, "skein-scenario: warning: %s\n", w.c_str());
  for (const std::string& w : written.formation_warnings)
    std::fprintf(stderr, "skein-scenario: warning: %s\n", w.c_str());
  return skein::kExitOk;
}

// The scenario of the command line; throws on bad input.
skein::GeneratedScenario generate(const Command& c) {
  skein::GeneratorOptions opt;
  opt.uavs = c.uavs;
  opt.layout = skein::parseFormationLayout(c.layout_name);
  opt.obstacles = skein::parseObstacleScaling(c.obstacles_name);
  opt.seed = c.seed;
  opt.spacing_m = c.spacing_m;
  opt.name = c.name;
  std::ifstream in(c.base_path, std::ios::binary);
  if (!in) throw skein::ScenarioError(c.base_path + ": cannot open scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return skein::generateScenario(text.str(), c.base_path, opt);
}

void printSummary(const Command& c, const skein::GeneratedScenario& g) {
  std::fprintf(stderr,
               "skein-scenario: %s: %d UAVs, layout %s, seed %llu, spacing %.1f m, extent %.1f m, "
               "obstacles %s (x%.4f, out left %.1f m, right %.1f m), start box: the formation "
               "+ %.0f m behind, %.0f m ahead, %.0f m to each side\n",
               c.out_path == "-" ? "(stdout)" : c.out_path.c_str(), c.uavs, c.layout_name.c_str(),
               static_cast<unsigned long long>(c.seed), g.spacing_m, g.extent_m, c.obstacles_name.c_str(),
               g.obstacle_scale, g.obstacle_shift_left_m, g.obstacle_shift_right_m, g.box_margin_behind_m,
               g.box_margin_ahead_m, g.box_margin_side_m);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription};
  Command c;
  addOptions(app, c);
  if (const auto rc = skein::parseCommandLine(app, argc, argv)) return *rc;
  if (!c.family.empty()) return writeFamily(c);

  skein::GeneratedScenario g;
  try {
    g = generate(c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-scenario: error: %s\n", e.what());
    return skein::kExitBadInput;
  }

  if (const int rc = writeScenario(c.out_path, g.yaml); rc != skein::kExitOk) return rc;
  if (!c.quiet) printSummary(c, g);
  // The loader's warnings on the file as written (drawn starts pass the feasibility test with
  // margins that cover the rounding, so there should be none).
  for (const std::string& w : g.scenario.warnings)
    std::fprintf(stderr, "skein-scenario: warning: %s\n", w.c_str());
  for (const std::string& w : g.scenario.formation_warnings)  // a big formation in the base's turn
    std::fprintf(stderr, "skein-scenario: warning: %s\n", w.c_str());
  return skein::kExitOk;
}
