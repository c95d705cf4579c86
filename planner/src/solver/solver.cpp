// The interior-point solve (solver.hpp): setup, evaluation, errors and the converged loop;
// the named steps are in solver_steps.cpp, the real-time iteration in solver_rti.cpp.
#include "dmoc/planner/solver/solver.hpp"

#include <algorithm>
#include <cmath>

#include "solver_detail.hpp"

#include "dmoc/core/option_check.hpp"

namespace dmoc::planner {

using detail::kScaleMax;
using detail::max_abs;
using detail::milliseconds_since;
using detail::sum_abs;

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::converged:
      return "converged";
    case SolveStatus::acceptable:
      return "acceptable";
    case SolveStatus::real_time_step:
      return "real_time_step";
    case SolveStatus::deadline:
      return "deadline";
    case SolveStatus::iteration_limit:
      return "iteration_limit";
    case SolveStatus::locally_infeasible:
      return "locally_infeasible";
    case SolveStatus::numerical_failure:
      return "numerical_failure";
    case SolveStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

void InteriorPointSolver::start_profile() {
  profile_.clear();
  SolveProfile* profile = options_.profile ? &profile_ : nullptr;
  nlp_.set_profile(profile);
  kkt_.set_profile(profile);
}

bool usable(const SolveSummary& summary, AcceptancePolicy policy) {
  const SolveStatus s = summary.status;
  if (s == SolveStatus::converged || s == SolveStatus::acceptable) return true;
  if (policy == AcceptancePolicy::optimal) return false;
  const bool late = s == SolveStatus::deadline || s == SolveStatus::iteration_limit;
  if (late && summary.feasible) return true;
  return policy == AcceptancePolicy::real_time && s == SolveStatus::real_time_step;
}

void Multipliers::resize(int n, int m_equality, int m_inequality) {
  y.assign(m_equality + m_inequality, 0.0);
  z_lower.assign(n, 0.0);
  z_upper.assign(n, 0.0);
  slack.assign(m_inequality, 0.0);
  v.assign(m_inequality, 0.0);
  elastic.assign(m_inequality, 0.0);
  w.assign(m_inequality, 0.0);
}

void Multipliers::copy_from(const Multipliers& other) {
  auto copy = [](const std::vector<double>& from, std::vector<double>& to) {
    std::copy(from.begin(), from.begin() + std::min(from.size(), to.size()), to.begin());
  };
  copy(other.y, y);
  copy(other.z_lower, z_lower);
  copy(other.z_upper, z_upper);
  copy(other.slack, slack);
  copy(other.v, v);
  copy(other.elastic, elastic);
  copy(other.w, w);
}

InteriorPointSolver::InteriorPointSolver(const ProblemDefinition& problem,
                                         const SolverOptions& options)
    : nlp_(problem),
      options_(options),
      options_error_(options.validate()),
      kkt_(nlp_.variable_count(), nlp_.equality_count() + nlp_.inequality_count(),
           nlp_.hessian_pattern(), nlp_.jacobian_pattern()),
      n_(nlp_.variable_count()),
      m_equality_(nlp_.equality_count()),
      m_inequality_(nlp_.inequality_count()),
      trial_(problem.N),
      best_(problem.N),
      feasible_(problem.N),
      linearization_(problem.N) {
  const int m = m_equality_ + m_inequality_;
  multipliers_.resize(n_, m_equality_, m_inequality_);
  if (options_.elastic_penalty > 0.0) {
    elastic_rows_.assign(nlp_.elastic_rows().begin(), nlp_.elastic_rows().end());
  }
  for (auto* v : {&gradient_, &x_values_, &lower_gap_, &upper_gap_, &primal_diagonal_, &dx_,
                  &dz_lower_, &dz_upper_, &dual_residual_, &qp_d_, &qp_lower_gap_, &qp_upper_gap_})
    v->assign(n_, 0.0);
  for (auto* v : {&c_, &c_trial_, &qp_c_})
    v->assign(m_equality_, 0.0);
  for (auto* v : {&g_, &g_trial_, &slack_trial_, &elastic_trial_, &ds_, &dv_, &dt_, &dw_, &qp_g_})
    v->assign(m_inequality_, 0.0);
  jacobian_.assign(nlp_.jacobian_pattern().size(), 0.0);
  hessian_.assign(nlp_.hessian_pattern().size(), 0.0);
  zero_hessian_.assign(nlp_.hessian_pattern().size(), 0.0);
  dual_diagonal_.assign(m, 0.0);
  dy_.assign(m, 0.0);
  rhs_.assign(n_ + m, 0.0);
  step_.assign(n_ + m, 0.0);
  filter_.reserve(static_cast<std::size_t>(options_.max_iterations) + 2);
}

std::string SolverOptions::validate() const {
  constexpr double inf = OptionCheck::infinity;
  return OptionCheck("SolverOptions")
      .above("primal_tolerance", primal_tolerance, 0.0)
      .above("dual_tolerance", dual_tolerance, 0.0)
      .above("complementarity_tolerance", complementarity_tolerance, 0.0)
      .range("max_iterations", max_iterations, 0, 1e6)
      .range("deadline_seconds", deadline_seconds, 0.0, inf)
      .above("mu_initial", mu_initial, 0.0)
      .above("mu_warm", mu_warm, 0.0)
      .above("kappa_mu", kappa_mu, 0.0, 1.0 - 1e-12)
      .above("theta_mu", theta_mu, 1.0, 2.0)
      .above("kappa_epsilon", kappa_epsilon, 0.0)
      .above("tau_min", tau_min, 0.0, 1.0 - 1e-12)
      .above("bound_push", bound_push, 0.0, 0.5)
      .above("warm_bound_push", warm_bound_push, 0.0, 0.5)
      .range("delta_c", delta_c, 0.0)
      .range("epsilon_w", epsilon_w, 0.0)
      .range("refinement_steps", refinement_steps, 0, 100)
      .range("max_line_search_trials", max_line_search_trials, 1, 1000)
      .range("max_factorizations", max_factorizations, 1, 1000)
      .range("acceptable_primal_tolerance", acceptable_primal_tolerance, primal_tolerance)
      .range("acceptable_dual_tolerance", acceptable_dual_tolerance, dual_tolerance)
      .range("acceptable_complementarity_tolerance", acceptable_complementarity_tolerance,
             complementarity_tolerance)
      .range("elastic_penalty", elastic_penalty, -inf)
      .range("elastic_quadratic", elastic_quadratic, 0.0)
      .above("kappa_rti", kappa_rti, 0.0, 1.0)
      .above("mu_rti_min", mu_rti_min, 0.0)
      .range("rti_qp_iterations", rti_qp_iterations, 1, 1000)
      .message();
}

bool InteriorPointSolver::valid_input(const Trajectory& x) const {
  if (!options_error_.empty()) return false;
  if (!is_valid(nlp_.problem()) || x.N != nlp_.problem().N || x.capacity() < x.N || !(x.h > 0.0) ||
      !std::isfinite(x.h)) {
    return false;
  }
  for (int k = 0; k <= x.N; ++k) {
    if (!all_finite(x.knots[k]) || (k < x.N && !x.Omega[k].allFinite())) return false;
  }
  return true;
}

Status InteriorPointSolver::linearize(const Trajectory& x, bool constraints_evaluated) {
  Status status = constraints_evaluated ? Status::ok : nlp_.evaluate_constraints(x, c_, g_);
  if (status != Status::ok) return status;
  nlp_.cost_gradient(x, gradient_);
  status = nlp_.evaluate_jacobian(x, jacobian_);
  if (status != Status::ok) return status;
  status = nlp_.evaluate_hessian(x, 1.0, multipliers_.y, hessian_);
  if (status != Status::ok) return status;
  for (int i = 0; i < n_; ++i)
    x_values_[i] = nlp_.value(x, i);
  const auto lower = nlp_.lower_bounds(), upper = nlp_.upper_bounds();
  for (int i : nlp_.lower_bounded())
    lower_gap_[i] = x_values_[i] - lower[i];
  for (int i : nlp_.upper_bounded())
    upper_gap_[i] = upper[i] - x_values_[i];
  // Dual residual grad f + J^T y - z_L + z_U.
  std::copy(gradient_.begin(), gradient_.end(), dual_residual_.begin());
  const auto& pattern = nlp_.jacobian_pattern();
  for (std::size_t e = 0; e < pattern.size(); ++e) {
    dual_residual_[pattern[e].col] += jacobian_[e] * multipliers_.y[pattern[e].row];
  }
  for (int i : nlp_.lower_bounded())
    dual_residual_[i] -= multipliers_.z_lower[i];
  for (int i : nlp_.upper_bounded())
    dual_residual_[i] += multipliers_.z_upper[i];
  return Status::ok;
}

InteriorPointSolver::Errors InteriorPointSolver::errors(double mu) const {
  const Multipliers& w = multipliers_;
  const double rho = options_.elastic_penalty, rho2 = options_.elastic_quadratic;
  Errors e{};
  e.primal = max_abs(c_);
  for (int i = 0; i < m_inequality_; ++i)
    e.primal = std::max(e.primal, std::abs(g_[i] - w.slack[i] + w.elastic[i]));
  e.dual = max_abs(dual_residual_);
  for (int i = 0; i < m_inequality_; ++i) {
    e.dual = std::max(e.dual, std::abs(w.y[m_equality_ + i] + w.v[i]));  // d/ds: -y_g - v
  }
  for (int i : elastic_rows_) {  // d/dt: rho + rho2 t + y_g - w
    e.dual = std::max(e.dual, std::abs(rho + rho2 * w.elastic[i] + w.y[m_equality_ + i] - w.w[i]));
  }
  e.complementarity = 0.0;
  for (int i : nlp_.lower_bounded())
    e.complementarity = std::max(e.complementarity, std::abs(lower_gap_[i] * w.z_lower[i] - mu));
  for (int i : nlp_.upper_bounded())
    e.complementarity = std::max(e.complementarity, std::abs(upper_gap_[i] * w.z_upper[i] - mu));
  for (int i = 0; i < m_inequality_; ++i)
    e.complementarity = std::max(e.complementarity, std::abs(w.slack[i] * w.v[i] - mu));
  for (int i : elastic_rows_)
    e.complementarity = std::max(e.complementarity, std::abs(w.elastic[i] * w.w[i] - mu));
  const double bound_count =
      static_cast<double>(nlp_.lower_bounded().size() + nlp_.upper_bounded().size() +
                          m_inequality_ + elastic_rows_.size());
  const double z_sum = sum_abs(w.z_lower) + sum_abs(w.z_upper) + sum_abs(w.v) + sum_abs(w.w);
  const double s_d =
      std::max(kScaleMax, (sum_abs(w.y) + z_sum) / std::max(1.0, w.y.size() + bound_count)) /
      kScaleMax;
  const double s_c = std::max(kScaleMax, z_sum / std::max(1.0, bound_count)) / kScaleMax;
  e.scaled_dual = e.dual / s_d;
  e.scaled_complementarity = e.complementarity / s_c;
  return e;
}

double InteriorPointSolver::mean_complementarity() const {
  const Multipliers& w = multipliers_;
  double sum = 0.0;
  for (int i : nlp_.lower_bounded())
    sum += lower_gap_[i] * w.z_lower[i];
  for (int i : nlp_.upper_bounded())
    sum += upper_gap_[i] * w.z_upper[i];
  for (int i = 0; i < m_inequality_; ++i)
    sum += w.slack[i] * w.v[i];
  for (int i : elastic_rows_)
    sum += w.elastic[i] * w.w[i];
  const std::size_t count = nlp_.lower_bounded().size() + nlp_.upper_bounded().size() +
                            m_inequality_ + elastic_rows_.size();
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

double InteriorPointSolver::barrier_objective(const Trajectory& x, std::span<const double> slack,
                                              std::span<const double> elastic, double mu) const {
  double phi = nlp_.cost(x);
  const auto lower = nlp_.lower_bounds(), upper = nlp_.upper_bounds();
  for (int i : nlp_.lower_bounded())
    phi -= mu * std::log(nlp_.value(x, i) - lower[i]);
  for (int i : nlp_.upper_bounded())
    phi -= mu * std::log(upper[i] - nlp_.value(x, i));
  for (double s : slack)
    phi -= mu * std::log(s);
  const double rho = options_.elastic_penalty, rho2 = options_.elastic_quadratic;
  for (int i : elastic_rows_) {
    const double t = elastic[i];
    phi += rho * t + 0.5 * rho2 * t * t - mu * std::log(t);
  }
  return phi;
}

double InteriorPointSolver::infeasibility(std::span<const double> c, std::span<const double> g,
                                          std::span<const double> slack,
                                          std::span<const double> elastic) const {
  double theta = sum_abs(c);
  for (int i = 0; i < m_inequality_; ++i)
    theta += std::abs(g[i] - slack[i] + elastic[i]);
  return theta;
}

SolveSummary InteriorPointSolver::solve(Trajectory& x) {
  return solve_from(x, false, options_.mu_initial, options_.deadline_seconds);
}

SolveSummary InteriorPointSolver::solve_cold(Trajectory& x, double deadline_seconds) {
  return solve_from(x, false, options_.mu_initial,
                    deadline_seconds < 0.0 ? options_.deadline_seconds : deadline_seconds);
}

SolveSummary InteriorPointSolver::solve(Trajectory& x, const WarmStart& warm) {
  return solve_from(
      x, true, warm.mu,
      warm.deadline_seconds < 0.0 ? options_.deadline_seconds : warm.deadline_seconds);
}

SolveSummary InteriorPointSolver::solve(Trajectory& x, bool warm_start) {
  return warm_start ? solve(x, WarmStart{options_.mu_warm}) : solve(x);
}

SolveSummary InteriorPointSolver::solve_from(Trajectory& x, bool warm_start, double mu,
                                             double deadline_seconds) {
  const auto start = std::chrono::steady_clock::now();
  SolveSummary summary;
  prepared_ = false;
  if (!valid_input(x)) return summary;  // invalid_input
  start_profile();
  initialize(x, warm_start, mu);
  const double mu_min = options_.complementarity_tolerance / 10.0;
  LineSearch search;
  double best_error = std::numeric_limits<double>::infinity();
  best_.assign(x);
  bool has_feasible = false;
  IterationInfo info;
  last_delta_w_ = 0.0;
  filter_.clear();
  for (int iteration = 0;; ++iteration) {
    const Status evaluated = linearize(x);
    if (evaluated != Status::ok) {
      summary.status = SolveStatus::numerical_failure;
      summary.evaluation_status = evaluated;
      break;
    }
    const Errors e = errors(0.0);
    summary.iterations = iteration;
    summary.cost = nlp_.cost(x);
    summary.primal = e.primal;
    summary.dual = e.scaled_dual;
    summary.complementarity = e.scaled_complementarity;
    const double overall = std::max({e.primal, e.scaled_dual, e.scaled_complementarity});
    if (overall < best_error) {
      best_error = overall;
      best_.assign(x);
    }
    if (e.primal <= options_.acceptable_primal_tolerance) {
      feasible_.assign(x);
      has_feasible = true;
    }
    if (e.primal <= options_.primal_tolerance && e.scaled_dual <= options_.dual_tolerance &&
        e.scaled_complementarity <= options_.complementarity_tolerance) {
      summary.status = SolveStatus::converged;
      best_.assign(x);
      break;
    }
    mu = next_barrier(mu, mu_min);
    summary.mu = mu;
    info = IterationInfo{iteration,
                         summary.cost,
                         e.primal,
                         e.dual,
                         e.complementarity,
                         mu,
                         last_delta_w_,
                         info.step,
                         info.line_search_trials,
                         milliseconds_since(start)};
    if (callback_) callback_(info);
    if (iteration >= options_.max_iterations) {
      summary.status = SolveStatus::iteration_limit;
      break;
    }
    if (milliseconds_since(start) >= 1e3 * deadline_seconds) {
      summary.status = SolveStatus::deadline;
      break;
    }
    if (!factor(summary)) {
      summary.status = SolveStatus::numerical_failure;
      break;
    }
    compute_step(mu);
    const StepOutcome outcome = line_search(x, mu, step_lengths(mu), search, info);
    if (outcome == StepOutcome::infeasible || outcome == StepOutcome::failed) {
      summary.status = outcome == StepOutcome::infeasible ? SolveStatus::locally_infeasible
                                                          : SolveStatus::numerical_failure;
      break;
    }
  }
  finish(x, summary, has_feasible);
  summary.solve_ms = milliseconds_since(start);
  summary.profile = profile_;
  return summary;
}

}  // namespace dmoc::planner
