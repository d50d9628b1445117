#pragma once
// The reference path as a polyline, and distances to it: how the generators place obstacles
// relative to the path the formation's reference point flies. Pure.
#include <vector>

#include "skein/model/types.hpp"
#include "skein/scenario/scenario_spec.hpp"

namespace skein {

// A long straight run-up behind the start (obstacles behind the start, like paper_arrow's O2,
// project onto it) and the reference point every second of the scenario's duration.
std::vector<Position> referencePolyline(const Scenario& scenario);

// The point of the polyline nearest to c; *tangent (if given) the unit direction of its segment.
Position nearestOnPolyline(const std::vector<Position>& pts, const Position& c,
                           Position* tangent = nullptr);
double distanceToPolyline(const std::vector<Position>& pts, const Position& c);

}  // namespace skein
