// The start manoeuvres' joint assignment (start_manoeuvre.hpp).
#include "skein/safety/start_manoeuvre.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skein {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Least distance of manoeuvres (i, j) over samples [from, to], at the samples.
double leastDistance(const EscapeSet& a, int i, const EscapeSet& b, int j, int from, int to) {
  double d = kInf;
  for (int s = from; s <= to; ++s) d = std::min(d, (a.at(i, s) - b.at(j, s)).norm());
  return d;
}

struct Search {
  const std::vector<EscapeSet>& sets;
  const StartFeasibility* test;
  std::vector<std::vector<int>> candidates;  // per UAV: obstacle-clear manoeuvres, level first
  int lookahead = 0, max_handover = 0;
  double separation_m = 0;  // the planes'
  long budget = 0;
  std::vector<int> chosen;
  std::vector<int> handover;  // per UAV: the latest handover its pairs with earlier UAVs need

  // The first step h such that (i, j) are separation_m apart over [h - 1, h - 1 + lookahead]
  // (the plans of step h - 1, which the planes of step h are drawn from), or -1 beyond
  // max_handover.
  int handoverOf(int a, int i, int b, int j) const {
    for (int h = 0; h <= max_handover; ++h) {
      const int from = std::max(0, h - 1);
      if (leastDistance(sets[a], i, sets[b], j, from, from + lookahead) >= separation_m) return h;
    }
    return -1;
  }

  bool assign(int u, int h_so_far) {
    if (u == static_cast<int>(sets.size())) {
      handover.assign(1, h_so_far);
      return true;
    }
    for (int m : candidates[u]) {
      int h = h_so_far;
      bool ok = true;
      for (int v = 0; v < u && ok; ++v) {
        if (--budget < 0) return false;
        if (!test->pairsApart(sets[u], m, sets[v], chosen[v])) ok = false;
        else {
          const int hv = handoverOf(u, m, v, chosen[v]);
          ok = hv >= 0;
          h = std::max(h, hv);
        }
      }
      if (!ok) continue;
      chosen[u] = m;
      if (assign(u + 1, h)) return true;
      if (budget < 0) return false;
    }
    return false;
  }
};

// Some pair, both level at the held speed (manoeuvre 0), within r over the first look-ahead.
// (Asking only for pairs too close in time for the planes to part them, by the lateral reach of
// a turn at the roll bound, let tight_start seed 12 meet at 20 m.)
bool levelFlightConflict(const std::vector<EscapeSet>& sets, int lookahead, double r) {
  const int n = static_cast<int>(sets.size());
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if ((sets[a].at(0, 0) - sets[b].at(0, 0)).norm() < r + sets[a].reach_m + sets[b].reach_m &&
          leastDistance(sets[a], 0, sets[b], 0, 0, std::min(lookahead, sets[a].steps)) < r)
        return true;
  return false;
}

// The widest separation over the whole horizon that some assignment keeps: the planes' r first,
// then 2 / 3, 1 / 3 and 1 / 6 of the way from the test's to it, then the test's (2 d_M + its
// margin). True with search.chosen and search.handover set to the first found.
bool searchWidest(Search& search, const std::vector<Obstacle>& obstacles,
                  const ControllerParams& params, const FeasibilityOptions& options, long budget) {
  const double narrow_m = search.test->separationM(), r = search.separation_m;
  for (const double f : {1.0, 2.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0, 0.0}) {
    FeasibilityOptions tier = options;
    tier.separation_margin_m += f * std::max(0.0, r - narrow_m);
    const StartFeasibility tier_test(obstacles, params, tier);
    Search attempt = search;
    attempt.test = &tier_test;
    attempt.budget = f > 0 ? budget / 8 : budget / 2;
    if (attempt.assign(0, 0)) {
      search.chosen = attempt.chosen;
      search.handover = attempt.handover;
      return true;
    }
  }
  return false;
}

}  // namespace

StartManoeuvres planStartManoeuvres(const std::vector<VehicleState>& starts,
                                    const std::vector<Obstacle>& obstacles,
                                    const ControllerParams& params,
                                    const FeasibilityOptions& options, long budget) {
  StartManoeuvres out;
  if (!params.safe() || starts.size() < 2) return out;
  const StartFeasibility test(obstacles, params, options);
  const int n = static_cast<int>(starts.size());
  const int L = params.safety.lookahead_steps;
  const double r = params.safety.separation_m;
  std::vector<EscapeSet> sets;
  sets.reserve(starts.size());
  for (const VehicleState& s : starts) sets.push_back(test.escapes(s));
  out.needed = levelFlightConflict(sets, L, r);
  auto pathsOf = [&](const std::vector<int>& manoeuvre) {
    out.paths.resize(starts.size());
    for (int u = 0; u < n; ++u) {
      auto& path = out.paths[static_cast<std::size_t>(u)];
      path.resize(static_cast<std::size_t>(L + 1));
      for (int s = 0; s <= L; ++s)
        path[static_cast<std::size_t>(s)] = sets[static_cast<std::size_t>(u)].at(manoeuvre[u], std::min(s, test.steps()));
    }
  };
  if (!out.needed) {
    pathsOf(std::vector<int>(starts.size(), 0));
    return out;
  }
  Search search{sets, &test, {}, L, std::min(2 * L, test.steps() - L), r, budget, {}, {}};
  const int family = static_cast<int>(escapeFamily().size());
  search.candidates.resize(starts.size());
  for (int u = 0; u < n; ++u)
    for (int m = 0; m < family; ++m)
      if (sets[static_cast<std::size_t>(u)].clearOfObstacles(m)) search.candidates[u].push_back(m);
  search.chosen.assign(starts.size(), 0);
  if (search.max_handover < 0 || !searchWidest(search, obstacles, params, options, budget)) {
    // No joint assignment (or none within the budget): the plans of stamp -1 are still where
    // each would fly level, so that the planes of step 0 see the conflict instead of being
    // drawn blind (generated V of 30, seed 88: two UAVs 421 m apart met at 19 m at 3.2 s).
    pathsOf(std::vector<int>(starts.size(), 0));
    return out;
  }
  out.found = true;
  out.manoeuvre = search.chosen;
  // At least step 0: the NMPC then starts from the manoeuvre as its committed plan (its warm
  // start), not from a guess that may not reach the planes' side in time.
  out.handover_step = std::max(1, search.handover[0]);
  pathsOf(out.manoeuvre);
  out.min_separation_m = kInf;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      out.min_separation_m = std::min(out.min_separation_m,
                                      leastDistance(sets[a], out.manoeuvre[a], sets[b],
                                                    out.manoeuvre[b], 0, test.steps()));
  return out;
}

}  // namespace skein
