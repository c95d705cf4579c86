// The filter line search of the converged mode (Waechter and Biegler 2006) along the
// retraction R <- R cay(alpha delta), and its Gauss-Newton feasibility restoration.
#include <algorithm>
#include <cmath>

#include "dmoc/planner/solver/solver.hpp"
#include "solver_detail.hpp"

namespace dmoc::planner {

using namespace detail;  // NOLINT: constants of this translation unit

InteriorPointSolver::StepOutcome InteriorPointSolver::line_search(Trajectory& x, double mu,
                                                                  const StepLengths& lengths,
                                                                  LineSearch& search,
                                                                  IterationInfo& info) {
  const ProfileScope timed(nlp_.profile(), ProfileCategory::line_search);
  Multipliers& w = multipliers_;
  const double theta = infeasibility(c_, g_, w.slack, w.elastic);
  if (filter_.empty()) {  // a new barrier subproblem
    search.theta_max = 1e4 * std::max(1.0, theta);
    search.theta_min = 1e-4 * std::max(1.0, theta);
  }
  const double rho = options_.elastic_penalty, rho2 = options_.elastic_quadratic;
  const double phi = barrier_objective(x, w.slack, w.elastic, mu);
  double phi_slope = 0.0;
  for (int i = 0; i < n_; ++i)
    phi_slope += gradient_[i] * dx_[i];
  for (int i : nlp_.lower_bounded())
    phi_slope -= mu * dx_[i] / lower_gap_[i];
  for (int i : nlp_.upper_bounded())
    phi_slope += mu * dx_[i] / upper_gap_[i];
  for (int i = 0; i < m_inequality_; ++i)
    phi_slope -= mu * ds_[i] / w.slack[i];
  for (int i : elastic_rows_)
    phi_slope += (rho + rho2 * w.elastic[i] - mu / w.elastic[i]) * dt_[i];

  double alpha = lengths.primal;
  int trials = 0;
  for (; trials < options_.max_line_search_trials; ++trials, alpha *= 0.5) {
    nlp_.retract(x, dx_, alpha, trial_);
    for (int i = 0; i < m_inequality_; ++i)
      slack_trial_[i] = w.slack[i] + alpha * ds_[i];
    for (int i : elastic_rows_)
      elastic_trial_[i] = w.elastic[i] + alpha * dt_[i];
    if (nlp_.evaluate_constraints(trial_, c_trial_, g_trial_) != Status::ok) continue;
    const double theta_trial = infeasibility(c_trial_, g_trial_, slack_trial_, elastic_trial_);
    const double phi_trial = barrier_objective(trial_, slack_trial_, elastic_trial_, mu);
    if (!std::isfinite(phi_trial) || theta_trial > search.theta_max) continue;
    bool in_filter = false;
    for (const auto& [theta_f, phi_f] : filter_) {
      if (theta_trial >= theta_f && phi_trial >= phi_f) {
        in_filter = true;
        break;
      }
    }
    if (in_filter) continue;
    const bool switching =
        theta <= search.theta_min && phi_slope < 0.0 &&
        alpha * std::pow(-phi_slope, kSwitchSPhi) > kSwitchDelta * std::pow(theta, kSwitchSTheta);
    if (switching) {
      if (phi_trial > phi + kEta * alpha * phi_slope) continue;
      // f-type step: the filter is not augmented
    } else if (theta_trial <= (1.0 - kGammaTheta) * theta || phi_trial <= phi - kGammaPhi * theta) {
      if (filter_.size() < filter_.capacity()) {
        filter_.push_back({(1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta});
      }
    } else {
      continue;
    }
    accept(x, trial_, alpha, lengths.dual, mu);
    info.step = alpha;
    info.line_search_trials = trials + 1;
    return StepOutcome::accepted;
  }
  // Feasibility restoration: a damped Gauss-Newton step on the infeasibility.
  if (theta <= options_.primal_tolerance || !restoration_step(x, theta, alpha)) {
    return theta > options_.primal_tolerance ? StepOutcome::infeasible : StepOutcome::failed;
  }
  filter_.clear();
  for (int i = 0; i < m_inequality_; ++i)
    w.v[i] = mu / w.slack[i];
  for (int i : elastic_rows_)
    w.w[i] = mu / w.elastic[i];
  info.step = alpha;
  info.line_search_trials = trials + 1;
  return StepOutcome::restored;
}

bool InteriorPointSolver::restoration_step(Trajectory& x, double theta, double& alpha) {
  // min |r + J dx|^2 + rho |dx|^2 through [rho I + Sigma_x, J^T; J, -I], which is
  // quasi-definite; slacks are reset to max(g + t, kappa s) so that only violated
  // inequalities count (elastic variables are held). Accepted when the l1 infeasibility
  // drops.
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
    rhs_[n_ + m_equality_ + i] = -(g_[i] - w.slack[i] + w.elastic[i]);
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
      slack_trial_[i] = std::max(g_trial_[i] + w.elastic[i], kSlackFraction * w.slack[i]);
    }
    const double theta_trial = infeasibility(c_trial_, g_trial_, slack_trial_, w.elastic);
    if (theta_trial <= (1.0 - 1e-4 * alpha) * theta) {
      x.assign(trial_);
      for (int i = 0; i < m_inequality_; ++i)
        w.slack[i] = slack_trial_[i];
      return true;
    }
  }
  return false;
}

}  // namespace dmoc::planner
