// The SLSQP driver: NLopt 2.7.1's nlopt_slsqp() (src/algs/slsqp/slsqp.c) for inequality
// constraints only, with its arrays owned by SlsqpSolver instead of malloc'd per call. The
// evaluation order, the sign conventions, the best-point rule and the stopping tests (NLopt's
// stop.c: relative ftol / xtol, maxeval, forced stop) are NLopt's, so the iterates are the same
// up to the round-off of the LSQ subproblem (slsqp_lsq.cpp).
#include "skein/controller/slsqp.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "slsqp_core.h"

namespace skein {

namespace {
// NLopt's relstop() / nlopt_stop_ftol() with ftol_abs = 0.
bool ftolReached(double f, double fold, double reltol) {
  if (nlopt_isinf(fold)) return false;
  return std::fabs(f - fold) < reltol * (std::fabs(f) + std::fabs(fold)) * 0.5 ||
         (reltol > 0 && f == fold);
}
// NLopt's nlopt_stop_x() without weights and with xtol_abs = 0 (its loop then never stops).
bool xtolReached(int n, const double* x, const double* xold, double reltol) {
  double diff = 0, norm = 0;
  for (int i = 0; i < n; ++i) {
    diff += std::fabs(x[i] - xold[i]);
    norm += std::fabs(x[i]);
  }
  return diff < reltol * norm;
}
}  // namespace

SlsqpSolver::SlsqpSolver(int n, int m) : n_(n), m_(m), la_(std::max(m, 1)) {
  skein_slsqp_length_work(&len_w_, &len_jw_, m, 0, n);
  cgrad_.assign(static_cast<size_t>(la_) * (n + 1), 0.0);
  c_.assign(static_cast<size_t>(std::max(m, 1)), 0.0);
  grad_.assign(static_cast<size_t>(n + 1), 0.0);
  xcur_.assign(static_cast<size_t>(n), 0.0);
  xprev_.assign(static_cast<size_t>(n), 0.0);
  cgradtmp_.assign(static_cast<size_t>(std::max(m, 1)) * n, 0.0);
  w_.assign(static_cast<size_t>(len_w_), 0.0);
  jw_.assign(static_cast<size_t>(std::max(len_jw_, 1)), 0);
  lsq_w_.assign(static_cast<size_t>(skein_lsq_workspace(m, n)), 0.0);
}

SlsqpResult SlsqpSolver::minimize(Objective f, Constraints cons, void* data, const double* lb,
                                  const double* ub, double* x, double* minf,
                                  const SlsqpSettings& st) {
  const int n = n_, mpi1 = la_;
  // Fewer rows than sized for: the arrays keep their leading dimension la (SLSQP's own layout).
  const int m_used = st.constraints >= 0 && st.constraints < m_ ? st.constraints : m_;
  int m = m_used, meq = 0, la = la_, ni = n, len_w = len_w_, len_jw = len_jw_;
  slsqpb_state state{};
  state.lsq_w = lsq_w_.data();
  state.lsq_len_w = static_cast<int>(lsq_w_.size());
  double* cgrad = cgrad_.data();
  double* c = c_.data();
  double* grad = grad_.data();
  double* xcur = xcur_.data();
  double* xprev = xprev_.data();
  double* cgradtmp = cgradtmp_.data();
  int mode = 0, prev_mode = 0;
  double acc = 0;  // NLopt does its own convergence tests
  int iter = 0;    // SLSQP's iteration bound off: evaluations are bounded here
  SlsqpResult ret = SlsqpResult::kSuccess;
  bool feasible = false, feasible_cur = false;
  double infeasibility = HUGE_VAL, infeasibility_cur = HUGE_VAL;
  bool want_grad = true;
  double fcur, fprev;
  evaluations_ = 0;
  force_stop_ = false;

  for (int i = 0; i < n; ++i)
    if (lb[i] > ub[i] || x[i] < lb[i] || x[i] > ub[i]) return SlsqpResult::kInvalidArgs;

  std::memcpy(xcur, x, sizeof(double) * n);
  std::memcpy(xprev, x, sizeof(double) * n);
  fprev = fcur = *minf = HUGE_VAL;

  bool evaluate_first = true;  // NLopt: "eval before calling slsqp the first time"
  do {
    bool evaluate = false;
    if (evaluate_first) {
      evaluate_first = false;
      evaluate = true;
      want_grad = true;
    } else {
      skein_slsqp(&m, &meq, &la, &ni, xcur, lb, ub, &fcur, c, grad, cgrad, &acc, &iter, &mode,
                  w_.data(), &len_w, jw_.data(), &len_jw, &state);
      switch (mode) {
        case -1:  // objective and gradient
          if (prev_mode == -2 && !want_grad) break;  // just evaluated this point
          [[fallthrough]];
        case -2:
          want_grad = true;
          [[fallthrough]];
        case 1:  // the gradient only if it is not there yet
          evaluate = true;
          break;
        case 0:  // required accuracy reached
          goto done;
        case 8: {  // positive directional derivative in the line search
          ret = SlsqpResult::kRoundoffLimited;
          if (feasible_cur) {  // NLopt's relaxed test (ftol and xtol times 10)
            if (ftolReached(fcur, state.f0, 10 * st.ftol_rel)) ret = SlsqpResult::kFtolReached;
            else if (xtolReached(n, xcur, state.x0, 10 * st.xtol_rel)) ret = SlsqpResult::kXtolReached;
          }
          goto done;
        }
        case 5:  // singular E in the LSQ subproblem
        case 6:  // singular C in the LSQ subproblem
        case 7:  // rank-deficient equality subproblem (HFTI)
          ret = SlsqpResult::kRoundoffLimited;
          goto done;
        case 4:  // inequality constraints incompatible
        case 3:  // more than 3n iterations in the LSQ subproblem
        case 9:  // more than iter SQP iterations
          ret = SlsqpResult::kFailure;
          goto done;
        default:  // 2: equalities > n; >= 10: workspace too small (cannot happen: sized here)
          ret = SlsqpResult::kInvalidArgs;
          goto done;
      }
    }
    if (evaluate) {
      double* newgrad = want_grad ? grad : nullptr;
      double* newcgrad = want_grad ? cgradtmp : nullptr;
      feasible_cur = true;
      infeasibility_cur = 0;
      fcur = f(xcur, newgrad, data);
      ++evaluations_;
      if (force_stop_) {
        fcur = HUGE_VAL;
        ret = SlsqpResult::kForcedStop;
        goto done;
      }
      if (nlopt_isfinite(fcur)) {
        want_grad = false;
        cons(xcur, c, newcgrad, data);
        if (force_stop_) {
          ret = SlsqpResult::kForcedStop;
          goto done;
        }
        for (int k = 0; k < m_used; ++k) {
          infeasibility_cur = std::max(infeasibility_cur, c[k]);
          feasible_cur = feasible_cur && c[k] <= st.constraint_tol;
          if (newcgrad)
            for (int j = 0; j < n; ++j) cgrad[j * mpi1 + k] = -cgradtmp[k * n + j];
          c[k] = -c[k];  // SLSQP's sign convention: c >= 0
        }
      }
    }
    prev_mode = mode;

    // The best point so far.
    if (nlopt_isfinite(fcur) && ((fcur < *minf && (feasible_cur || !feasible)) ||
                                 (!feasible && infeasibility_cur < infeasibility))) {
      *minf = fcur;
      feasible = feasible_cur;
      infeasibility = infeasibility_cur;
      std::memcpy(x, xcur, sizeof(double) * n);
    }

    // mode == -1 ends a line search: the only place convergence is tested (as in SLSQP).
    if (mode == -1) {
      if (!nlopt_isinf(fprev)) {
        if (ftolReached(fcur, fprev, st.ftol_rel)) ret = SlsqpResult::kFtolReached;
        else if (xtolReached(n, xcur, xprev, st.xtol_rel)) ret = SlsqpResult::kXtolReached;
      }
      fprev = fcur;
      std::memcpy(xprev, xcur, sizeof(double) * n);
    }
    if (st.max_evaluations > 0 && evaluations_ >= st.max_evaluations) ret = SlsqpResult::kMaxEvalReached;
  } while (ret == SlsqpResult::kSuccess);

done:
  if (nlopt_isinf(*minf)) {  // no feasible point: the last point evaluated
    if (nlopt_isinf(fcur)) {
      *minf = fprev;
      std::memcpy(x, xprev, sizeof(double) * n);
    } else {
      *minf = fcur;
      std::memcpy(x, xcur, sizeof(double) * n);
    }
  }
  return ret;
}

}  // namespace skein
