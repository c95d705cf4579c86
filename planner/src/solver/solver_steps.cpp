// The named steps of the interior-point solver (solver.hpp), shared by the converged and
// the real-time modes: initialize, factor (with inertia correction), compute the step,
// fraction to the boundary, filter line search (or restoration), accept, finish.
// Inequality rows are g - s + t = 0 with slacks s >= 0 and, on elastic rows only,
// t >= 0 with the cost rho t + rho2 t^2 / 2 (an exact L1 penalty plus a small L2 term).
#include <algorithm>
#include <cmath>

#include "dmoc/planner/solver/solver.hpp"
#include "solver_detail.hpp"

namespace dmoc::planner {

using namespace detail;  // NOLINT: constants and helpers of this translation unit

bool InteriorPointSolver::initialize(Trajectory& x, bool warm_start, double mu) {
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
    std::fill(w.elastic.begin(), w.elastic.end(), 0.0);
    std::fill(w.w.begin(), w.w.end(), 0.0);
  }
  // Slacks from g, kept positive; elastic variables take up what g lacks.
  const bool evaluated = nlp_.evaluate_constraints(x, c_, g_) == Status::ok;
  for (int i = 0; i < m_inequality_; ++i) {
    const double floor_value = warm_start ? std::max(w.slack[i], 1e-10) : push;
    w.slack[i] = evaluated ? std::max(g_[i], floor_value) : push;
  }
  const double rho = options_.elastic_penalty;
  for (int i : elastic_rows_) {
    const double lacking = evaluated ? w.slack[i] - g_[i] : 0.0;
    if (!warm_start || !(w.elastic[i] > 0.0)) w.elastic[i] = std::max(lacking, mu / rho);
    if (!warm_start) {
      w.w[i] = rho;
    } else if (!(w.w[i] > 0.0)) {
      w.w[i] = mu / w.elastic[i];
    }
  }
  // Cold start: bound and slack multipliers 1 (IPOPT's bound_mult_init_val); warm start:
  // the stored ones, replaced by central values mu / gap where they are not positive or
  // not finite (a multiplier stored at a gap that reached 0 in round-off).
  for (int i = 0; i < m_inequality_; ++i) {
    if (!warm_start)
      w.v[i] = 1.0;
    else if (!(w.v[i] > 0.0) || !std::isfinite(w.v[i]))
      w.v[i] = mu / w.slack[i];
    if (!warm_start) w.y[m_equality_ + i] = -w.v[i];
  }
  for (int i : nlp_.lower_bounded()) {
    const double gap = nlp_.value(x, i) - lower[i];
    if (!warm_start)
      w.z_lower[i] = 1.0;
    else if (!(w.z_lower[i] > 0.0) || !std::isfinite(w.z_lower[i]))
      w.z_lower[i] = mu / gap;
  }
  for (int i : nlp_.upper_bounded()) {
    const double gap = upper[i] - nlp_.value(x, i);
    if (!warm_start)
      w.z_upper[i] = 1.0;
    else if (!(w.z_upper[i] > 0.0) || !std::isfinite(w.z_upper[i]))
      w.z_upper[i] = mu / gap;
  }
  return evaluated;
}

double InteriorPointSolver::next_barrier(double mu, double mu_min) {
  // Decrease mu (possibly several times) while the barrier subproblem is solved; each
  // decrease starts a fresh filter.
  for (;;) {
    const Errors barrier = errors(mu);
    const double barrier_error =
        std::max({barrier.primal, barrier.scaled_dual, barrier.scaled_complementarity});
    if (barrier_error > options_.kappa_epsilon * mu || mu <= mu_min) return mu;
    mu = std::max(mu_min, std::min(options_.kappa_mu * mu, std::pow(mu, options_.theta_mu)));
    filter_.clear();
  }
}

bool InteriorPointSolver::factor(SolveSummary& summary, bool reuse_correction) {
  // Diagonals: Sigma_x = z_L/(x - l) + z_U/(u - x); D = s/v (+ 1/(rho2 + w/t) elastic).
  const Multipliers& w = multipliers_;
  std::fill(primal_diagonal_.begin(), primal_diagonal_.end(), 0.0);
  for (int i : nlp_.lower_bounded())
    primal_diagonal_[i] += w.z_lower[i] / lower_gap_[i];
  for (int i : nlp_.upper_bounded())
    primal_diagonal_[i] += w.z_upper[i] / upper_gap_[i];
  std::fill(dual_diagonal_.begin(), dual_diagonal_.end(), 0.0);
  for (int i = 0; i < m_inequality_; ++i)
    dual_diagonal_[m_equality_ + i] = w.slack[i] / w.v[i];
  for (int i : elastic_rows_)
    dual_diagonal_[m_equality_ + i] += 1.0 / (options_.elastic_quadratic + w.w[i] / w.elastic[i]);
  kkt_.assemble(hessian_, jacobian_, primal_diagonal_, dual_diagonal_);

  // Inertia correction: want n positive and m negative pivots.
  const int m = m_equality_ + m_inequality_;
  double delta_w = reuse_correction ? 0.5 * last_delta_w_ : 0.0;
  for (int attempt = 0; attempt < options_.max_factorizations; ++attempt) {
    const FactorizationResult f = kkt_.factorize(delta_w, options_.epsilon_w, options_.delta_c);
    ++summary.factorizations;
    if (f.ok && f.positive == n_ && f.negative == m) {
      last_delta_w_ = delta_w;
      return true;
    }
    if (delta_w == 0.0) {
      delta_w = last_delta_w_ == 0.0 ? 1e-4 : std::max(1e-20, last_delta_w_ / 3.0);
    } else {
      delta_w *= last_delta_w_ == 0.0 ? 100.0 : 8.0;
    }
    if (delta_w > 1e40) break;
  }
  return false;
}

