#include "skein/safety/escape_side.hpp"

#include <cmath>

namespace skein {

int slotSideOf(const Position& uav, const Position& obstacle_centre, const Position& goal) {
  const Position to_obstacle = obstacle_centre - uav;
  const Position to_goal = goal - uav;
  if (to_goal.dot(to_obstacle) <= 0) return -1;
  // Headings are clockwise from y: the goal left of the obstacle has a positive cross product.
  const double cross = to_obstacle.x() * to_goal.y() - to_obstacle.y() * to_goal.x();
  return cross > 0 ? 0 : 1;
}

int splitSideOf(const Position& uav, const Position& obstacle_centre, double heading_rad) {
  // (p - c) . (the right normal of the heading (sin psi, cos psi))
  const Position d = uav - obstacle_centre;
  return d.x() * std::cos(heading_rad) - d.y() * std::sin(heading_rad) < 0 ? 0 : 1;
}

int chooseEscapeSide(const EscapeSideInputs& in) {
  // Of the turns that clear the obstacle, the one that does not turn into a neighbour (its
  // planes: two UAVs heading for the same obstacle must not escape towards each other), then the
  // one towards the slot (passing the obstacle on the slot's side), then the one that clears
  // more. Kept while its turn clears (a plan that keeps its rows sits on them: lost only by more
  // than 5 m) and keeps the planes; changed when the other side does clearly better (50 m).
  const auto clears = [&](int side) { return in.clear_m[side] >= -5.0; };
  const auto crosses = [&](int side) { return in.plane_violation_m[side] > 10.0; };
  const int goal = in.goal;
  int side = in.previous;
  // A side taken away from the slot (a neighbour was in the way when it was chosen) is given
  // up for the slot's side once that turn clears by 50 m and keeps the planes: kept, it would
  // lead the UAV round the far side of the obstacle, long after the neighbour has passed.
  const bool to_goal = goal >= 0 && side == 1 - goal && in.clear_m[goal] >= 50.0 && !crosses(goal);
  const bool keep = side >= 0 && clears(side) && !to_goal &&
                    !(side != goal && crosses(side) && clears(1 - side) &&
                      in.plane_violation_m[1 - side] + 50.0 < in.plane_violation_m[side]);
  if (keep) return side;
  if (side >= 0 && !clears(side) && !(in.clear_m[1 - side] > in.clear_m[side] + 50.0))
    return side;  // neither turn clears by much: stay on the side already taken
  auto better = [&](int a, int b) {  // is side a a better choice than b?
    if (clears(a) != clears(b)) return clears(a);
    if (!clears(a)) return in.clear_m[a] > in.clear_m[b];
    if (goal >= 0) return a == goal;
    if (std::abs(in.plane_violation_m[a] - in.plane_violation_m[b]) > 10.0)
      return in.plane_violation_m[a] < in.plane_violation_m[b];
    return in.clear_m[a] > in.clear_m[b];
  };
  return better(1, 0) ? 1 : 0;
}

}  // namespace skein
