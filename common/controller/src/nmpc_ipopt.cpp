// The IPOPT backend of NmpcSolver: the same scaled problem (objective, analytic gradient, the
// 4N linear rate constraints, box bounds), exact first derivatives and a limited-memory
// quasi-Newton Hessian. It exists to compare against; it allocates while solving.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "skein/controller/nmpc.hpp"

namespace skein {

class IpoptNmpcProblem : public Ipopt::TNLP {
 public:
  explicit IpoptNmpcProblem(NmpcSolver& s) : s_(s), n_(2 * s.params_.horizon) {}
  int evaluations = 0;
  double f_final = 0;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac,
                    Ipopt::Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = 2 * n_;
    nnz_jac = 2 * m - 4;  // every row has z_s and z_{s-1}, but the first four rows only z_0
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    const auto& b = s_.params_.bounds;
    for (int i = 0; i < n; ++i) {
      x_l[i] = i % 2 == 0 ? b.speed_min_mps / s_.scale_[i] : -1.0;
      x_u[i] = i % 2 == 0 ? b.speed_max_mps / s_.scale_[i] : 1.0;
    }
    for (int r = 0; r < m; ++r) {
      g_l[r] = -2e19;  // IPOPT's "minus infinity"
      g_u[r] = 0.0;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) std::copy(s_.z_.begin(), s_.z_.begin() + n, x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    ++evaluations;
    f = s_.scaledCost(x, nullptr);
    return std::isfinite(f);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    s_.scaledCost(x, g);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    s_.evaluateRateConstraints(s_.problem_->last_command, x, g, nullptr);
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (!values) {  // structure: the rows of variable col = 2s+i are 4s+2i and 4s+2i+1
      int k = 0;
      for (int r = 0; r < m; ++r) {
        const int col = r / 2;
        rows[k] = r;
        cols[k++] = col;
        if (col >= 2) {
          rows[k] = r;
          cols[k++] = col - 2;
        }
      }
      return true;
    }
    std::vector<double> dense(static_cast<std::size_t>(m * n));
    std::vector<double> c(static_cast<std::size_t>(m));
    s_.evaluateRateConstraints(s_.problem_->last_command, x, c.data(), dense.data());
    int k = 0;
    for (int r = 0; r < m; ++r) {
      const int col = r / 2;
      values[k++] = dense[r * n + col];
      if (col >= 2) values[k++] = dense[r * n + col - 2];
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(x, x + n, s_.z_.begin());
    f_final = obj;
  }

 private:
  NmpcSolver& s_;
  int n_;
};

double NmpcSolver::solveIpopt(SolveResult& r) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", std::getenv("SKEIN_IPOPT_PRINT") ? 5 : 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetNumericValue("tol", 1e-8);
  // Interior point with a quasi-Newton Hessian needs far more iterations than SLSQP
  // evaluations; the bound is kept an order of magnitude above the SLSQP one.
  app->Options()->SetIntegerValue("max_iter", 10 * params_.solver.max_iterations);
  app->Options()->SetNumericValue("max_cpu_time", 10 * params_.solver.max_time_s);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetIntegerValue("limited_memory_max_history", 20);
  app->Options()->SetStringValue("limited_memory_initialization", "scalar2");
  // The applied command must satisfy the bounds and rates exactly, as SLSQP's does.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-9);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    r.status = SolverStatus::kFailed;
    return 0.0;
  }
  Ipopt::SmartPtr<IpoptNmpcProblem> nlp = new IpoptNmpcProblem(*this);
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
  r.nlopt_result = static_cast<int>(st);
  r.evaluations = nlp->evaluations;
  switch (st) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level: r.status = SolverStatus::kConverged; break;
    case Ipopt::Maximum_Iterations_Exceeded: r.status = SolverStatus::kMaxIterations; break;
    case Ipopt::Maximum_CpuTime_Exceeded: r.status = SolverStatus::kMaxTime; break;
    default: r.status = SolverStatus::kFailed; break;
  }
  return nlp->f_final;
}

}  // namespace skein
