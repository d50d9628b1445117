// The LSQ subproblem of SLSQP: skein_lsq (slsqp_lsq.cpp) against NLopt's original lsq_
// (skein_slsqp_lsq_reference) on random subproblems shaped like the NMPC's: 2N variables,
// 4N rate-like rows, finite bounds on the step.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "slsqp_core.h"

namespace {

class LsqSubproblemTest : public ::testing::Test {
 protected:
  std::mt19937_64 rng{2024};
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  }

  struct Subproblem {
    int n = 0, m = 0, la = 0, nl = 0;
    std::vector<double> l, g, a, b, xl, xu;
  };

  // LDL^T factor with D > 0, rows like the rate limits (+-(z_s - z_{s-2})) and a few dense
  // ones, constraint values that make some rows active, step bounds around zero.
  Subproblem random(int n, int m, bool dense_rows) {
    Subproblem p;
    p.n = n;
    p.m = m;
    p.la = std::max(m, 1);
    p.nl = (n + 1) * n / 2 + 1;
    p.l.assign(static_cast<size_t>(p.nl), 0.0);
    for (int i = 0, k = 0; i < n; k += n - i, ++i) {
      p.l[k] = uniform(0.05, 5.0);
      for (int j = 1; j < n - i; ++j) p.l[k + j] = uniform(-0.8, 0.8);
    }
    p.g.resize(static_cast<size_t>(n + 1));
    for (auto& v : p.g) v = uniform(-3, 3);
    p.a.assign(static_cast<size_t>(p.la) * (n + 1), 0.0);
    p.b.resize(static_cast<size_t>(m));
    for (int r = 0; r < m; ++r) {
      const int col = (r / 2) % n, sign = r % 2 ? -1 : 1;
      if (dense_rows && r % 5 == 0) {
        for (int j = 0; j < n; ++j) p.a[r + j * p.la] = uniform(-1, 1);
      } else {
        p.a[r + col * p.la] = sign;
        if (col >= 2) p.a[r + (col - 2) * p.la] = -sign;
      }
      p.b[r] = uniform(-0.05, 0.4);  // c >= 0 mostly satisfied, some rows tight
    }
    p.xl.resize(static_cast<size_t>(n));
    p.xu.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      p.xl[i] = -uniform(0.0, 1.0);
      p.xu[i] = uniform(0.0, 1.0);
    }
    return p;
  }

  struct Solution {
    int mode = 0;
    std::vector<double> x, y;
  };

  Solution solve(Subproblem p, bool reference) {  // by value: both solvers may scribble
    Solution s;
    s.x.assign(static_cast<size_t>(p.n + 1), 0.0);
    s.y.assign(static_cast<size_t>(p.m + 2 * p.n + 2), 0.0);
    std::vector<double> w(20000, 0.0), lsq_w(static_cast<size_t>(skein_lsq_workspace(p.m, p.n)));
    std::vector<int> jw(1000, 0);
    slsqpb_state state{};
    state.lsq_w = lsq_w.data();
    state.lsq_len_w = static_cast<int>(lsq_w.size());
    int meq = 0;
    if (reference)
      skein_slsqp_lsq_reference(&p.m, &meq, &p.n, &p.nl, &p.la, p.l.data(), p.g.data(), p.a.data(),
                                p.b.data(), p.xl.data(), p.xu.data(), s.x.data(), s.y.data(),
                                w.data(), jw.data(), &s.mode);
    else
      skein_lsq(&state, &p.m, &meq, &p.n, &p.nl, &p.la, p.l.data(), p.g.data(), p.a.data(),
                p.b.data(), p.xl.data(), p.xu.data(), s.x.data(), s.y.data(), w.data(), jw.data(),
                &s.mode);
    return s;
  }
};

TEST_F(LsqSubproblemTest, SameStepAndMultipliersAsNloptsLsq) {
  int solved = 0, active = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + 2 * (trial % 10);  // 2 .. 20 variables (N = 1 .. 10)
    const Subproblem p = random(n, 2 * n, trial % 3 == 0);
    const Solution ref = solve(p, true), fast = solve(p, false);
    ASSERT_EQ(fast.mode, ref.mode) << "trial " << trial;
    if (ref.mode != 1) continue;
    ++solved;
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(fast.x[i], ref.x[i], 1e-7 * (1 + std::abs(ref.x[i]))) << "trial " << trial << " x" << i;
    for (int r = 0; r < p.m + 2 * n; ++r) {
      EXPECT_NEAR(fast.y[r], ref.y[r], 1e-8 * (1 + std::abs(ref.y[r]))) << "trial " << trial << " y" << r;
      active += ref.y[r] > 0;
    }
  }
  EXPECT_GE(solved, 300);
  EXPECT_GE(active, 400) << "the subproblems must exercise active constraints";
}

TEST_F(LsqSubproblemTest, IncompatibleConstraintsAreReportedAsNloptDoes) {
  // x_0 >= 0.5 (row 0: x_0 - 0.5 >= 0) and x_0 <= xu_0 = 0.2: no step satisfies both.
  Subproblem p = random(4, 2, false);
  std::fill(p.a.begin(), p.a.end(), 0.0);
  p.a[0] = 1.0;
  p.b[0] = -0.5;
  p.a[1] = -1.0;
  p.b[1] = 1.0;
  p.xu[0] = 0.2;
  const Solution ref = solve(p, true), fast = solve(p, false);
  EXPECT_EQ(ref.mode, 4);
  EXPECT_EQ(fast.mode, ref.mode);
}

}  // namespace
