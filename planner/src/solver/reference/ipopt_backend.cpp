#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>

#include "dmoc/planner/solver/reference/chart.hpp"
#include "dmoc/planner/solver/reference/reference_solvers.hpp"
#include "ipopt_common.hpp"

namespace dmoc::planner {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class TrajectoryTnlp : public Ipopt::TNLP {
 public:
  TrajectoryTnlp(const TrajectoryNlp& nlp, Trajectory& x,
                 const std::function<void(const IterationInfo&)>& callback, const Multipliers* warm)
      : nlp_(nlp), chart_(nlp), x_(x), point_(nlp.problem().N), callback_(callback), warm_(warm) {
    coordinates_.resize(nlp.variable_count());
    chart_.recenter(x, coordinates_);
    c_.resize(nlp.equality_count());
    g_.resize(nlp.inequality_count());
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nlp_.variable_count();
    m = nlp_.equality_count() + nlp_.inequality_count();
    nnz_jac_g = static_cast<Index>(nlp_.jacobian_pattern().size());
    nnz_h_lag = static_cast<Index>(nlp_.hessian_pattern().size());
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::isfinite(nlp_.lower_bounds()[i]) ? nlp_.lower_bounds()[i] : -2e19;
      x_u[i] = std::isfinite(nlp_.upper_bounds()[i]) ? nlp_.upper_bounds()[i] : 2e19;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = 0.0;
      g_u[i] = i < nlp_.equality_count() ? 0.0 : 2e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    for (Index i = 0; i < n; ++i)
      x[i] = coordinates_[i];
    if (init_z && warm_) {
      for (Index i = 0; i < n; ++i) {
        z_L[i] = warm_->z_lower[i];
        z_U[i] = warm_->z_upper[i];
      }
    }
    if (init_lambda && warm_) {
      for (Index i = 0; i < m; ++i)
        lambda[i] = warm_->y[i];
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    if (!load(x)) return false;
    f = nlp_.cost(point_);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    if (!load(x)) return false;
    nlp_.cost_gradient(point_, std::span<double>(grad, n));  // no R dependence: chart-free
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    if (!load(x)) return false;
    if (nlp_.evaluate_constraints(point_, c_, g_) != Status::ok) return false;
    for (Index i = 0; i < m; ++i)
      g[i] = i < nlp_.equality_count() ? c_[i] : g_[i - nlp_.equality_count()];
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {
        rows[e] = nlp_.jacobian_pattern()[e].row;
        cols[e] = nlp_.jacobian_pattern()[e].col;
      }
      return true;
    }
    if (!load(x)) return false;
    const std::span<double> v(values, nele);
    if (nlp_.evaluate_jacobian(point_, v) != Status::ok) return false;
    chart_.map_jacobian(std::span<const double>(x, nlp_.variable_count()), v);
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool,
              Index nele, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {  // IPOPT takes the lower triangle
        rows[e] = nlp_.hessian_pattern()[e].col;
        cols[e] = nlp_.hessian_pattern()[e].row;
      }
      return true;
    }
    if (!load(x)) return false;
    const std::span<double> v(values, nele);
    if (nlp_.evaluate_hessian(point_, obj_factor, std::span<const double>(lambda, m), v) !=
        Status::ok) {
      return false;
    }
    chart_.map_hessian(std::span<const double>(x, nlp_.variable_count()), v);
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr,
                             Number inf_du, Number mu, Number, Number regularization_size, Number,
                             Number alpha_pr, Index ls_trials, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    if (callback_) {
      IterationInfo info;
      info.iteration = iterations_offset + iter;
      info.cost = obj_value;
      info.primal = inf_pr;
      info.dual = inf_du;
      info.mu = mu;
      info.delta_w = regularization_size;
      info.step = alpha_pr;
      info.line_search_trials = ls_trials;
      info.elapsed_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      callback_(info);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return_status = status;
    chart_.to_trajectory(std::span<const double>(x, n), x_);
    step_norm = 0.0;
    const VariableLayout& v = nlp_.variables();
    for (int k = 0; k <= x_.N; ++k)
      for (int j = 0; j < 3; ++j)
        step_norm = std::max(step_norm, std::abs(x[v.delta(k) + j]));
    solution.resize(n, nlp_.equality_count(), nlp_.inequality_count());
    for (Index i = 0; i < n; ++i) {
      solution.z_lower[i] = z_L[i];
      solution.z_upper[i] = z_U[i];
    }
    for (Index i = 0; i < m; ++i)
      solution.y[i] = lambda[i];
  }

  Ipopt::SolverReturn return_status = Ipopt::UNASSIGNED;
  double step_norm = 0.0;
  Multipliers solution;
  int iterations_offset = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

 private:
  bool load(const Number* x) {
    chart_.to_trajectory(std::span<const double>(x, nlp_.variable_count()), point_);
    return point_.h > 0.0;
  }
  const TrajectoryNlp& nlp_;
  Chart chart_;
  Trajectory& x_;
  Trajectory point_;
  std::function<void(const IterationInfo&)> callback_;
  const Multipliers* warm_;
  std::vector<double> coordinates_, c_, g_;
};

}  // namespace

SolveSummary solve_with_ipopt(const ProblemDefinition& problem, Trajectory& x,
                              const SolverOptions& options,
                              const std::function<void(const IterationInfo&)>& callback,
                              Multipliers* multipliers) {
  const auto start = std::chrono::steady_clock::now();
  SolveSummary summary;
  TrajectoryNlp nlp(problem);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = detail::ipopt_application(options);
  if (!Ipopt::IsValid(app)) {
    summary.status = SolveStatus::numerical_failure;
    return summary;
  }
  Multipliers previous;
  const Multipliers* warm = nullptr;
  if (multipliers &&
      static_cast<int>(multipliers->y.size()) == nlp.equality_count() + nlp.inequality_count() &&
      static_cast<int>(multipliers->z_lower.size()) == nlp.variable_count()) {
    previous = *multipliers;
    warm = &previous;
  }
  for (int round = 0; round < 3; ++round) {
    Ipopt::SmartPtr<TrajectoryTnlp> tnlp = new TrajectoryTnlp(nlp, x, callback, warm);
    tnlp->iterations_offset = summary.iterations;
    tnlp->start = start;
    if (warm) detail::ipopt_warm_start(*app);
    app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(tnlp)));
    if (Ipopt::IsValid(app->Statistics()))
      summary.iterations += app->Statistics()->IterationCount();
    summary.status = detail::solve_status(tnlp->return_status);
    if (multipliers) *multipliers = tnlp->solution;
    if (summary.status != SolveStatus::converged || tnlp->step_norm < 1e-9) break;
    previous = tnlp->solution;
    warm = &previous;
  }
  std::vector<double> c(nlp.equality_count()), g(nlp.inequality_count());
  summary.max_violation = summary.primal = nlp.max_violation(x, c, g);
  summary.cost = nlp.cost(x);
  summary.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace dmoc::planner
