#include <nlopt.h>

#include <chrono>
#include <cmath>

#include "dmoc/planner/solver/reference/chart.hpp"
#include "dmoc/planner/solver/reference/reference_solvers.hpp"

namespace dmoc::planner {

namespace {

struct NloptContext {
  const TrajectoryNlp* nlp;
  Chart* chart;
  Trajectory point;
  std::vector<double> c, g, jacobian;
  int evaluations = 0;
  bool failed = false;

  bool load(const double* x) {
    chart->to_trajectory(std::span<const double>(x, nlp->variable_count()), point);
    return point.h > 0.0;
  }
  // Fills c and g (and, with gradients, the chart Jacobian values).
  bool constraints(const double* x, bool with_jacobian) {
    if (!load(x) || nlp->evaluate_constraints(point, c, g) != Status::ok) return false;
    if (!with_jacobian) return true;
    if (nlp->evaluate_jacobian(point, jacobian) != Status::ok) return false;
    chart->map_jacobian(std::span<const double>(x, nlp->variable_count()), jacobian);
    return true;
  }
};

double objective(unsigned n, const double* x, double* gradient, void* data) {
  auto& context = *static_cast<NloptContext*>(data);
  ++context.evaluations;
  if (!context.load(x)) {
    context.failed = true;
    return HUGE_VAL;
  }
  if (gradient) context.nlp->cost_gradient(context.point, std::span<double>(gradient, n));
  return context.nlp->cost(context.point);
}

// Dense rows of the Jacobian for rows [first, first + count); sign flips g >= 0 to -g <= 0.
void dense_rows(const NloptContext& context, int first, unsigned count, unsigned n, double sign,
                double* out) {
  std::fill(out, out + static_cast<std::size_t>(count) * n, 0.0);
  const auto& pattern = context.nlp->jacobian_pattern();
  for (std::size_t e = 0; e < pattern.size(); ++e) {
    const int row = pattern[e].row - first;
    if (row < 0 || row >= static_cast<int>(count)) continue;
    out[static_cast<std::size_t>(row) * n + pattern[e].col] += sign * context.jacobian[e];
  }
}

void equalities(unsigned m, double* result, unsigned n, const double* x, double* gradient,
                void* data) {
  auto& context = *static_cast<NloptContext*>(data);
  if (!context.constraints(x, gradient != nullptr)) {
    context.failed = true;
    std::fill(result, result + m, HUGE_VAL);
    return;
  }
  for (unsigned i = 0; i < m; ++i)
    result[i] = context.c[i];
  if (gradient) dense_rows(context, 0, m, n, 1.0, gradient);
}

void inequalities(unsigned m, double* result, unsigned n, const double* x, double* gradient,
                  void* data) {
  auto& context = *static_cast<NloptContext*>(data);
  if (!context.constraints(x, gradient != nullptr)) {
    context.failed = true;
    std::fill(result, result + m, HUGE_VAL);
    return;
  }
  for (unsigned i = 0; i < m; ++i)
    result[i] = -context.g[i];
  if (gradient) dense_rows(context, context.nlp->equality_count(), m, n, -1.0, gradient);
}

}  // namespace

SolveSummary solve_with_nlopt(const ProblemDefinition& problem, Trajectory& x,
                              const SolverOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SolveSummary summary;
  TrajectoryNlp nlp(problem);
  Chart chart(nlp);
  const int n = nlp.variable_count();
  std::vector<double> coordinates(n);
  NloptContext context{&nlp,
                       &chart,
                       Trajectory(problem.N),
                       std::vector<double>(nlp.equality_count()),
                       std::vector<double>(nlp.inequality_count()),
                       std::vector<double>(nlp.jacobian_pattern().size()),
                       0,
                       false};
  std::vector<double> lower(n), upper(n);
  for (int i = 0; i < n; ++i) {
    lower[i] = nlp.lower_bounds()[i];
    upper[i] = nlp.upper_bounds()[i];
  }
  std::vector<double> equality_tolerance(nlp.equality_count(), 0.1 * options.primal_tolerance);
  std::vector<double> inequality_tolerance(nlp.inequality_count(), 0.1 * options.primal_tolerance);

  nlopt_result result = NLOPT_FAILURE;
  for (int round = 0; round < 3; ++round) {
    chart.recenter(x, coordinates);
    for (int i = 0; i < n; ++i)
      coordinates[i] = std::clamp(coordinates[i], lower[i], upper[i]);
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
    nlopt_set_min_objective(opt, objective, &context);
    nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(nlp.equality_count()), equalities,
                                   &context, equality_tolerance.data());
    if (nlp.inequality_count() > 0) {
      nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(nlp.inequality_count()),
                                       inequalities, &context, inequality_tolerance.data());
    }
    nlopt_set_ftol_rel(opt, 1e-14);
    nlopt_set_xtol_rel(opt, 1e-12);
    nlopt_set_maxeval(opt, 50 * options.max_iterations);
    if (std::isfinite(options.deadline_seconds)) nlopt_set_maxtime(opt, options.deadline_seconds);
    double value = 0.0;
    result = nlopt_optimize(opt, coordinates.data(), &value);
    nlopt_destroy(opt);
    chart.to_trajectory(coordinates, x);
    double step = 0.0;
    for (int k = 0; k <= problem.N; ++k)
      for (int j = 0; j < 3; ++j)
        step = std::max(step, std::abs(coordinates[nlp.variables().delta(k) + j]));
    if (result < 0 || step < 1e-9) break;
  }
  summary.iterations = context.evaluations;
  std::vector<double> c(nlp.equality_count()), g(nlp.inequality_count());
  summary.max_violation = summary.primal = nlp.max_violation(x, c, g);
  summary.cost = nlp.cost(x);
  if (result == NLOPT_MAXEVAL_REACHED)
    summary.status = SolveStatus::iteration_limit;
  else if (result == NLOPT_MAXTIME_REACHED)
    summary.status = SolveStatus::deadline;
  else if (result < 0 || context.failed)
    summary.status = SolveStatus::numerical_failure;
  else
    summary.status = summary.max_violation <= options.primal_tolerance
                         ? SolveStatus::converged
                         : SolveStatus::locally_infeasible;
  summary.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

const char* to_string(Backend backend) {
  switch (backend) {
    case Backend::sqp:
      return "sqp";
    case Backend::ipopt:
      return "ipopt";
    case Backend::nlopt:
      return "nlopt";
  }
  return "unknown";
}

SolveSummary solve_with(Backend backend, const ProblemDefinition& problem, Trajectory& x,
                        const SolverOptions& options,
                        const std::function<void(const IterationInfo&)>& callback) {
  switch (backend) {
    case Backend::ipopt:
      return solve_with_ipopt(problem, x, options, callback);
    case Backend::nlopt:
      return solve_with_nlopt(problem, x, options);
    case Backend::sqp:
      break;
  }
  InteriorPointSolver solver(problem, options);
  if (callback) solver.set_iteration_callback(callback);
  return solver.solve(x);
}

}  // namespace dmoc::planner
