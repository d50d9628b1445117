#include "skein/safety/escape_side.hpp"

#include <cmath>

namespace skein {

int splitSideOf(const Position& uav, const Position& obstacle_centre, double heading_rad) {
  // (p - c) . (the right normal of the heading (sin psi, cos psi))
  const Position d = uav - obstacle_centre;
  return d.x() * std::cos(heading_rad) - d.y() * std::sin(heading_rad) < 0 ? 0 : 1;
}

int chooseEscapeSide(const EscapeSideInputs& in) {
  // Of the turns that clear the obstacle, the one on this UAV's side of the split (its
  // neighbours on that side turn the same way, those across it the other: two UAVs side by side
  // never escape across each other's way), then the one that does not turn into a neighbour's
  // planes, then the one that clears more. Kept while its turn clears (a plan that keeps its
  // rows sits on them: lost only by more than 5 m) and, unless it is the split's side, keeps
  // the planes; changed when the other side does clearly better (50 m).
  const auto clears = [&](int side) { return in.clear_m[side] >= -5.0; };
  const auto crosses = [&](int side) { return in.plane_violation_m[side] > 10.0; };
  const int goal = in.goal;
  int side = in.previous;
  // A side taken away from the split's (that turn did not clear, or a plane was in the way) is
  // given up for the split's once that turn clears by 50 m and keeps the planes: kept, it would
  // lead the UAV round the far side of the obstacle, across its neighbours' way.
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

int chooseMovingEscape(const MovingEscapeInputs& in) {
  const auto clears = [&](int e) { return in.clear_m[e] >= -5.0; };
  const auto crosses = [&](int e) { return in.plane_violation_m[e] > 10.0; };
  auto better = [&](int a, int b) {  // is escape a a better choice than b?
    if (clears(a) != clears(b)) return clears(a);
    if (clears(a) && crosses(a) != crosses(b)) return !crosses(a);
    if (clears(a) && crosses(a) && std::abs(in.plane_violation_m[a] - in.plane_violation_m[b]) > 10.0)
      return in.plane_violation_m[a] < in.plane_violation_m[b];
    return in.clear_m[a] > in.clear_m[b];
  };
  int best = 0;
  for (int e = 1; e < kMovingEscapes; ++e)
    if (better(e, best)) best = e;
  const int prev = in.previous;
  if (prev >= 0 && prev < kMovingEscapes && prev != best) {
    const bool as_good = clears(prev) == clears(best) && crosses(prev) == crosses(best) &&
                         in.clear_m[prev] + 50.0 >= in.clear_m[best];
    if (as_good) return prev;
  }
  return best;
}

}  // namespace skein
