#include "dmoc/planner/receding_horizon.hpp"

#include <algorithm>
#include <cmath>

namespace dmoc::planner {

const char* to_string(PlanSource source) {
  switch (source) {
    case PlanSource::new_plan:
      return "new plan";
    case PlanSource::previous_shifted:
      return "previous plan, shifted";
    case PlanSource::hover:
      return "hover";
    case PlanSource::none:
      return "none";
  }
  return "unknown";
}

namespace {

ProblemDefinition with_structure(ProblemDefinition base, int N, double clearance_margin) {
  base.N = N;
  base.terrain.safety_distance += clearance_margin;
  base.boundary.terminal_rotation = TerminalRotation::yaw_only;
  base.boundary.exact_initial_velocity = true;  // the measured state's velocities
  return base;
}

double yaw_of(const Matrix3& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace

RecedingHorizonPlanner::RecedingHorizonPlanner(const ProblemDefinition& base,
                                               const RecedingHorizonOptions& options)
    : base_(base),
      options_(options),
      full_(options.full_N),
      plan_(std::max(options.full_N, options.horizon_N)),
      candidate_(options.horizon_N),
      previous_(std::max(options.full_N, options.horizon_N)) {
  SolverOptions full_options;
  full_options.deadline_seconds = options.full_deadline;
  full_solver_ = std::make_unique<CoarseToFineSolver>(
      with_structure(base, options.full_N, options.clearance_margin), full_options);
  SolverOptions window_options;
  window_options.deadline_seconds = options.replan_deadline;
  window_options.max_iterations = 50;
  window_options.mu_warm = options.window_mu;
  window_options.dual_tolerance = options.window_dual_tolerance;
  window_options.complementarity_tolerance = options.window_complementarity_tolerance;
  window_solver_ = std::make_unique<InteriorPointSolver>(
      with_structure(base, options.horizon_N, options.clearance_margin), window_options);
  window_good_.resize(window_solver_->nlp().variable_count(),
                      window_solver_->nlp().equality_count(),
                      window_solver_->nlp().inequality_count());
}

void RecedingHorizonPlanner::boundary_from_state(const ContinuousState& state,
                                                 BoundaryConditions& b) const {
  // Advance by the latency along the current velocities: the plan starts when it lands.
  const double dt = options_.latency;
  b.R_initial = state.R * so3::exp(dt * state.Omega);
  b.p_initial = state.p + dt * state.v;
  b.Omega_initial = state.Omega;
  b.velocity_initial = state.v;
}

void RecedingHorizonPlanner::observe(const ContinuousState& state, double t) {
  // m (v - v_last) / dt = mean commanded force + f_g + disturbance (translation only),
  // the commanded force taken from the plan flown since the last measurement.
  const HelicopterParameters& vehicle = base_.vehicle;
  auto commanded_force = [&](const Matrix3& R, double time) -> Vector3 {
    if (!has_plan_) return R * Vector3(0.0, 0.0, vehicle.m * vehicle.g);
    const Knot commanded = sample(plan_, time - plan_start_);
    return R * (F_V(commanded.alpha) * commanded.u);
  };
  const double dt = t - last_time_;
  const double tau = options_.disturbance_time_constant;
  if (tau > 0.0 && has_last_ && dt > 0.0 && dt < 0.5 && state.v.allFinite()) {
    const Vector3 mean_force =
        0.5 * (commanded_force(last_R_, last_time_) + commanded_force(state.R, t));
    const Vector3 raw =
        vehicle.m * (state.v - last_velocity_) / dt - mean_force - gravity_force(vehicle);
    disturbance_ += (dt / (tau + dt)) * (raw - disturbance_);
    const double limit = options_.disturbance_max * vehicle.m * vehicle.g;
    if (disturbance_.norm() > limit) disturbance_ *= limit / disturbance_.norm();
  }
  last_velocity_ = state.v;
  last_R_ = state.R;
  last_time_ = t;
  has_last_ = true;
}

ReplanResult RecedingHorizonPlanner::set_goal(const Vector3& p, double yaw,
                                              const ContinuousState& state, double t,
                                              double arrival) {
  ReplanResult result;
  observe(state, t);
  goal_ = p;
  goal_yaw_ = yaw;
  ProblemDefinition problem = with_structure(base_, options_.full_N, options_.clearance_margin);
  problem.vehicle.external_force = disturbance_;
  boundary_from_state(state, problem.boundary);
  // The scenario's route guess belongs to the scenario's goal; other goals start from the
  // straight line, timed at a moderate speed.
  if ((p - base_.boundary.p_final).norm() > 1.0) {
    problem.guess.waypoint_count = 0;
    problem.guess.duration = std::max(2.0, (p - problem.boundary.p_initial).norm() / 4.0);
  }
  problem.boundary.p_final = p;
  problem.boundary.yaw_final = yaw;
  problem.boundary.Omega_final.setZero();
  problem.boundary.velocity_final.setZero();
  problem.duration = arrival;
  if (arrival > 0.0 &&
      !(arrival / options_.full_N >= base_.h_min && arrival / options_.full_N <= base_.h_max)) {
    result.reason = "arrival time outside what the h range allows";
    has_goal_ = false;
    hover_plan(state, t, result);
    return result;
  }
  if (full_solver_->update_problem(problem) != Status::ok) {
    result.reason = "goal problem has the wrong structure";
    hover_plan(state, t, result);
    return result;
  }
  result.summary = full_solver_->solve(full_).final;
  if (result.summary.status != SolveStatus::converged) {
    result.reason = "full plan to the goal failed";
    has_goal_ = false;
    hover_plan(state, t, result);
    return result;
  }
  has_goal_ = true;
  full_start_ = t + options_.latency;
  keep_previous();
  plan_.assign(full_);
  plan_force_ = problem.vehicle.external_force;
  plan_start_ = full_start_;
  has_plan_ = true;
  origin_ = Origin::full;
  result.source = PlanSource::new_plan;
  result.start_time = plan_start_;
  return result;
}

ReplanResult RecedingHorizonPlanner::replan(const ContinuousState& state, double t,
                                            bool from_scratch) {
  ReplanResult result;
  observe(state, t);
  if (!has_goal_) {
    result.reason = "no goal";
    hover_plan(state, t, result);
    return result;
  }
  const double start = t + options_.latency;
  const double along = start - full_start_;  // time along the full plan
  const double remaining = full_.duration() - along;
  ProblemDefinition problem = with_structure(base_, options_.horizon_N, options_.clearance_margin);
  problem.vehicle.external_force = disturbance_;
  problem.weights.w_Omega = options_.rate_weight;
  boundary_from_state(state, problem.boundary);
  // A window of fixed length (a fixed-time problem, well posed at any distance to go).
  // It ends on the full plan or, once the full plan ends inside it, at rest at the goal:
  // the vehicle arrives and holds there.
  const double window = options_.window;
  if (remaining <= window) {
    problem.boundary.p_final = goal_;
    problem.boundary.yaw_final = goal_yaw_;
    problem.boundary.Omega_final.setZero();
    problem.boundary.velocity_final.setZero();
  } else {
    // End on the full plan: its position, heading and average velocities there.
    const double end = along + window;
    const Knot target = sample(full_, end);
    BoundaryConditions ending;
    start_from(full_, std::max(end - full_.h, 0.0), ending);
    problem.boundary.p_final = target.p;
    problem.boundary.yaw_final = yaw_of(target.R);
    problem.boundary.Omega_final = ending.Omega_initial;
    problem.boundary.velocity_final = ending.velocity_initial;
  }
  // A free duration would let the window end anywhere on the full plan (a slow,
  // ill-posed direction for the solver): it keeps its length to a small tolerance.
  const double h = window / options_.horizon_N;
  problem.h_min = std::max(base_.h_min, h * (1.0 - options_.duration_tolerance));
  problem.h_max = std::min(base_.h_max, h * (1.0 + options_.duration_tolerance));
  if (problem.h_min > problem.h_max) {  // window / N outside the vehicle's h range
    problem.h_min = base_.h_min;
    problem.h_max = base_.h_max;
  }
  // Continuity: the plan starts with the controls the vehicle applies at its start.
  {
    const Knot applied = sample(plan_, start - plan_start_);
    problem.boundary.fix_initial_controls = true;
    problem.boundary.u_initial = applied.u;
    problem.boundary.alpha_initial = applied.alpha;
  }
  if (window_solver_->update_problem(problem) != Status::ok) {
    result.reason = "window problem has the wrong structure";
    hover_plan(state, t, result);
    return result;
  }
  // Warm start: the current plan resampled over the new window, multipliers carried. From
  // scratch (or after a hover), the full plan is the reference instead, offset so that it
  // starts at the measured position, the offset fading out over the window.
  const bool scratch = from_scratch || origin_ == Origin::hover;
  const Trajectory& reference = scratch ? full_ : plan_;
  const double reference_start = scratch ? full_start_ : plan_start_;
  const Origin reference_origin = scratch ? Origin::full : origin_;
  const double shift = std::max(start - reference_start, 0.0);
  {
    const int N = options_.horizon_N;
    candidate_.N = N;
    candidate_.h = window / N;
    // Past the end of the reference, the guess continues along the full plan, re-anchored
    // at that end (a window's end matches the full plan only in p and yaw):
    // g = g_end * (full(tau_end)^-1 full(tau)), so the last segments keep the full plan's
    // body velocities.
    const double end = reference.duration();
    const Knot reference_end = sample(reference, end);
    const Knot full_end = sample(full_, reference_start + end - full_start_);
    const Vector3 offset = problem.boundary.p_initial - sample(reference, shift).p;
    for (int j = 0; j <= N; ++j) {
      const double tau = shift + j * candidate_.h;  // time along the reference
      Knot& knot = candidate_.knots[j];
      if (tau <= end) {
        knot = sample(reference, tau);
      } else {
        const Knot beyond = sample(full_, reference_start + tau - full_start_);
        knot = beyond;
        knot.R = reference_end.R * (full_end.R.transpose() * beyond.R);
        knot.p = reference_end.p + (beyond.p - full_end.p);
      }
      if (scratch) knot.p += (1.0 - static_cast<double>(j) / N) * offset;
    }
    for (int j = 0; j < N; ++j) {
      candidate_.Omega[j] =
          so3::cay_inverse(candidate_.knots[j].R.transpose() * candidate_.knots[j + 1].R) /
          candidate_.h;
    }
  }
  candidate_.knots[0].R = problem.boundary.R_initial;
  candidate_.knots[0].p = problem.boundary.p_initial;
  candidate_.knots[0].u = problem.boundary.u_initial;
  candidate_.knots[0].alpha = problem.boundary.alpha_initial;
  // Multipliers of whichever solve produced the reference.
  if (reference_origin == Origin::window) {
    resample_multipliers(window_solver_->nlp(), window_good_, reference, shift, window,
                         window_solver_->nlp(), window_solver_->multipliers());
  } else {
    resample_multipliers(full_solver_->finest().nlp(), full_solver_->finest().multipliers(),
                         reference, shift, window, window_solver_->nlp(),
                         window_solver_->multipliers());
  }
  // From the full plan (another resolution: close to, not on, the window's solution) the
  // barrier starts higher, as a refined level of coarse-to-fine does.
  window_solver_->options().mu_warm =
      reference_origin == Origin::full ? options_.refine_mu : options_.window_mu;
  result.summary = window_solver_->solve(candidate_, true);
  // A window stopped by its deadline or cap on a feasible iterate is flown (dynamically
  // exact, not optimal) rather than a shifted plan the vehicle has already left.
  const bool feasible =
      result.summary.feasible && (result.summary.status == SolveStatus::deadline ||
                                  result.summary.status == SolveStatus::iteration_limit);
  if (result.summary.status == SolveStatus::converged ||
      result.summary.status == SolveStatus::acceptable || feasible) {
    if (feasible) result.reason = "feasible, not optimal (deadline or iteration cap)";
    keep_previous();
    plan_.assign(candidate_);
    plan_force_ = problem.vehicle.external_force;
    plan_start_ = start;
    origin_ = Origin::window;
    const Multipliers& m = window_solver_->multipliers();  // same sizes: no allocation
    window_good_.y = m.y;
    window_good_.z_lower = m.z_lower;
    window_good_.z_upper = m.z_upper;
    window_good_.slack = m.slack;
    window_good_.v = m.v;
    result.source = PlanSource::new_plan;
    result.start_time = plan_start_;
    return result;
  }
  result.reason = to_string(result.summary.status);
  if (has_plan_ && start - plan_start_ < plan_.duration()) {
    result.source = PlanSource::previous_shifted;  // keep flying the last plan in time
    result.start_time = plan_start_;
    return result;
  }
  hover_plan(state, t, result);
  return result;
}

void RecedingHorizonPlanner::keep_previous() {
  has_previous_ = has_plan_;
  if (!has_plan_) return;
  previous_.assign(plan_);
  previous_force_ = plan_force_;
  previous_start_ = plan_start_;
  previous_origin_ = origin_;
}

ReplanResult RecedingHorizonPlanner::reject_new_plan(const ContinuousState& state, double t,
                                                     const char* reason) {
  ReplanResult result;
  result.reason = reason;
  const double start = t + options_.latency;
  if (has_previous_ && start - previous_start_ < previous_.duration()) {
    plan_.assign(previous_);
    plan_force_ = previous_force_;
    plan_start_ = previous_start_;
    origin_ = previous_origin_;
    has_previous_ = false;
    result.source = PlanSource::previous_shifted;
    result.start_time = plan_start_;
    return result;
  }
  hover_plan(state, t, result);
  return result;
}

void RecedingHorizonPlanner::hover_plan(const ContinuousState& state, double t,
                                        ReplanResult& result) {
  // Hold the current position and attitude at hover thrust.
  const int N = options_.horizon_N;
  plan_.N = N;
  plan_.h = options_.window / N;
  for (int k = 0; k <= N; ++k) {
    Knot& knot = plan_.knots[k];
    knot.R = state.R;
    knot.p = state.p;
    knot.u = Vector2(base_.vehicle.m * base_.vehicle.g, 0.0);
    knot.alpha.setZero();
    if (k < N) plan_.Omega[k].setZero();
  }
  plan_start_ = t + options_.latency;
  plan_force_ = disturbance_;
  has_plan_ = true;
  origin_ = Origin::hover;
  result.source = PlanSource::hover;
  result.start_time = plan_start_;
}

}  // namespace dmoc::planner
