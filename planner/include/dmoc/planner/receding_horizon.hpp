// Receding-horizon replanning (the planner daemon's core, transport-free): a full plan to
// the goal (coarse-to-fine), then at every cycle a warm-started re-solve over a window that
// starts at the measured state (advanced by the expected latency) and ends on the full
// plan, or at rest at the goal once the goal is within the window. Every replan has a
// deadline and always yields a plan: the new one, the previous one shifted, or a hover
// plan, with the reason. Solvers and buffers are sized at construction.
#pragma once

#include <memory>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/planner/coarse_to_fine.hpp"

namespace dmoc::planner {

struct RecedingHorizonOptions {
  int full_N = 64;                ///< knots of the full plan to the goal
  int horizon_N = 40;             ///< knots of a window replan
  double window = 3.0;            ///< window length (s)
  double latency = 0.01;          ///< state-to-actuation delay compensated (s)
  double replan_deadline = 0.04;  ///< per window replan (s)
  double full_deadline = 2.0;     ///< per full plan (s)
  /// Relative play of a window's duration around window (a fixed-time window).
  double duration_tolerance = 1e-3;
  /// Offset-free tracking: a constant world force (wind, mass error) is estimated from
  /// successive measured velocities and the commanded forces, low-pass filtered with this
  /// time constant (s; 0 disables), bounded by disturbance_max * m g, and added to the
  /// model of every solve (HelicopterParameters::external_force).
  double disturbance_time_constant = 0.5;
  double disturbance_max = 0.3;
  /// w_Omega of the window problems: damps angular rates that minimum effort leaves free.
  double rate_weight = 1.0;
  /// Window termination (scaled, as SolverOptions): the dynamics stay at the solver's
  /// primal tolerance (1e-8); optimality is relaxed to IPOPT's acceptable levels, since the
  /// next replan refines it 50 ms later (saves ~3 of 13 iterations on the canyon).
  double window_dual_tolerance = 1e-4;
  /// Barrier at the start of a window solve warm-started from the previous window (the
  /// measured state is off that plan), and from the full plan (a resampled solution).
  double window_mu = 1e-5;
  double refine_mu = 1e-2;
  double window_complementarity_tolerance = 1e-6;
  /// Added to d_s in every solve: the distance field lower-bounds the exact distance only
  /// approximately, and plans are checked exactly against d_s before they are flown.
  double clearance_margin = 0.05;
};

enum class PlanSource { new_plan, previous_shifted, hover, none };
const char* to_string(PlanSource source);

struct ReplanResult {
  PlanSource source = PlanSource::none;
  SolveSummary summary;
  double start_time = 0.0;  ///< time (s) of the plan's first knot
  const char* reason = "";  ///< why a fallback was used
};

class RecedingHorizonPlanner {
 public:
  /// base: vehicle, weights, bounds, obstacles and terrain; its N and boundary conditions
  /// are replaced per solve.
  RecedingHorizonPlanner(const ProblemDefinition& base, const RecedingHorizonOptions& options);

  /// A new goal (rest at p with heading yaw): a full plan from the state at time t,
  /// arriving after `arrival` s (0: the optimal duration). An arrival the vehicle's h range
  /// cannot meet is refused (hover, reason given).
  ReplanResult set_goal(const Vector3& p, double yaw, const ContinuousState& state, double t,
                        double arrival = 0.0);
  /// A window replan from the state measured at time t. Allocation-free after the first.
  /// from_scratch: warm-start from the full plan instead of the plan being flown (after
  /// the vehicle left that plan); also done after a hover fallback.
  ReplanResult replan(const ContinuousState& state, double t, bool from_scratch = false);

  /// The caller's check (e.g. exact clearance) refused the plan just made at time t: go
  /// back to the plan flown before it, shifted, or hover. Allocation-free.
  ReplanResult reject_new_plan(const ContinuousState& state, double t, const char* reason);

  bool has_goal() const { return has_goal_; }
  /// The current disturbance estimate (N, world frame).
  const Vector3& disturbance() const { return disturbance_; }
  /// The plan to fly, starting at result.start_time.
  const Trajectory& plan() const { return plan_; }
  /// The external force (HelicopterParameters::external_force) plan() was solved with.
  const Vector3& plan_external_force() const { return plan_force_; }
  const Trajectory& full_plan() const { return full_; }
  double full_plan_start() const { return full_start_; }
  /// The solvers, for iteration callbacks and diagnostics.
  InteriorPointSolver& window_solver() { return *window_solver_; }
  CoarseToFineSolver& full_solver() { return *full_solver_; }

 private:
  void boundary_from_state(const ContinuousState& state, BoundaryConditions& b) const;
  void hover_plan(const ContinuousState& state, double t, ReplanResult& result);
  void observe(const ContinuousState& state, double t);
  void keep_previous();

  ProblemDefinition base_;
  RecedingHorizonOptions options_;
  std::unique_ptr<CoarseToFineSolver> full_solver_;
  std::unique_ptr<InteriorPointSolver> window_solver_;
  enum class Origin { full, window, hover };
  Trajectory full_, plan_, candidate_, previous_;
  Multipliers window_good_;  // multipliers of the last converged window plan
  Origin origin_ = Origin::hover;
  double full_start_ = 0.0, plan_start_ = 0.0, previous_start_ = 0.0;
  Origin previous_origin_ = Origin::hover;
  bool has_previous_ = false;
  bool has_goal_ = false, has_plan_ = false;
  Vector3 goal_ = Vector3::Zero();
  double goal_yaw_ = 0.0;
  // Disturbance estimation: the previous measurement.
  Vector3 disturbance_ = Vector3::Zero();
  Vector3 plan_force_ = Vector3::Zero(), previous_force_ = Vector3::Zero();
  Vector3 last_velocity_ = Vector3::Zero();
  Matrix3 last_R_ = Matrix3::Identity();
  double last_time_ = 0.0;
  bool has_last_ = false;
};

}  // namespace dmoc::planner
