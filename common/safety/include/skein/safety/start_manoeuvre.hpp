#pragma once
// The start manoeuvres (docs/safe-mode.md, item 9): at t = 0 no UAV has its neighbours' plans
// yet, and the separating planes start from first plans made blind of each other. Two UAVs that
// start a few hundred metres apart, closing at up to 400 m/s, have met before the planes can
// part them. When some pair would come within the planes' separation over the first look-ahead
// (flying level at their held speeds), every UAV flies one manoeuvre of the escape family
// (start_feasibility.hpp) from t = 0, chosen jointly so that every pair stays 2 d_M + the test's
// margin apart over the test's horizon, until the handover step: from there on the manoeuvres'
// trajectories are the planes' separation apart over a published look-ahead, so the planes the
// NMPC then draws from them can be kept. Every UAV computes the same assignment from the same
// data (the mission's initial states, the map at t = 0): no exchange is needed.
// Pure: no IO, no global state.
#include <vector>

#include "skein/safety/start_feasibility.hpp"

namespace skein {

struct StartManoeuvres {
  bool needed = false;            // some pair comes within separation_m over the first look-ahead
  bool found = false;             // an assignment exists (then `manoeuvre` and `handover_step`)
  std::vector<int> manoeuvre;     // per UAV: its index in escapeFamily()
  int handover_step = 0;          // the NMPC flies from this step on
  double min_separation_m = 0;    // the assignment's least pair distance over the test's horizon
  // Per UAV, its manoeuvre's positions at t = s dt_s, s = 0..lookahead_steps (level at the held
  // speed when not needed or not found): what every UAV takes as the others' plans before the
  // first ones come in (UavAgentCore).
  std::vector<std::vector<Position>> paths;
};

// The joint assignment for `starts` among `obstacles` (the map at t = 0), the first one found by
// a depth-first search over the family (level at the held speed first) with at most `budget`
// pair checks; not found when none exists within it or none hands over within
// 2 lookahead_steps. Safe mode only (paper mode: never needed).
StartManoeuvres planStartManoeuvres(const std::vector<VehicleState>& starts,
                                    const std::vector<Obstacle>& obstacles,
                                    const ControllerParams& params,
                                    const FeasibilityOptions& options, long budget = 5000000);

}  // namespace skein
