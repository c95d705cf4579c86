// A primal-dual interior-point SQP for problem (18): Newton steps on the barrier KKT
// conditions with the exact Hessian of the Lagrangian, inertia-corrected LDL^T of a KKT
// matrix with a fixed pattern, and a filter line search along the retraction
// R <- R cay(alpha delta). Everything is allocated at construction.
//
// Why interior point: the KKT pattern never changes (an active set would change it), so
// one AMD ordering and one symbolic factorization serve every iteration and every
// warm-started re-solve.
#pragma once

#include <chrono>
#include <functional>
#include <limits>
#include <vector>

#include "dmoc/planner/kkt.hpp"
#include "dmoc/planner/nlp.hpp"

namespace dmoc::planner {

enum class SolveStatus {
  converged,
  acceptable,          ///< stopped (stalled, cap or deadline) within the acceptable tolerances
  deadline,            ///< wall-clock deadline reached; best iterate returned
  iteration_limit,     ///< max_iterations reached; best iterate returned
  locally_infeasible,  ///< the line search stalled away from feasibility
  numerical_failure,   ///< factorization or evaluation failed beyond correction
  invalid_input,       ///< non-finite or inconsistent input
};
const char* to_string(SolveStatus status);

struct SolverOptions {
  double primal_tolerance = 1e-8;           ///< max |c|, |g - s|
  double dual_tolerance = 1e-6;             ///< scaled max |grad L|
  double complementarity_tolerance = 1e-8;  ///< scaled max slack * multiplier
  int max_iterations = 200;
  double deadline_seconds = std::numeric_limits<double>::infinity();
  double mu_initial = 0.1;        ///< barrier parameter, cold start
  double mu_warm = 1e-9;          ///< barrier parameter, warm start
  double kappa_mu = 0.2;          ///< linear barrier decrease
  double theta_mu = 1.5;          ///< superlinear barrier decrease
  double kappa_epsilon = 10.0;    ///< barrier subproblem tolerance factor
  double tau_min = 0.99;          ///< fraction to the boundary
  double bound_push = 1e-2;       ///< initial distance from bounds (relative)
  double warm_bound_push = 1e-6;  ///< the same for warm starts
  double delta_c = 1e-9;          ///< dual regularization, removed by refinement
  double epsilon_w = 1e-9;        ///< primal regularization, removed by refinement
  int refinement_steps = 3;
  int max_line_search_trials = 30;
  /// A solve that stalls, or hits its cap or deadline, within these is `acceptable`.
  double acceptable_primal_tolerance = 1e-6;
  double acceptable_dual_tolerance = 1e-4;
  double acceptable_complementarity_tolerance = 1e-5;
};

struct IterationInfo {
  int iteration = 0;
  double cost = 0.0;
  double primal = 0.0;  ///< max constraint violation
  double dual = 0.0;    ///< unscaled max |grad L|
  double complementarity = 0.0;
  double mu = 0.0;
  double delta_w = 0.0;  ///< inertia correction
  double step = 0.0;     ///< primal step length of the previous iteration
  int line_search_trials = 0;
  double elapsed_ms = 0.0;
};

struct SolveSummary {
  SolveStatus status = SolveStatus::invalid_input;
  int iterations = 0;
  double cost = 0.0;
  double primal = 0.0;
  double dual = 0.0;  ///< scaled, as in the termination test
  double complementarity = 0.0;
  double max_violation = 0.0;  ///< max equality residual and inequality violation
  /// Stopped early (cap, deadline, failure) but the returned x is the last iterate whose
  /// primal violation met acceptable_primal_tolerance: feasible, not optimal.
  bool feasible = false;
  double solve_ms = 0.0;
  Status evaluation_status = Status::ok;  ///< the last core error, if any
};

/// Multipliers of a solution, kept for warm starts: y = [y_c; y_g] with
/// L = f + y^T [c; g - s] - z_L^T (x - l) - z_U^T (u - x) - v^T s.
struct Multipliers {
  std::vector<double> y, z_lower, z_upper, slack, v;
  void resize(int n, int m_equality, int m_inequality);
};

class InteriorPointSolver {
 public:
  InteriorPointSolver(const ProblemDefinition& problem, const SolverOptions& options = {});

  const TrajectoryNlp& nlp() const { return nlp_; }
  SolverOptions& options() { return options_; }
  /// New boundary conditions, weights or obstacles with the same structure; no allocation.
  Status update_problem(const ProblemDefinition& problem) { return nlp_.update(problem); }

  /// Solves from x (in: initial guess or warm trajectory; out: best iterate). With
  /// warm_start the stored multipliers (from the last solve, or set by the caller through
  /// multipliers()) are used and the barrier starts at mu_warm.
  SolveSummary solve(Trajectory& x, bool warm_start = false);

  Multipliers& multipliers() { return multipliers_; }
  const Multipliers& multipliers() const { return multipliers_; }

  /// Called once per iteration, before the step; it must not throw.
  void set_iteration_callback(std::function<void(const IterationInfo&)> callback) {
    callback_ = std::move(callback);
  }

 private:
  struct Errors {
    double primal, dual, complementarity, scaled_dual, scaled_complementarity;
  };
  Status evaluate(const Trajectory& x, bool with_hessian);
  Errors errors(double mu) const;
  double barrier_objective(const Trajectory& x, std::span<const double> slack, double mu) const;
  double infeasibility(std::span<const double> c, std::span<const double> g,
                       std::span<const double> slack) const;
  void initialize(Trajectory& x, bool warm_start, double mu);
  bool restoration_step(Trajectory& x, double theta, double& alpha);

  TrajectoryNlp nlp_;
  SolverOptions options_;
  KktSystem kkt_;
  Multipliers multipliers_;
  std::function<void(const IterationInfo&)> callback_;

  // Workspace (sized once).
  int n_, m_equality_, m_inequality_;
  Trajectory trial_, best_, feasible_;
  std::vector<double> gradient_, c_, g_, jacobian_, hessian_;
  std::vector<double> c_trial_, g_trial_, slack_trial_;
  std::vector<double> x_values_, lower_gap_, upper_gap_;
  std::vector<double> primal_diagonal_, dual_diagonal_, rhs_, step_;
  std::vector<double> dx_, dy_, ds_, dz_lower_, dz_upper_, dv_, dual_residual_, zero_hessian_;
  std::vector<std::pair<double, double>> filter_;
  double last_delta_w_ = 0.0;
};

}  // namespace dmoc::planner
