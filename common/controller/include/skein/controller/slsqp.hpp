#pragma once
// SLSQP (Kraft 1988/1994) with every array sized once: NLopt 2.7.1's C translation of the
// algorithm (common/third_party/nlopt_slsqp) driven by a port of NLopt's nlopt_slsqp() loop,
// minus its per-call malloc, with a faster LSQ subproblem (slsqp_lsq.cpp). Same iterates as
// NLopt's NLOPT_LD_SLSQP up to round-off (tested), no heap allocation after construction.
#include <vector>

namespace skein {

// The driver's outcome, with NLopt's nlopt_result values so that callers map both alike.
enum class SlsqpResult : int {
  kFailure = -1,
  kInvalidArgs = -2,
  kRoundoffLimited = -4,
  kForcedStop = -5,
  kSuccess = 1,
  kFtolReached = 3,
  kXtolReached = 4,
  kMaxEvalReached = 5,
};

struct SlsqpSettings {
  double ftol_rel = 0;   // NLopt's ftol_rel (0: off)
  double xtol_rel = 0;   // NLopt's xtol_rel (0: off)
  int max_evaluations = 0;       // NLopt's maxeval (<= 0: no bound)
  double constraint_tol = 0;     // a point is feasible when every c_i(x) <= constraint_tol
  int constraints = -1;          // rows of c used in this call, <= m (< 0: all m)
};

class SlsqpSolver {
 public:
  // f(x, grad): the objective; grad (n) is null when only the value is wanted.
  using Objective = double (*)(const double* x, double* grad, void* data);
  // c(x, result, jac): m inequality constraints c_i(x) <= 0; jac (m x n, row-major) may be null.
  using Constraints = void (*)(const double* x, double* result, double* jac, void* data);

  // n variables, m inequality constraints (besides the bounds). Allocates everything here.
  SlsqpSolver(int n, int m);

  // Minimises f from x (which must lie within [lb, ub]) subject to c(x) <= 0; x and *minf
  // receive the best point found (NLopt's rule: the lowest feasible value). Never allocates.
  SlsqpResult minimize(Objective f, Constraints c, void* data, const double* lb, const double* ub,
                       double* x, double* minf, const SlsqpSettings& settings);

  // Stops the current minimize() after the evaluation in progress (as nlopt_force_stop).
  void forceStop() { force_stop_ = true; }
  int evaluations() const { return evaluations_; }
  int variables() const { return n_; }
  int constraints() const { return m_; }

 private:
  int n_, m_, la_, len_w_ = 0, len_jw_ = 0;
  int evaluations_ = 0;
  bool force_stop_ = false;
  // NLopt's work array, split as nlopt_slsqp() does: cgrad (la x (n+1), column-major), c (m),
  // grad (n+1), xcur, xprev (n), cgradtmp (m x n), w (len_w); jw (len_jw).
  std::vector<double> cgrad_, c_, grad_, xcur_, xprev_, cgradtmp_, w_;
  std::vector<double> lsq_w_;  // workspace of the LSQ subproblem (slsqp_lsq.cpp)
  std::vector<int> jw_;
};

}  // namespace skein
