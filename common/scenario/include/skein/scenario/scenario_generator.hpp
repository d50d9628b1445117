#pragma once
// Scenario generator for N UAVs (scale runs): from a base scenario (paper_arrow), a
// scenario with N UAVs whose slots are a V (the paper's arrow, extended) or a grid, the base's
// obstacles scaled to the formation's size, a start box around the formation's footprint with the
// base's margins, and initial states drawn (seeded) by drawInitialStates. Every other key of the base
// (controller, reference, delay, tolerances...) is kept verbatim. Pure: no IO.
//
// Geometry (why: docs/scenarios.md, "Generated scenarios"):
// - Slots lie on the triangular lattice of the base's slot spacing (paper_arrow: 500 m = 2.5 d_D,
//   its smallest slot-to-slot distance), or on a square grid of that spacing.
// - V: rows r = 0, 1, 2, ... of r + 1 slots behind the tip, each row filled from its two ends
//   inwards, so N = 5 is the paper's arrow and larger N an arrow head (a wedge) whose last row
//   is open in the middle. The reference point is the centroid of the full wedge, as it is of the
//   paper's arrow.
// - grid: ceil(sqrt N) columns, rows filled front to back, the last one centred; the reference
//   point at the centre.
// - Obstacles (default, "shift"): the base's radii; each centre is moved away from its nearest
//   point on the reference path by the growth of the formation's half-width on that side, so the
//   formation meets every obstacle at the same time into the mission and its outer slots pass
//   it with the base's gap (paper_arrow: the right wing 100 m from O3's edge). "scale" instead
//   multiplies each centre's offset from the path and its radius by max(1, E_N / E_base),
//   E = the largest distance of a slot from the reference point.
// - Start box (random_init): the formation's footprint (rearmost, foremost and outermost slot
//   in the reference frame) grown by the base's margins (how far the base's box reaches beyond
//   the base's formation behind, ahead and to each side), so the distance from a UAV's start to
//   its slot stays about the base's at any N. The initial states are drawInitialStates' (no UAV in
//   unavoidable conflict, start_feasibility.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "skein/model/reference.hpp"
#include "skein/scenario/generated_scenario.hpp"
#include "skein/scenario/scenario.hpp"

namespace skein {

// "v" / "grid"; throws std::invalid_argument otherwise.
FormationLayout parseFormationLayout(const std::string& name);
// "shift" / "scale"; throws std::invalid_argument otherwise.
ObstacleScaling parseObstacleScaling(const std::string& name);

// The slots of `n` UAVs, ids 1..n in this order (right_m, forward_m in the reference frame).
// Throws std::invalid_argument for n < 1 or spacing_m <= 0.
std::vector<FormationOffset> formationSlots(int n, FormationLayout layout, double spacing_m);

// Generates from the base scenario's text (`base_source` names it in messages). Throws
// ScenarioError for a base that does not load and std::invalid_argument for bad options (naming
// the option, the value and what was expected).
GeneratedScenario generateScenario(const std::string& base_yaml, const std::string& base_source,
                                   const GeneratorOptions& options);

}  // namespace skein
