#pragma once
// Safe mode: which way a UAV turns away from a near obstacle on its escape turn (the turn its
// clearance rows are checked on, safe_controller_rows.cpp). Pure: geometry and the two turns'
// predicted clearances and plane violations in, a side out.
#include "skein/model/types.hpp"

namespace skein {

struct EscapeSideInputs {
  int previous = -1;                     // the side taken at k - 1: 0 left, 1 right, -1 none
  double clear_m[2] = {0, 0};            // least clearance of the left / right turn from the margin
  double plane_violation_m[2] = {0, 0};  // how far each turn crosses a neighbour's plane
  int goal = -1;                         // the side of the split (splitSideOf), -1 none
};

// The side of the line through the obstacle's centre along the formation's heading that the UAV
// is on: 0 (escape left) left of it, 1 right. The obstacle splits the formation along that
// line, so two UAVs side by side never escape across each other's way.
int splitSideOf(const Position& uav, const Position& obstacle_centre, double heading_rad);

int chooseEscapeSide(const EscapeSideInputs& in);

// Against a group with a moving obstacle: which of the escapes (LookaheadKind 1 + e, e <
// kMovingEscapes) the rows are checked on. There is no split to follow (the obstacle crosses the
// formation's way); of the escapes that clear it, one that crosses no neighbour's plane, then
// the one that clears most. The escape taken at k - 1 is kept while it clears and crosses no
// plane, unless another clears by 50 m more.
constexpr int kMovingEscapes = 6;
struct MovingEscapeInputs {
  int previous = -1;  // the escape taken at k - 1, -1 none
  double clear_m[kMovingEscapes] = {};
  double plane_violation_m[kMovingEscapes] = {};
};
int chooseMovingEscape(const MovingEscapeInputs& in);

}  // namespace skein
