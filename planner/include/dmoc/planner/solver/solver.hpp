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
#include <string>
#include <vector>

#include "dmoc/planner/solver/kkt.hpp"
#include "dmoc/planner/transcription/nlp.hpp"

namespace dmoc::planner {

enum class SolveStatus {
  converged,
  acceptable,          ///< stopped (stalled, cap or deadline) within the acceptable tolerances
  real_time_step,      ///< one real-time iteration taken (bounded work, not converged)
  deadline,            ///< wall-clock deadline reached; best iterate returned
  iteration_limit,     ///< max_iterations reached; best iterate returned
  locally_infeasible,  ///< the line search stalled away from feasibility
  numerical_failure,   ///< factorization or evaluation failed beyond correction
  invalid_input,       ///< non-finite or inconsistent input
};
const char* to_string(SolveStatus status);

/// Fixed at construction (the solver's workspace and behaviour); per-solve values are the
/// arguments of solve(), prepare() and feedback().
struct SolverOptions {
  double primal_tolerance = 1e-8;           ///< max |c|, |g - s|
  double dual_tolerance = 1e-6;             ///< scaled max |grad L|
  double complementarity_tolerance = 1e-8;  ///< scaled max slack * multiplier
  int max_iterations = 200;
  double deadline_seconds = std::numeric_limits<double>::infinity();
  double mu_initial = 0.1;        ///< barrier parameter, cold start
  double mu_warm = 1e-9;          ///< barrier parameter, warm start (default of WarmStart)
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
  int max_factorizations = 60;  ///< inertia-correction attempts per iteration
  /// A solve that stalls, or hits its cap or deadline, within these is `acceptable`.
  double acceptable_primal_tolerance = 1e-6;
  double acceptable_dual_tolerance = 1e-4;
  double acceptable_complementarity_tolerance = 1e-5;
  /// Elastic terrain rows (an exact L1 penalty): g + t - s = 0 with s, t >= 0 and the cost
  /// elastic_penalty t + elastic_quadratic t^2 / 2, so a subproblem near the terrain is
  /// never infeasible. Exact (t = 0) while the rows' multipliers stay below the penalty.
  /// <= 0: terrain rows are plain inequalities.
  double elastic_penalty = 0.0;
  double elastic_quadratic = 1.0;
  /// Real-time iteration: the barrier of a step is kappa_rti times the mean
  /// complementarity at the linearization point, within [mu_rti_min, the mu given].
  double kappa_rti = 0.1;
  double mu_rti_min = 1e-9;
  /// Interior-point iterations on the QP of a real-time step (the first uses the prepared
  /// factor; each further one refactorizes and is taken only while a bound cuts the step).
  int rti_qp_iterations = 10;
  /// Time every solve, preparation and feedback by category (SolveSummary::profile): a few
  /// clock reads per row pass and per factorization.
  bool profile = false;

  /// Empty when every field is in its range; else the first that is not, with its range.
  /// InteriorPointSolver refuses to solve (invalid_input) with options that fail it.
  std::string validate() const;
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
  double mu = 0.0;           ///< the barrier of the last step
  int factorizations = 0;    ///< LDL^T factorizations (inertia corrections included)
  double elastic_max = 0.0;  ///< largest elastic variable t (terrain rows' violation paid)
  Status evaluation_status = Status::ok;  ///< the last core error, if any
  /// Where this call's time went (zero unless SolverOptions::profile); solve_ms less its
  /// sum is the solver's own bookkeeping.
  SolveProfile profile;
};

/// Which stopping rule lets a caller fly a solve's iterate.
enum class AcceptancePolicy {
  optimal,             ///< converged or acceptable only
  feasible_when_late,  ///< also a feasible iterate of a solve stopped by deadline or cap
  real_time,           ///< also a real-time step (the caller re-integrates and checks it)
};
/// True when the summary's iterate may be flown under the policy.
bool usable(const SolveSummary& summary, AcceptancePolicy policy);

/// Multipliers of a solution, kept for warm starts: y = [y_c; y_g] with
/// L = f + y^T [c; g - s + t] - z_L^T (x - l) - z_U^T (u - x) - v^T s - w^T t, and the
/// elastic variables t (0 on rows that are not elastic).
struct Multipliers {
  std::vector<double> y, z_lower, z_upper, slack, v, elastic, w;
  void resize(int n, int m_equality, int m_inequality);
  /// Copies values of equal sizes (no allocation).
  void copy_from(const Multipliers& other);
};

/// Per-solve warm start: the stored multipliers are used and the barrier starts at mu.
struct WarmStart {
  double mu = 1e-9;
  /// This solve's wall-clock deadline (s); < 0: SolverOptions::deadline_seconds.
  double deadline_seconds = -1.0;
};

class InteriorPointSolver {
 public:
  InteriorPointSolver(const ProblemDefinition& problem, const SolverOptions& options = {});

  const TrajectoryNlp& nlp() const { return nlp_; }
  const SolverOptions& options() const { return options_; }
  /// SolverOptions::validate() of the options given: when not empty, every solve returns
  /// invalid_input.
  const std::string& options_error() const { return options_error_; }
  /// New boundary conditions, weights or obstacles with the same structure; no allocation.
  Status update_problem(const ProblemDefinition& problem) { return nlp_.update(problem); }

