// The real-time iteration (Diehl, Bock, Schloeder 2005) on the interior-point machinery:
// the preparation phase linearizes at the shifted previous solution and factorizes the
// KKT matrix; the feedback phase puts the measured initial state into the initial rows
// (the initial value embedding: only the right-hand side changes, with the cost gradient
// where a path reference follows the measured state) and solves the step's
// QP (Hessian and Jacobian fixed) by interior-point iterations, the first on the prepared
// factor; one SQP step is then taken in full.
#include <algorithm>
#include <cmath>

#include "dmoc/planner/solver/solver.hpp"
#include "solver_detail.hpp"

namespace dmoc::planner {

using detail::milliseconds_since;

SolveSummary InteriorPointSolver::prepare(const Trajectory& x, double mu_max) {
  const auto start = std::chrono::steady_clock::now();
  SolveSummary& summary = prepared_summary_;
  summary = SolveSummary{};
  prepared_ = false;
  if (!valid_input(x)) return summary;  // invalid_input
  start_profile();
  linearization_.assign(x);
  const bool constraints_evaluated = initialize(linearization_, true, mu_max);
  const Status evaluated = linearize(linearization_, constraints_evaluated);
  if (evaluated != Status::ok) {
    summary.status = SolveStatus::numerical_failure;
    summary.evaluation_status = evaluated;
    return summary;
  }
  const Errors e = errors(0.0);
  summary.primal = e.primal;
  summary.dual = e.scaled_dual;
  summary.complementarity = e.scaled_complementarity;
  // The barrier follows the complementarity actually reached (a fixed state contracts
  // to the optimum as it shrinks), capped by mu_max.
  rti_mu_ = std::clamp(options_.kappa_rti * mean_complementarity(), options_.mu_rti_min,
                       std::max(mu_max, options_.mu_rti_min));
  summary.mu = rti_mu_;
  const bool factored = factor(summary, true);
  if (!factored) {
    summary.status = SolveStatus::numerical_failure;
    return summary;
  }
  summary.status = SolveStatus::real_time_step;  // ready for the feedback phase
  summary.solve_ms = milliseconds_since(start);
  summary.profile = profile_;
  prepared_ = true;
  return summary;
}

void InteriorPointSolver::qp_advance(const StepLengths& lengths, double mu) {
  // One interior-point iteration of the QP at the linearization point: d, slacks and
  // multipliers move; gaps and residuals follow d linearly (H and J stay those prepared).
  for (int i = 0; i < n_; ++i)
    qp_d_[i] += lengths.primal * dx_[i];
  for (int i : nlp_.lower_bounded())
    lower_gap_[i] = qp_lower_gap_[i] + qp_d_[i];
  for (int i : nlp_.upper_bounded())
    upper_gap_[i] = qp_upper_gap_[i] - qp_d_[i];
  advance_iterate(lengths.primal, lengths.dual, mu);
  const Multipliers& w = multipliers_;
  // Residuals of the QP at d: c + J_c d, g + J_g d, grad f + H d + J^T y - z_L + z_U.
  std::copy(qp_c_.begin(), qp_c_.end(), c_.begin());
  std::copy(qp_g_.begin(), qp_g_.end(), g_.begin());
  std::copy(gradient_.begin(), gradient_.end(), dual_residual_.begin());
  const auto& jacobian = nlp_.jacobian_pattern();
  for (std::size_t e = 0; e < jacobian.size(); ++e) {
    const Entry& entry = jacobian[e];
    const double change = jacobian_[e] * qp_d_[entry.col];
    if (entry.row < m_equality_)
      c_[entry.row] += change;
    else
      g_[entry.row - m_equality_] += change;
    dual_residual_[entry.col] += jacobian_[e] * w.y[entry.row];
  }
  const auto& hessian = nlp_.hessian_pattern();
  for (std::size_t e = 0; e < hessian.size(); ++e) {
    const Entry& entry = hessian[e];
    dual_residual_[entry.row] += hessian_[e] * qp_d_[entry.col];
    if (entry.row != entry.col) dual_residual_[entry.col] += hessian_[e] * qp_d_[entry.row];
  }
  for (int i : nlp_.lower_bounded())
    dual_residual_[i] -= w.z_lower[i];
  for (int i : nlp_.upper_bounded())
    dual_residual_[i] += w.z_upper[i];
}

SolveSummary InteriorPointSolver::feedback(const BoundaryConditions& measured, Trajectory& x) {
  const auto start = std::chrono::steady_clock::now();
  SolveSummary summary = prepared_summary_;
  if (!prepared_ || x.capacity() < linearization_.N) {
    // No factor to use: preparation failed (its status), was used, or x is too small.
    const bool ready = prepared_summary_.status == SolveStatus::real_time_step;
    summary.status = ready ? SolveStatus::invalid_input : prepared_summary_.status;
    return summary;
  }
  prepared_ = false;  // one SQP step per preparation
  start_profile();
  nlp_.set_initial_state(measured);
  // The cost's gradient at the linearization point again: a path reference that starts at
  // the measured state (PathReference) moves with it. The prepared Hessian is kept.
  nlp_.cost_gradient(linearization_, dx_);
  for (int i = 0; i < n_; ++i) {
    dual_residual_[i] += dx_[i] - gradient_[i];
    gradient_[i] = dx_[i];
  }
  const Status evaluated = nlp_.evaluate_initial_rows(linearization_, c_);
  if (evaluated != Status::ok) {
    summary.status = SolveStatus::numerical_failure;
    summary.evaluation_status = evaluated;
    return summary;
  }
  summary.primal = 0.0;
  for (double value : c_)
    summary.primal = std::max(summary.primal, std::abs(value));
  // The QP of the step, solved from d = 0 by at most rti_qp_iterations interior-point
  // iterations: the first with the prepared factor; more (each refactorized) only while a
  // bound cuts the step, i.e. while the active set changes.
  std::copy(c_.begin(), c_.end(), qp_c_.begin());
  std::copy(g_.begin(), g_.end(), qp_g_.begin());
  std::copy(lower_gap_.begin(), lower_gap_.end(), qp_lower_gap_.begin());
  std::copy(upper_gap_.begin(), upper_gap_.end(), qp_upper_gap_.begin());
  std::fill(qp_d_.begin(), qp_d_.end(), 0.0);
  StepLengths lengths;
  int qp_iterations = 0;
  for (;;) {
    compute_step(rti_mu_);
    lengths = step_lengths(rti_mu_);
    qp_advance(lengths, rti_mu_);
    ++qp_iterations;
    if (lengths.primal >= 1.0 || qp_iterations >= options_.rti_qp_iterations) break;
    if (!factor(summary, true)) break;  // keep the QP iterate reached
  }
  nlp_.retract(linearization_, qp_d_, 1.0, x);
  summary.status = SolveStatus::real_time_step;
  summary.iterations = qp_iterations;
  summary.cost = nlp_.cost(x);
  summary.max_violation = summary.primal;  // at the linearization point
  summary.elastic_max = 0.0;
  for (int i : elastic_rows_)
    summary.elastic_max = std::max(summary.elastic_max, multipliers_.elastic[i]);
  summary.solve_ms += milliseconds_since(start);
  summary.profile = profile_;
  if (callback_) {
    IterationInfo info;
    info.iteration = qp_iterations;
    info.cost = summary.cost;
    info.primal = summary.primal;
    info.mu = rti_mu_;
    info.delta_w = last_delta_w_;
    info.step = lengths.primal;
    info.line_search_trials = qp_iterations;
    info.elapsed_ms = summary.solve_ms;
    callback_(info);
  }
  return summary;
}

}  // namespace dmoc::planner