void InteriorPointSolver::compute_step(double mu) {
  // Right-hand side of the condensed primal-dual system, its solution, then the
  // eliminated slack, elastic and multiplier steps.
  const Multipliers& w = multipliers_;
  const double rho = options_.elastic_penalty, rho2 = options_.elastic_quadratic;
  const int m = m_equality_ + m_inequality_;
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
        -(g_[i] - w.slack[i] + w.elastic[i]) + (w.slack[i] / w.v[i]) * (y_i + mu / w.slack[i]);
  }
  for (int i : elastic_rows_) {
    const double t = w.elastic[i], q = 1.0 / (rho2 + w.w[i] / t);
    rhs_[n_ + m_equality_ + i] -= q * (mu / t - rho - rho2 * t - w.y[m_equality_ + i]);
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
  for (int i : elastic_rows_) {
    const double t = w.elastic[i], q = 1.0 / (rho2 + w.w[i] / t);
    const double y_i = w.y[m_equality_ + i] + dy_[m_equality_ + i];
    dt_[i] = q * (mu / t - rho - rho2 * t - y_i);
    dw_[i] = mu / t - w.w[i] - (w.w[i] / t) * dt_[i];
  }
  for (int i : nlp_.lower_bounded()) {
    dz_lower_[i] = mu / lower_gap_[i] - w.z_lower[i] - (w.z_lower[i] / lower_gap_[i]) * dx_[i];
  }
  for (int i : nlp_.upper_bounded()) {
    dz_upper_[i] = mu / upper_gap_[i] - w.z_upper[i] + (w.z_upper[i] / upper_gap_[i]) * dx_[i];
  }
}

InteriorPointSolver::StepLengths InteriorPointSolver::step_lengths(double mu) const {
  // Fraction to the boundary for the primal (x, s, t) and the dual (z, v, w) steps.
  const Multipliers& w = multipliers_;
  const double tau = std::max(options_.tau_min, 1.0 - mu);
  StepLengths lengths;
  auto limit = [tau](double& alpha, double value, double change) {
    if (change < 0.0) alpha = std::min(alpha, -tau * value / change);
  };
  for (int i : nlp_.lower_bounded()) {
    limit(lengths.primal, lower_gap_[i], dx_[i]);
    limit(lengths.dual, w.z_lower[i], dz_lower_[i]);
  }
  for (int i : nlp_.upper_bounded()) {
    limit(lengths.primal, upper_gap_[i], -dx_[i]);
    limit(lengths.dual, w.z_upper[i], dz_upper_[i]);
  }
  for (int i = 0; i < m_inequality_; ++i) {
    limit(lengths.primal, w.slack[i], ds_[i]);
    limit(lengths.dual, w.v[i], dv_[i]);
  }
  for (int i : elastic_rows_) {
    limit(lengths.primal, w.elastic[i], dt_[i]);
    limit(lengths.dual, w.w[i], dw_[i]);
  }
  return lengths;
}

void InteriorPointSolver::accept(Trajectory& x, const Trajectory& trial, double alpha,
                                 double alpha_z, double mu) {
  const auto lower = nlp_.lower_bounds(), upper = nlp_.upper_bounds();
  x.assign(trial);
  for (int i : nlp_.lower_bounded())
    lower_gap_[i] = nlp_.value(x, i) - lower[i];
  for (int i : nlp_.upper_bounded())
    upper_gap_[i] = upper[i] - nlp_.value(x, i);
  advance_iterate(alpha, alpha_z, mu);
}

void InteriorPointSolver::advance_iterate(double alpha, double alpha_z, double mu) {
  // Slacks, elastic variables and y by the primal step; bound, slack and elastic
  // multipliers by the dual step, kept within kKappaSigma of central (lower_gap_ and
  // upper_gap_ already at the new point).
  Multipliers& w = multipliers_;
  for (int i = 0; i < m_inequality_; ++i)
    w.slack[i] += alpha * ds_[i];
  for (int i : elastic_rows_)
    w.elastic[i] += alpha * dt_[i];
  for (std::size_t i = 0; i < w.y.size(); ++i)
    w.y[i] += alpha * dy_[i];
  auto safeguard = [mu](double value, double gap) {
    return std::clamp(value, mu / (kKappaSigma * gap), kKappaSigma * mu / gap);
  };
  for (int i : nlp_.lower_bounded())
    w.z_lower[i] = safeguard(w.z_lower[i] + alpha_z * dz_lower_[i], lower_gap_[i]);
  for (int i : nlp_.upper_bounded())
    w.z_upper[i] = safeguard(w.z_upper[i] + alpha_z * dz_upper_[i], upper_gap_[i]);
  for (int i = 0; i < m_inequality_; ++i)
    w.v[i] = safeguard(w.v[i] + alpha_z * dv_[i], w.slack[i]);
  for (int i : elastic_rows_)
    w.w[i] = safeguard(w.w[i] + alpha_z * dw_[i], w.elastic[i]);
}

void InteriorPointSolver::finish(Trajectory& x, SolveSummary& summary, bool has_feasible) {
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
  summary.elastic_max = 0.0;
  for (int i : elastic_rows_)
    summary.elastic_max = std::max(summary.elastic_max, multipliers_.elastic[i]);
}

}  // namespace dmoc::planner
