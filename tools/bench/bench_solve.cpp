// Solving the recorded instances with each solver variant, and the figures of the results.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "bench.hpp"
#include "skein/allocation_counter.hpp"
#include "skein/model/percentile.hpp"

namespace skein::bench {

namespace {

// The variants compared (bench.json "solve"), in their order there.
const Variant kVariants[] = {{"default", true, true, SolverBackend::kSlsqp},
                             {"finite_difference", false, true, SolverBackend::kSlsqp},
                             {"cold_start", true, false, SolverBackend::kSlsqp},
                             {"ipopt", true, true, SolverBackend::kIpopt}};

double threadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

const Variant& variant(const std::string& name) {
  for (const Variant& v : kVariants)
    if (v.name == name) return v;
  throw std::invalid_argument("no solver variant '" + name + "'");
}

// Solves every instance with every variant, interleaved (instance by instance, repeat by repeat,
// variant by variant), so that the ratios between variants do not depend on how fast this VM
// happens to be during one variant's pass. Per instance the fastest of `repeats` counts.
// Returns [variant][instance].
std::vector<std::vector<Timed>> solveAll(const std::vector<Instance>& instances,
                                         const std::vector<Variant>& variants, int repeats) {
  const std::size_t nv = variants.size();
  std::vector<std::vector<Timed>> best(nv, std::vector<Timed>(instances.size()));
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const Instance& in = instances[i];
    std::vector<std::unique_ptr<NmpcSolver>> solvers;
    std::vector<std::unique_ptr<SafetyRows>> rows;  // in.safety for each solver
    for (const Variant& v : variants) {
      ControllerParams p = in.params;
      p.solver.analytic_gradients = v.analytic;
      p.solver.backend = v.backend;
      if (v.backend == SolverBackend::kIpopt) p.solver.max_time_s = 1.0;
      solvers.push_back(std::make_unique<NmpcSolver>(p, p.safe() ? kMaxSafetyRows : 0));
      rows.push_back(std::make_unique<SafetyRows>(*solvers.back()));
      rows.back()->bind(in.problem, in.safety);
    }
    std::vector<double> t_best(nv, 1e300);
    for (std::size_t k = 0; k < nv; ++k) best[k][i].cpu_us = 1e300;
    for (int r = 0; r < repeats; ++r)
      for (std::size_t k = 0; k < nv; ++k) {
        const double cpu0 = threadCpuUs();
        const SolveResult res =
            solvers[k]->solve(in.problem, variants[k].warm ? in.warm : in.cold, rows[k].get());
        best[k][i].cpu_us = std::min(best[k][i].cpu_us, threadCpuUs() - cpu0);
        if (res.solve_us < t_best[k]) {
          t_best[k] = res.solve_us;
          best[k][i].result = res;
        }
      }
  }
  return best;
}

// The cost of each result (NaN for a failure): what the other variants are compared with.
std::vector<double> costsOf(const std::vector<Timed>& results) {
  std::vector<double> c;
  for (const Timed& t : results) c.push_back(isFailure(t.result.status) ? std::nan("") : t.result.cost);
  return c;
}

// The figures of one variant's results over the instances whose kind is `kind` (all when
// empty); costs relative to reference_costs (none when null).
nlohmann::json summarise(const std::vector<Instance>& instances, const std::vector<Timed>& results,
                         const std::vector<double>* reference_costs, const std::string& kind) {
  std::vector<double> times, cpu, evals;
  int failures = 0, time_bound = 0;
  double worst_rel = 0;
  for (std::size_t i = 0; i < instances.size(); ++i) {
    if (!kind.empty() && instances[i].kind != kind) continue;
    const SolveResult& r = results[i].result;
    failures += isFailure(r.status);
    time_bound += r.status == SolverStatus::kMaxTime;
    times.push_back(r.solve_us);
    cpu.push_back(results[i].cpu_us);
    evals.push_back(r.evaluations);
    if (!reference_costs) continue;
    const double cost = isFailure(r.status) ? std::nan("") : r.cost, ref = (*reference_costs)[i];
    const double rel = std::abs(cost - ref) / std::max(1.0, std::abs(ref));
    worst_rel = std::isfinite(rel) ? std::max(worst_rel, rel) : 1e300;
  }
  return {{"p50_us", percentile(times, 50).value_or(0)},
          {"p99_us", percentile(times, 99).value_or(0)},
          {"max_us", percentile(times, 100).value_or(0)},
          {"cpu_p50_us", percentile(cpu, 50).value_or(0)},
          {"cpu_p99_us", percentile(cpu, 99).value_or(0)},
          {"iterations_p50", percentile(evals, 50).value_or(0)},
          {"iterations_mean", std::accumulate(evals.begin(), evals.end(), 0.0) /
                                  static_cast<double>(std::max<std::size_t>(1, evals.size()))},
          {"iterations_max", evals.empty() ? 0.0 : *std::max_element(evals.begin(), evals.end())},
          {"cost_rel_diff", worst_rel},
          {"same_optimum", worst_rel <= 1e-3},
          {"failures", failures},
          {"time_bound_hits", time_bound},  // stopped by max_time_s (CPU), its point kept
          {"instances", static_cast<int>(times.size())}};
}

// Per kind: instances recorded (and from which source), solve figures of `results`, and in
// safe mode the rows (p50 / max per instance, all and binding).
void describeKinds(const std::vector<Instance>& instances, const std::vector<Timed>& results,
                   AvoidanceMode mode, nlohmann::json& out) {
  for (const std::string& kind : kindsOf(mode)) {
    std::map<std::string, int> by_source;
    std::vector<double> plane, circle, active_plane, active_circle;
    for (const Instance& in : instances) {
      if (in.kind != kind) continue;
      ++by_source[in.source];
      plane.push_back(in.plane_rows);
      circle.push_back(in.circle_rows);
      active_plane.push_back(in.active_plane_rows);
      active_circle.push_back(in.active_circle_rows);
    }
    out["instances_by_kind"][kind] = static_cast<int>(plane.size());
    out["instances_by_source"][kind] = by_source;
    if (plane.empty()) continue;
    out["solve_by_kind"][kind] = summarise(instances, results, nullptr, kind);
    if (mode != AvoidanceMode::kSafe) continue;
    auto stats = [](const std::vector<double>& v) {
      return nlohmann::json{{"p50", percentile(v, 50).value_or(0)}, {"max", percentile(v, 100).value_or(0)}};
    };
    out["rows_by_kind"][kind] = {{"plane", stats(plane)},
                                 {"circle", stats(circle)},
                                 {"active_plane", stats(active_plane)},
                                 {"active_circle", stats(active_circle)}};
  }
}

// The default solver over the uniform sample of every UAV step: "solve_every_step", and the
// kinds in that sample, "every_step_kinds".
void describeEveryStep(const Recording& run, int repeats, nlohmann::json& out) {
  const std::vector<Timed> results = solveAll(run.every_step, {variant("default")}, repeats)[0];
  out["solve_every_step"] = summarise(run.every_step, results, nullptr);
  std::map<std::string, int> kinds;
  for (const Instance& in : run.every_step) ++kinds[in.kind];
  out["every_step_kinds"] = kinds;
}

nlohmann::json allocationFigures(const StepAllocations& a) {
  return {{"steps", a.steps},
          {"allocations", a.allocations},
          {"per_step", static_cast<double>(a.allocations) / static_cast<double>(std::max(1L, a.steps))},
          {"plans_received", a.plans},
          {"per_plan_received",
           static_cast<double>(a.plan_allocations) / static_cast<double>(std::max(1L, a.plans))},
          {"warmup_steps", kWarmupSteps}};
}

long countAllocations(const std::vector<Instance>& instances, int solves) {
  // Steady state: one solver per controller, sized once, then `solves` solves.
  const ControllerParams& p = instances.front().params;
  NmpcSolver solver(p, p.safe() ? kMaxSafetyRows : 0);
  SafetyRows rows(solver);
  for (int i = 0; i < 50; ++i) {
    const Instance& in = instances[i % instances.size()];
    solver.solve(in.problem, in.warm, &rows.bind(in.problem, in.safety));
  }
  const AllocationCount allocations;
  for (int i = 0; i < solves; ++i) {
    const Instance& in = instances[i % instances.size()];
    solver.solve(in.problem, in.warm, &rows.bind(in.problem, in.safety));
  }
  return allocations.count();
}

}  // namespace skein::bench

namespace skein::bench {

void describeFamilies(const std::string& dir, const std::vector<std::uint64_t>& seeds, int per_kind,
                      int repeats, bool tiny, nlohmann::json& out) {
  std::vector<std::pair<std::string, std::vector<Source>>> worlds;
  for (const Family f : allFamilies()) worlds.emplace_back(toString(f), familySources(dir, f, seeds, tiny));
  // Wind, gusts and noise over a degraded link (issue 28), beside the hard worlds.
  worlds.emplace_back("wind_degraded", windSources(dir, seeds, tiny));
  for (const auto& [name, sources] : worlds) {
    const Recording rec = recordAll(sources, AvoidanceMode::kSafe, per_kind);
    const std::vector<Timed> results = solveAll(rec.every_step, {variant("default")}, repeats)[0];
    nlohmann::json& j = out[name];
    j["solve_every_step"] = summarise(rec.every_step, results, nullptr);
    std::map<std::string, int> kinds;
    for (const Instance& in : rec.every_step) ++kinds[in.kind];
    j["every_step_kinds"] = kinds;
    j["allocations_per_step"] = allocationFigures(rec.allocations);
    for (const Source& s : sources) j["sources"].push_back(s.name);
  }
}

}  // namespace skein::bench