  /// Solves to convergence from x (in: initial guess; out: best iterate), cold.
  SolveSummary solve(Trajectory& x);
  /// The same within this solve's wall-clock deadline (s; < 0: SolverOptions::deadline_seconds).
  SolveSummary solve_cold(Trajectory& x, double deadline_seconds);
  /// Warm: from the stored multipliers (of the last solve, or set through multipliers())
  /// with the barrier at warm.mu.
  SolveSummary solve(Trajectory& x, const WarmStart& warm);
  /// solve(x) or solve(x, WarmStart{options().mu_warm}).
  SolveSummary solve(Trajectory& x, bool warm_start);

  /// Real-time iteration (Diehl, Bock, Schloeder 2005), preparation phase: linearizes at x
  /// (the shifted previous solution, its first knot at the predicted state) with the stored
  /// multipliers, and factorizes the KKT matrix. Bounded work: one evaluation of the
  /// derivatives, at most max_factorizations factorizations. mu_max caps the barrier.
  SolveSummary prepare(const Trajectory& x, double mu_max);
  /// Feedback phase: the measured initial state (R_initial, p_initial, Omega_initial,
  /// velocity_initial of `measured`) replaces the predicted one in the initial rows; the
  /// step's QP is solved by at most rti_qp_iterations interior-point iterations (the first
  /// on the prepared factor, further ones refactorized only while a bound cuts the step)
  /// and the full step gives x and the multipliers. Status real_time_step; the iterate is
  /// not re-evaluated (its dynamics hold to first order: re-integrate it before flying it).
  SolveSummary feedback(const BoundaryConditions& measured, Trajectory& x);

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
  struct StepLengths {
    double primal = 1.0, dual = 1.0;
  };
  struct LineSearch {  // filter bounds of the current barrier subproblem
    double theta_max = 0.0, theta_min = 0.0;
  };
  enum class StepOutcome { accepted, restored, infeasible, failed };

  // The named steps shared by the converged and real-time modes.
  bool valid_input(const Trajectory& x) const;
  /// Returns whether it evaluated c and g at x (then linearize may skip them).
  bool initialize(Trajectory& x, bool warm_start, double mu);
  Status linearize(const Trajectory& x, bool constraints_evaluated = false);
  /// Assembles and factorizes with inertia correction; reuse_correction starts from half
  /// the last correction (real time: the same Hessian needs about the same) instead of 0.
  bool factor(SolveSummary& summary, bool reuse_correction = false);
  void qp_advance(const StepLengths& lengths, double mu);
  void compute_step(double mu);
  StepLengths step_lengths(double mu) const;
  void accept(Trajectory& x, const Trajectory& trial, double alpha, double alpha_z, double mu);
  void advance_iterate(double alpha, double alpha_z, double mu);
  StepOutcome line_search(Trajectory& x, double mu, const StepLengths& lengths, LineSearch& search,
                          IterationInfo& info);
  double next_barrier(double mu, double mu_min);
  void finish(Trajectory& x, SolveSummary& summary, bool has_feasible);

  SolveSummary solve_from(Trajectory& x, bool warm_start, double mu, double deadline_seconds);
  Errors errors(double mu) const;
  double mean_complementarity() const;
  double barrier_objective(const Trajectory& x, std::span<const double> slack,
                           std::span<const double> elastic, double mu) const;
  double infeasibility(std::span<const double> c, std::span<const double> g,
                       std::span<const double> slack, std::span<const double> elastic) const;
  bool restoration_step(Trajectory& x, double theta, double& alpha);

  TrajectoryNlp nlp_;
  const SolverOptions options_;
  const std::string options_error_;
  KktSystem kkt_;
  Multipliers multipliers_;
  std::function<void(const IterationInfo&)> callback_;

  // Workspace (sized once).
  int n_, m_equality_, m_inequality_;
  std::vector<int> elastic_rows_;  // inequality rows with an elastic variable
  Trajectory trial_, best_, feasible_, linearization_;
  std::vector<double> gradient_, c_, g_, jacobian_, hessian_;
  std::vector<double> c_trial_, g_trial_, slack_trial_, elastic_trial_;
  std::vector<double> x_values_, lower_gap_, upper_gap_;
  std::vector<double> primal_diagonal_, dual_diagonal_, rhs_, step_;
  std::vector<double> dx_, dy_, ds_, dz_lower_, dz_upper_, dv_, dt_, dw_, dual_residual_,
      zero_hessian_;
  std::vector<double> qp_d_, qp_c_, qp_g_, qp_lower_gap_, qp_upper_gap_;  // QP of an RTI step
  std::vector<std::pair<double, double>> filter_;
  double last_delta_w_ = 0.0;
  double rti_mu_ = 0.0;  // barrier of the prepared step
  SolveSummary prepared_summary_;
  bool prepared_ = false;
  SolveProfile profile_;
  /// Clears profile_ and points the NLP and the KKT system at it (SolverOptions::profile).
  void start_profile();
};

}  // namespace dmoc::planner
