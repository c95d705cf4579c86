#include "dmoc/planner/solver.hpp"

#include <algorithm>
#include <cmath>

namespace dmoc::planner {

namespace {

double max_abs(std::span<const double> v) {
  double m = 0.0;
  for (double x : v)
    m = std::max(m, std::abs(x));
  return m;
}

double sum_abs(std::span<const double> v) {
  double s = 0.0;
  for (double x : v)
    s += std::abs(x);
  return s;
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// Filter line search constants (Waechter and Biegler 2006).
constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-5, kEta = 1e-4;
constexpr double kSwitchDelta = 1.0, kSwitchSTheta = 1.1, kSwitchSPhi = 2.3;
constexpr double kScaleMax = 100.0;   // s_max of the scaled dual error
constexpr double kKappaSigma = 1e10;  // bound multiplier safeguard

}  // namespace

const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::converged:
      return "converged";
    case SolveStatus::acceptable:
      return "acceptable";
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

void Multipliers::resize(int n, int m_equality, int m_inequality) {
  y.assign(m_equality + m_inequality, 0.0);
  z_lower.assign(n, 0.0);
  z_upper.assign(n, 0.0);
  slack.assign(m_inequality, 0.0);
  v.assign(m_inequality, 0.0);
}

InteriorPointSolver::InteriorPointSolver(const ProblemDefinition& problem,
                                         const SolverOptions& options)
    : nlp_(problem),
      options_(options),
      kkt_(nlp_.variable_count(), nlp_.equality_count() + nlp_.inequality_count(),
           nlp_.hessian_pattern(), nlp_.jacobian_pattern()),
      n_(nlp_.variable_count()),
      m_equality_(nlp_.equality_count()),
      m_inequality_(nlp_.inequality_count()),
      trial_(problem.N),
      best_(problem.N),
      feasible_(problem.N) {
  const int m = m_equality_ + m_inequality_;
  multipliers_.resize(n_, m_equality_, m_inequality_);
  gradient_.assign(n_, 0.0);
  c_.assign(m_equality_, 0.0);
  g_.assign(m_inequality_, 0.0);
  jacobian_.assign(nlp_.jacobian_pattern().size(), 0.0);
  hessian_.assign(nlp_.hessian_pattern().size(), 0.0);
  c_trial_.assign(m_equality_, 0.0);
  g_trial_.assign(m_inequality_, 0.0);
  slack_trial_.assign(m_inequality_, 0.0);
  x_values_.assign(n_, 0.0);
  lower_gap_.assign(n_, 0.0);
  upper_gap_.assign(n_, 0.0);
  primal_diagonal_.assign(n_, 0.0);
  dual_diagonal_.assign(m, 0.0);
  rhs_.assign(n_ + m, 0.0);
  step_.assign(n_ + m, 0.0);
  dx_.assign(n_, 0.0);
  dy_.assign(m, 0.0);
  ds_.assign(m_inequality_, 0.0);
  dz_lower_.assign(n_, 0.0);
  dz_upper_.assign(n_, 0.0);
  dv_.assign(m_inequality_, 0.0);
  dual_residual_.assign(n_, 0.0);
  zero_hessian_.assign(nlp_.hessian_pattern().size(), 0.0);
  filter_.reserve(static_cast<std::size_t>(options_.max_iterations) + 2);
}

Status InteriorPointSolver::evaluate(const Trajectory& x, bool with_hessian) {
  Status status = nlp_.evaluate_constraints(x, c_, g_);
  if (status != Status::ok) return status;
  nlp_.cost_gradient(x, gradient_);
  status = nlp_.evaluate_jacobian(x, jacobian_);
  if (status != Status::ok) return status;
  if (with_hessian) {
    status = nlp_.evaluate_hessian(x, 1.0, multipliers_.y, hessian_);
    if (status != Status::ok) return status;
  }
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
  Errors e{};
  e.primal = max_abs(c_);
  for (int i = 0; i < m_inequality_; ++i)
    e.primal = std::max(e.primal, std::abs(g_[i] - w.slack[i]));
  e.dual = max_abs(dual_residual_);
  for (int i = 0; i < m_inequality_; ++i) {
    e.dual = std::max(e.dual, std::abs(w.y[m_equality_ + i] + w.v[i]));  // d/ds: -y_g - v
  }
  e.complementarity = 0.0;
  for (int i : nlp_.lower_bounded())
    e.complementarity = std::max(e.complementarity, std::abs(lower_gap_[i] * w.z_lower[i] - mu));
  for (int i : nlp_.upper_bounded())
    e.complementarity = std::max(e.complementarity, std::abs(upper_gap_[i] * w.z_upper[i] - mu));
  for (int i = 0; i < m_inequality_; ++i)
    e.complementarity = std::max(e.complementarity, std::abs(w.slack[i] * w.v[i] - mu));
  const double bound_count = static_cast<double>(nlp_.lower_bounded().size() +
                                                 nlp_.upper_bounded().size() + m_inequality_);
  const double z_sum = sum_abs(w.z_lower) + sum_abs(w.z_upper) + sum_abs(w.v);
  const double s_d =
      std::max(kScaleMax, (sum_abs(w.y) + z_sum) / std::max(1.0, w.y.size() + bound_count)) /
      kScaleMax;
  const double s_c = std::max(kScaleMax, z_sum / std::max(1.0, bound_count)) / kScaleMax;
  e.scaled_dual = e.dual / s_d;
  e.scaled_complementarity = e.complementarity / s_c;
  return e;
}

double InteriorPointSolver::barrier_objective(const Trajectory& x, std::span<const double> slack,
                                              double mu) const {
  double phi = nlp_.cost(x);
  const auto lower = nlp_.lower_bounds(), upper = nlp_.upper_bounds();
  for (int i : nlp_.lower_bounded())
    phi -= mu * std::log(nlp_.value(x, i) - lower[i]);
  for (int i : nlp_.upper_bounded())
    phi -= mu * std::log(upper[i] - nlp_.value(x, i));
  for (double s : slack)
    phi -= mu * std::log(s);
  return phi;
}

double InteriorPointSolver::infeasibility(std::span<const double> c, std::span<const double> g,
                                          std::span<const double> slack) const {
  double theta = sum_abs(c);
  for (int i = 0; i < m_inequality_; ++i)
    theta += std::abs(g[i] - slack[i]);
  return theta;
}

void InteriorPointSolver::initialize(Trajectory& x, bool warm_start, double mu) {
  // Push bounded variables strictly inside their bounds.
  const double push = warm_start ? options_.warm_bound_push : options_.bound_push;
  const auto lower = nlp_.lower_bounds(), upper = nlp_.upper_bounds();
  const VariableLayout& layout = nlp_.variables();
  auto push_inside = [&](double value, int i) {
    const double l = lower[i], u = upper[i];
    const double margin = std::min(push * std::max(1.0, std::abs(l)), 0.5 * push * (u - l));
    const double margin_upper = std::min(push * std::max(1.0, std::abs(u)), 0.5 * push * (u - l));
    return std::clamp(value, l + margin, u - margin_upper);
  };
  for (int k = 0; k <= x.N; ++k) {
    for (int j = 0; j < 2; ++j) {
      x.knots[k].u[j] = push_inside(x.knots[k].u[j], layout.u(k) + j);
      x.knots[k].alpha[j] = push_inside(x.knots[k].alpha[j], layout.alpha(k) + j);
    }
  }
  x.h = push_inside(x.h, layout.h());

  Multipliers& w = multipliers_;
  if (!warm_start) {
    std::fill(w.y.begin(), w.y.end(), 0.0);
    std::fill(w.z_lower.begin(), w.z_lower.end(), 0.0);
    std::fill(w.z_upper.begin(), w.z_upper.end(), 0.0);
  }
  // Slacks from g, kept positive; multipliers of bounds and slacks central (s v = mu).
  if (nlp_.evaluate_constraints(x, c_, g_) == Status::ok) {
    for (int i = 0; i < m_inequality_; ++i) {
      const double floor_value = warm_start ? std::max(w.slack[i], 1e-10) : push;
      w.slack[i] = std::max(g_[i], floor_value);
    }
  } else {
    std::fill(w.slack.begin(), w.slack.end(), push);
  }
  // Cold start: bound and slack multipliers 1 (IPOPT's bound_mult_init_val); warm start:
  // the stored ones, replaced by central values mu / gap where they are not positive.
  for (int i = 0; i < m_inequality_; ++i) {
    if (!warm_start)
      w.v[i] = 1.0;
    else if (!(w.v[i] > 0.0))
      w.v[i] = mu / w.slack[i];
    if (!warm_start) w.y[m_equality_ + i] = -w.v[i];
  }
  for (int i : nlp_.lower_bounded()) {
    const double gap = nlp_.value(x, i) - lower[i];
    if (!warm_start)
      w.z_lower[i] = 1.0;
    else if (!(w.z_lower[i] > 0.0))
      w.z_lower[i] = mu / gap;
  }
  for (int i : nlp_.upper_bounded()) {
    const double gap = upper[i] - nlp_.value(x, i);
    if (!warm_start)
      w.z_upper[i] = 1.0;
    else if (!(w.z_upper[i] > 0.0))
      w.z_upper[i] = mu / gap;
  }
}

bool InteriorPointSolver::restoration_step(Trajectory& x, double theta, double& alpha) {
  // min |r + J dx|^2 + rho |dx|^2 through [rho I + Sigma_x, J^T; J, -I], which is
  // quasi-definite; slacks are reset to max(g, kappa s) so that only violated
  // inequalities count. Accepted when the l1 infeasibility drops.
  constexpr double kRho = 1e-3, kSlackFraction = 0.01;
  Multipliers& w = multipliers_;
  for (int i = 0; i < n_; ++i)
    primal_diagonal_[i] += kRho;
  std::fill(dual_diagonal_.begin(), dual_diagonal_.end(), 1.0);
  kkt_.assemble(zero_hessian_, jacobian_, primal_diagonal_, dual_diagonal_);
  const FactorizationResult f = kkt_.factorize(0.0, options_.epsilon_w, options_.delta_c);
  if (!f.ok) return false;
  std::fill(rhs_.begin(), rhs_.begin() + n_, 0.0);
  for (int i = 0; i < m_equality_; ++i)
    rhs_[n_ + i] = -c_[i];
  for (int i = 0; i < m_inequality_; ++i)
    rhs_[n_ + m_equality_ + i] = -(g_[i] - w.slack[i]);
  kkt_.solve(rhs_, step_, options_.refinement_steps);
  for (int i = 0; i < n_; ++i)
    dx_[i] = step_[i];
  const double tau = options_.tau_min;
  double alpha_max = 1.0;
  for (int i : nlp_.lower_bounded()) {
    if (dx_[i] < 0.0) alpha_max = std::min(alpha_max, -tau * lower_gap_[i] / dx_[i]);
  }
  for (int i : nlp_.upper_bounded()) {
    if (dx_[i] > 0.0) alpha_max = std::min(alpha_max, tau * upper_gap_[i] / dx_[i]);
  }
  alpha = alpha_max;
  for (int trial = 0; trial < options_.max_line_search_trials; ++trial, alpha *= 0.5) {
    nlp_.retract(x, dx_, alpha, trial_);
    if (nlp_.evaluate_constraints(trial_, c_trial_, g_trial_) != Status::ok) continue;
    for (int i = 0; i < m_inequality_; ++i) {
      slack_trial_[i] = std::max(g_trial_[i], kSlackFraction * w.slack[i]);
    }
    const double theta_trial = infeasibility(c_trial_, g_trial_, slack_trial_);
    if (theta_trial <= (1.0 - 1e-4 * alpha) * theta) {
      x.assign(trial_);
      for (int i = 0; i < m_inequality_; ++i)
        w.slack[i] = slack_trial_[i];
      return true;
    }
  }
  return false;
}

SolveSummary InteriorPointSolver::solve(Trajectory& x, bool warm_start) {
  const auto start = std::chrono::steady_clock::now();
  SolveSummary summary;
  if (!is_valid(nlp_.problem()) || x.N != nlp_.problem().N || x.capacity() < x.N || !(x.h > 0.0) ||
      !std::isfinite(x.h)) {
    return summary;  // invalid_input
  }
  for (int k = 0; k <= x.N; ++k) {
    if (!all_finite(x.knots[k]) || (k < x.N && !x.Omega[k].allFinite())) return summary;
  }
  if (filter_.capacity() < static_cast<std::size_t>(options_.max_iterations) + 2) {
    filter_.reserve(static_cast<std::size_t>(options_.max_iterations) + 2);  // options grew
  }
  Multipliers& w = multipliers_;
  double mu = warm_start ? options_.mu_warm : options_.mu_initial;
  initialize(x, warm_start, mu);
  const double mu_min = options_.complementarity_tolerance / 10.0;
  const auto lower = nlp_.lower_bounds(), upper = nlp_.upper_bounds();
  const int m = m_equality_ + m_inequality_;

  filter_.clear();
  double theta_max = 0.0, theta_min = 0.0;
  double best_error = std::numeric_limits<double>::infinity();
  best_.assign(x);
  bool has_feasible = false;
  double last_step = 0.0;
  int last_trials = 0;
  last_delta_w_ = 0.0;

  for (int iteration = 0;; ++iteration) {
    const Status evaluated = evaluate(x, true);
    if (evaluated != Status::ok) {
      summary.status = SolveStatus::numerical_failure;
      summary.evaluation_status = evaluated;
      break;
    }
    Errors e = errors(0.0);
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
    // Barrier update (possibly several times), then a fresh filter.
    for (;;) {
      const Errors barrier = errors(mu);
      const double barrier_error =
          std::max({barrier.primal, barrier.scaled_dual, barrier.scaled_complementarity});
      if (barrier_error > options_.kappa_epsilon * mu || mu <= mu_min) break;
      mu = std::max(mu_min, std::min(options_.kappa_mu * mu, std::pow(mu, options_.theta_mu)));
      filter_.clear();
    }
    const double theta = infeasibility(c_, g_, w.slack);
    if (iteration == 0 || filter_.empty()) {
      theta_max = 1e4 * std::max(1.0, theta);
      theta_min = 1e-4 * std::max(1.0, theta);
    }

    if (callback_) {
      IterationInfo info;
      info.iteration = iteration;
      info.cost = summary.cost;
      info.primal = e.primal;
      info.dual = e.dual;
      info.complementarity = e.complementarity;
      info.mu = mu;
      info.delta_w = last_delta_w_;
      info.step = last_step;
      info.line_search_trials = last_trials;
      info.elapsed_ms = milliseconds_since(start);
      callback_(info);
    }
    if (iteration >= options_.max_iterations) {
      summary.status = SolveStatus::iteration_limit;
      break;
    }
    if (milliseconds_since(start) >= 1e3 * options_.deadline_seconds) {
      summary.status = SolveStatus::deadline;
      break;
    }

    // Diagonals: Sigma_x = z_L/(x - l) + z_U/(u - x); D = s/v for inequality rows.
    std::fill(primal_diagonal_.begin(), primal_diagonal_.end(), 0.0);
    for (int i : nlp_.lower_bounded())
      primal_diagonal_[i] += w.z_lower[i] / lower_gap_[i];
    for (int i : nlp_.upper_bounded())
      primal_diagonal_[i] += w.z_upper[i] / upper_gap_[i];
    std::fill(dual_diagonal_.begin(), dual_diagonal_.end(), 0.0);
    for (int i = 0; i < m_inequality_; ++i)
      dual_diagonal_[m_equality_ + i] = w.slack[i] / w.v[i];
    kkt_.assemble(hessian_, jacobian_, primal_diagonal_, dual_diagonal_);

    // Inertia correction: want n positive and m negative pivots.
    double delta_w = 0.0;
    bool factored = false;
    for (int attempt = 0; attempt < 60; ++attempt) {
      const FactorizationResult f = kkt_.factorize(delta_w, options_.epsilon_w, options_.delta_c);
      if (f.ok && f.positive == n_ && f.negative == m) {
        factored = true;
        break;
      }
      if (delta_w == 0.0) {
        delta_w = last_delta_w_ == 0.0 ? 1e-4 : std::max(1e-20, last_delta_w_ / 3.0);
      } else {
        delta_w *= last_delta_w_ == 0.0 ? 100.0 : 8.0;
      }
      if (delta_w > 1e40) break;
    }
    if (!factored) {
      summary.status = SolveStatus::numerical_failure;
      break;
    }
    last_delta_w_ = delta_w;

    // Right-hand side of the condensed primal-dual system.
    for (int i = 0; i < n_; ++i)
      rhs_[i] = -(dual_residual_[i]);
    for (int i : nlp_.lower_bounded())
      rhs_[i] += -w.z_lower[i] + mu / lower_gap_[i];
    for (int i : nlp_.upper_bounded())
      rhs_[i] -= -w.z_upper[i] + mu / upper_gap_[i];
    for (int i = 0; i < m_equality_; ++i)
      rhs_[n_ + i] = -c_[i];
    for (int i = 0; i < m_inequality_; ++i) {
      const double y_i = w.y[m_equality_ + i];
      rhs_[n_ + m_equality_ + i] =
          -(g_[i] - w.slack[i]) + (w.slack[i] / w.v[i]) * (y_i + mu / w.slack[i]);
    }
    kkt_.solve(rhs_, step_, options_.refinement_steps);
    for (int i = 0; i < n_; ++i)
      dx_[i] = step_[i];
    for (int i = 0; i < m; ++i)
      dy_[i] = step_[n_ + i];
    for (int i = 0; i < m_inequality_; ++i) {
      const double y_i = w.y[m_equality_ + i];
      ds_[i] = (w.slack[i] / w.v[i]) * (y_i + mu / w.slack[i] + dy_[m_equality_ + i]);
      dv_[i] = mu / w.slack[i] - w.v[i] - (w.v[i] / w.slack[i]) * ds_[i];
    }
    for (int i : nlp_.lower_bounded()) {
      dz_lower_[i] = mu / lower_gap_[i] - w.z_lower[i] - (w.z_lower[i] / lower_gap_[i]) * dx_[i];
    }
    for (int i : nlp_.upper_bounded()) {
      dz_upper_[i] = mu / upper_gap_[i] - w.z_upper[i] + (w.z_upper[i] / upper_gap_[i]) * dx_[i];
    }

    // Fraction to the boundary.
    const double tau = std::max(options_.tau_min, 1.0 - mu);
    double alpha_max = 1.0, alpha_z = 1.0;
    auto limit = [tau](double& alpha, double value, double change) {
      if (change < 0.0) alpha = std::min(alpha, -tau * value / change);
    };
    for (int i : nlp_.lower_bounded()) {
      limit(alpha_max, lower_gap_[i], dx_[i]);
      limit(alpha_z, w.z_lower[i], dz_lower_[i]);
    }
    for (int i : nlp_.upper_bounded()) {
      limit(alpha_max, upper_gap_[i], -dx_[i]);
      limit(alpha_z, w.z_upper[i], dz_upper_[i]);
    }
    for (int i = 0; i < m_inequality_; ++i) {
      limit(alpha_max, w.slack[i], ds_[i]);
      limit(alpha_z, w.v[i], dv_[i]);
    }

    // Filter line search on (theta, phi).
    const double phi = barrier_objective(x, w.slack, mu);
    double phi_slope = 0.0;
    for (int i = 0; i < n_; ++i)
      phi_slope += gradient_[i] * dx_[i];
    for (int i : nlp_.lower_bounded())
      phi_slope -= mu * dx_[i] / lower_gap_[i];
    for (int i : nlp_.upper_bounded())
      phi_slope += mu * dx_[i] / upper_gap_[i];
    for (int i = 0; i < m_inequality_; ++i)
      phi_slope -= mu * ds_[i] / w.slack[i];

    double alpha = alpha_max;
    bool accepted = false;
    int trials = 0;
    for (; trials < options_.max_line_search_trials; ++trials, alpha *= 0.5) {
      nlp_.retract(x, dx_, alpha, trial_);
      for (int i = 0; i < m_inequality_; ++i)
        slack_trial_[i] = w.slack[i] + alpha * ds_[i];
      if (nlp_.evaluate_constraints(trial_, c_trial_, g_trial_) != Status::ok) continue;
      const double theta_trial = infeasibility(c_trial_, g_trial_, slack_trial_);
      const double phi_trial = barrier_objective(trial_, slack_trial_, mu);
      if (!std::isfinite(phi_trial) || theta_trial > theta_max) continue;
      bool in_filter = false;
      for (const auto& [theta_f, phi_f] : filter_) {
        if (theta_trial >= theta_f && phi_trial >= phi_f) {
          in_filter = true;
          break;
        }
      }
      if (in_filter) continue;
      const bool switching =
          theta <= theta_min && phi_slope < 0.0 &&
          alpha * std::pow(-phi_slope, kSwitchSPhi) > kSwitchDelta * std::pow(theta, kSwitchSTheta);
      if (switching) {
        if (phi_trial <= phi + kEta * alpha * phi_slope) {
          accepted = true;  // f-type step: the filter is not augmented
          break;
        }
        continue;
      }
      if (theta_trial <= (1.0 - kGammaTheta) * theta || phi_trial <= phi - kGammaPhi * theta) {
        if (filter_.size() < filter_.capacity()) {
          filter_.push_back({(1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta});
        }
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      // Feasibility restoration: a damped Gauss-Newton step on the infeasibility.
      if (theta <= options_.primal_tolerance || !restoration_step(x, theta, alpha)) {
        summary.status = theta > options_.primal_tolerance ? SolveStatus::locally_infeasible
                                                           : SolveStatus::numerical_failure;
        break;
      }
      filter_.clear();
      for (int i = 0; i < m_inequality_; ++i)
        w.v[i] = mu / w.slack[i];
      last_step = alpha;
      last_trials = trials + 1;
      continue;
    }
    last_step = alpha;
    last_trials = trials + 1;

    // Accept: primal, slacks, multipliers.
    x.assign(trial_);
    for (int i = 0; i < m_inequality_; ++i)
      w.slack[i] = slack_trial_[i];
    for (int i = 0; i < m; ++i)
      w.y[i] += alpha * dy_[i];
    for (int i : nlp_.lower_bounded()) {
      const double gap = nlp_.value(x, i) - lower[i];
      const double z = w.z_lower[i] + alpha_z * dz_lower_[i];
      w.z_lower[i] = std::clamp(z, mu / (kKappaSigma * gap), kKappaSigma * mu / gap);
    }
    for (int i : nlp_.upper_bounded()) {
      const double gap = upper[i] - nlp_.value(x, i);
      const double z = w.z_upper[i] + alpha_z * dz_upper_[i];
      w.z_upper[i] = std::clamp(z, mu / (kKappaSigma * gap), kKappaSigma * mu / gap);
    }
    for (int i = 0; i < m_inequality_; ++i) {
      const double v = w.v[i] + alpha_z * dv_[i];
      w.v[i] = std::clamp(v, mu / (kKappaSigma * w.slack[i]), kKappaSigma * mu / w.slack[i]);
    }
  }

  const bool stopped_early = summary.status == SolveStatus::iteration_limit ||
                             summary.status == SolveStatus::deadline ||
                             summary.status == SolveStatus::numerical_failure ||
                             summary.status == SolveStatus::locally_infeasible;
  if (stopped_early && summary.evaluation_status == Status::ok &&
      summary.primal <= options_.acceptable_primal_tolerance &&
      summary.dual <= options_.acceptable_dual_tolerance &&
      summary.complementarity <= options_.acceptable_complementarity_tolerance) {
    summary.status = SolveStatus::acceptable;  // the current iterate meets them
    best_.assign(x);
  }
  if (summary.status == SolveStatus::acceptable) {
    x.assign(best_);
  } else if (summary.status != SolveStatus::converged) {
    // Stopped early: a feasible (dynamically exact, suboptimal) iterate beats the best one.
    summary.feasible = has_feasible;
    x.assign(has_feasible ? feasible_ : best_);
  }
  // Report the violation of the returned iterate.
  summary.max_violation = nlp_.max_violation(x, c_, g_);
  summary.cost = nlp_.cost(x);
  summary.solve_ms = milliseconds_since(start);
  return summary;
}

}  // namespace dmoc::planner
