#include "dmoc/planner/horizon/receding_horizon.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Geometry>

#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/planner/problem/reintegrate.hpp"
#include "receding_horizon_detail.hpp"

namespace dmoc::planner {

using namespace detail;

RecedingHorizonPlanner::RecedingHorizonPlanner(const ProblemDefinition& base,
                                               const RecedingHorizonOptions& options)
    : base_(base),
      options_error_(options.validate()),
      options_(options_error_.empty() ? options : RecedingHorizonOptions{}),
      estimator_(
          DisturbanceEstimatorOptions{options_.disturbance_time_constant, options_.disturbance_max,
                                      options_.goal_integral_gain, options_.goal_integral_radius,
                                      options_.goal_integral_speed, options_.goal_integral_limit}),
      full_(options_.refine_full_plans ? 2 * options_.full_N : options_.full_N),
      plan_(std::max(full_.capacity(), options_.horizon_N)),
      candidate_(options_.horizon_N),
      previous_(std::max(full_.capacity(), options_.horizon_N)),
      iterate_(options_.horizon_N),
      next_iterate_(options_.horizon_N) {
  SolverOptions full_options;
  full_options.deadline_seconds = options_.full_deadline;
  full_options.profile = options_.profile;
  ProblemDefinition full = with_structure(
      base, options_.full_N, options_.clearance_margin + options_.reference_clearance_margin);
  full_separation(0.0, 0.0, full);
  full_solver_ = std::make_unique<CoarseToFineSolver>(full, full_options, 16, 1e-2,
                                                      options_.refine_full_plans);
  SolverOptions window_options;
  window_options.deadline_seconds = options_.replan_deadline;
  window_options.profile = options_.profile;
  window_options.max_iterations = 50;
  window_options.mu_warm = options_.window_mu;
  window_options.dual_tolerance = options_.window_dual_tolerance;
  window_options.complementarity_tolerance = options_.window_complementarity_tolerance;
  window_options.elastic_penalty = options_.elastic_penalty;
  window_options.elastic_quadratic = options_.elastic_quadratic;
  window_problem_ = window_structure(base, options_);
  reference_.assign(static_cast<std::size_t>(options_.horizon_N) + 1, base.boundary.p_initial);
  reference_yaw_.assign(reference_.size(), 0.0);
  reference_plan_ = reference_;
  reference_plan_yaw_ = reference_yaw_;
  window_problem_.reference = {reference_.data(), reference_yaw_.data(), options_.track_weight,
                               options_.track_heading_weight};
  window_separation(0.0, 0.0, window_problem_);
  window_solver_ = std::make_unique<InteriorPointSolver>(window_problem_, window_options);
  window_good_.resize(window_solver_->nlp().variable_count(),
                      window_solver_->nlp().equality_count(),
                      window_solver_->nlp().inequality_count());
}

void RecedingHorizonPlanner::boundary_from_state(const ContinuousState& state, double dt,
                                                 BoundaryConditions& b) const {
  // Advance by dt (the latency) along the current velocities: the plan starts when it lands.
  b.R_initial = state.R * so3::exp(dt * state.Omega);
  b.p_initial = state.p + dt * state.v;
  b.Omega_initial = state.Omega;
  b.velocity_initial = state.v;
}

void RecedingHorizonPlanner::set_applied_controls(const Vector2& u, const Vector2& alpha,
                                                  bool tracking) {
  applied_u_ = u;
  applied_alpha_ = alpha;
  has_applied_ = u.allFinite() && alpha.allFinite();
  applied_tracking_ = tracking;
}

Vector3 RecedingHorizonPlanner::model_force() const {
  // Bounded; what every solve's model adds to gravity.
  return estimator_.disturbance();
}

void RecedingHorizonPlanner::observe(const ContinuousState& state, double t) {
  // The applied force: what the vehicle reports, or else the plan's at that time.
  const HelicopterParameters& vehicle = base_.vehicle;
  const bool reported = has_applied_;
  has_applied_ = false;                                      // belongs to this state only
  if (!state.v.allFinite() || !state.R.allFinite()) return;  // forgotten, not stored
  Vector3 force;
  if (reported) {
    force = state.R * (F_V(applied_alpha_) * applied_u_);
  } else if (has_plan_) {
    const Knot commanded = sample(plan_, t - plan_start_);
    force = state.R * (F_V(commanded.alpha) * commanded.u);
  } else {
    force = state.R * Vector3(0.0, 0.0, vehicle.m * vehicle.g);
  }
  // The goal integral runs once the goal's full plan has ended. A tracking vehicle needs it
  // too: it tracks the window exactly, and a window at rest at the goal puts off the last
  // few decimetres to its end, cycle after cycle.
  const bool ended = has_goal_ && t - full_start_ > full_.duration();
  estimator_.observe(vehicle, state, t, force, ended ? &goal_ : nullptr);
}

ReplanResult& RecedingHorizonPlanner::refuse_goal(const ContinuousState& state, double t,
                                                  const char* reason, ReplanResult& result) {
  result.reason = reason;
  has_goal_ = false;
  staged_ = false;
  fall_back(state, t, result);
  return result;
}

double RecedingHorizonPlanner::goal_problem(const Vector3& p, double yaw,
                                            const ContinuousState& state, double t,
                                            ProblemDefinition& problem, bool& scenario_route) {
  problem = with_structure(base_, options_.full_N,
                           options_.clearance_margin + options_.reference_clearance_margin);
  problem.vehicle.external_force = model_force();
  // Rates damped as in the windows: undamped, minimum effort lets the body rates swing by
  // several rad/s, and windows end on those rates.
  problem.weights.w_Omega = options_.rate_weight;
  // Made ahead for a tracking vehicle close to its plan: it flies that plan while this one
  // is solved, and this one starts from it, lead later (no jump where it takes over).
  const double lead = std::max(options_.full_lead, options_.latency);
  ContinuousState ahead;
  const bool made_ahead = plan_state(state, t, lead, ahead);
  if (made_ahead) {
    problem.boundary.R_initial = ahead.R;
    problem.boundary.p_initial = ahead.p;
    problem.boundary.Omega_initial = ahead.Omega;
    problem.boundary.velocity_initial = ahead.v;
  } else {
    boundary_from_state(state, options_.latency, problem.boundary);
    // From a moving measured state (not from rest): the windows' tilt bound.
    if (problem.tilt_max > 0.0 && state.v.norm() > 1.0) problem.tilt_max += options_.tilt_margin;
    if (problem.speed_max > 0.0 && state.v.norm() > 1.0)
      problem.speed_max *= 1.0 + options_.speed_margin;
  }
  // The scenario's route guess belongs to the scenario's goal; other goals start from the
  // guide's route, or from the straight line timed at a moderate speed.
  scenario_route = (p - base_.boundary.p_final).norm() <= 1.0 && base_.guess.waypoint_count > 0;
  if (!scenario_route) {
    problem.guess.waypoint_count = 0;
    problem.guess.acceleration = 0.0;
    problem.guess.duration = std::max(2.0, (p - problem.boundary.p_initial).norm() / 4.0);
  }
  problem.boundary.p_final = p;
  problem.boundary.yaw_final = yaw;
  problem.boundary.Omega_final.setZero();
  problem.boundary.velocity_final.setZero();
  admit_initial_position(problem);
  admit_initial_clearance(problem);
  const double start = t + (made_ahead ? lead : options_.latency);
  full_separation(start, t, problem);
  return start;
}

bool RecedingHorizonPlanner::solve_goal(const ProblemDefinition& problem, ReplanResult& result) {
  const auto solve_start = std::chrono::steady_clock::now();
  const double deadline =
      neighbours_.size() > 0 && options_.max_neighbours > 0
          ? std::min(options_.full_deadline, options_.full_deadline_with_neighbours)
          : options_.full_deadline;
  result.summary = full_solver_->solve(full_, deadline).final;
  if (result.summary.status != SolveStatus::converged) return false;
  // The continuous-time defect check: a plan that flies off its knots between them is
  // solved again at 2 N, in what is left of the deadline.
  result.defect = check_defects(problem.vehicle, full_, options_.defect);
  if (!options_.refine_full_plans || result.defect.status != Status::ok || result.defect.ok)
    return true;
  const double left =
      deadline -
      std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
  if (left <= 0.0) return true;
  const SolveSummary refined = full_solver_->refine(full_, left);
  result.summary.iterations += refined.iterations;
  result.summary.solve_ms += refined.solve_ms;
  result.refined = refined.status == SolveStatus::converged;
  if (result.refined) {
    const int iterations = result.summary.iterations;
    const double milliseconds = result.summary.solve_ms;
    result.summary = refined;
    result.summary.iterations = iterations;
    result.summary.solve_ms = milliseconds;
    result.defect = check_defects(problem.vehicle, full_, options_.defect);
  }
  return true;
}

ReplanResult RecedingHorizonPlanner::set_goal(const Vector3& p, double yaw,
                                              const ContinuousState& state, double t,
                                              double arrival) {
  if (!options_error_.empty()) {
    ReplanResult result;
    result.reason = options_error_.c_str();
    hover_plan(state, t, result);
    return result;
  }
  observe(state, t);
  // Nothing of the goal is kept until its plan is: a refused goal leaves no goal at all
  // (windows aim at none), and goal() the last accepted one.
  ReplanResult result;
  if (!p.allFinite() || !std::isfinite(yaw))
    return refuse_goal(state, t, "the goal's position or heading is not finite", result);
  ProblemDefinition problem;
  bool scenario_route = false;
  const double start = goal_problem(p, yaw, state, t, problem, scenario_route);
  if (!scenario_route && options_.use_guide) result.guide = plan_guide(problem, options_.guide);
  // The arrival counts from t; the plan starts later.
  const double duration = arrival > 0.0 ? arrival - (start - t - options_.latency) : 0.0;
  problem.duration = duration;
  const char* refusal = nullptr;
  Vector3 stage;
  const bool taken = goal_taken(problem.boundary.p_final, problem.separation);
  const bool staged = taken && options_.stage_taken_goals &&
                      stage_point(p, problem.boundary.p_initial, problem.separation, stage);
  if (staged) problem.boundary.p_final = stage;
  if (taken && !staged) {  // at once, not by a solve
    refusal = "the goal is where a neighbour with the right of way stays";
  } else if (arrival > 0.0 && !(duration / options_.full_N >= base_.h_min &&
                                duration / options_.full_N <= base_.h_max)) {
    refusal = "arrival time outside what the h range allows";
  } else if (full_solver_->update_problem(problem) != Status::ok) {
    refusal = "goal problem is invalid or has the wrong structure";
  } else if (!solve_goal(problem, result)) {
    refusal = "full plan to the goal failed";
  }
  if (refusal) return refuse_goal(state, t, refusal, result);
  has_goal_ = true;
  staged_ = staged;
  full_separation_ = problem.separation;
  goal_ = problem.boundary.p_final;
  goal_yaw_ = yaw;
  estimator_.reset_goal_correction();
  prepared_ = false;
  full_start_ = start;
  keep_previous();
  plan_.assign(full_);
  has_iterate_ = false;
  plan_force_ = problem.vehicle.external_force;
  plan_start_ = full_start_;
  has_plan_ = true;
  origin_ = PlanOrigin::full;
  result.source = PlanSource::new_plan;
  result.start_time = plan_start_;
  return result;
}

ReplanResult RecedingHorizonPlanner::replan(const ContinuousState& state, double t,
                                            Recovery recovery) {
  observe(state, t);
  if (!has_goal_) {
    ReplanResult result;
    result.reason = options_error_.empty() ? "no goal" : options_error_.c_str();
    hover_plan(state, t, result);
    return result;
  }
  const bool scratch = recovery == Recovery::from_full_plan || origin_ == PlanOrigin::hover;
  // A tracking vehicle close to its plan is replanned from the plan (the observation
  // above is of the measured state); its windows follow the full plan.
  // Made ahead by window_lead from the plan (the delay check); off it, at once.
  ContinuousState planned;
  following_ = !scratch && plan_state(state, t, options_.window_lead, planned);
  state_lead_ = following_ ? options_.window_lead : 0.0;
  const ContinuousState start = following_ ? planned : state;
  // Real-time steps continue a window solution. The first window after a full plan (another
  // resolution), recovery from scratch and a window made ahead (the cycles between such
  // windows are more than one step covers: plans missed the windows' ends) are solved to
  // convergence (bounded by the deadline).
  if (options_.window_mode == WindowMode::real_time && !scratch && origin_ == PlanOrigin::window &&
      recovery == Recovery::none && state_lead_ == 0.0) {
    return replan_real_time(start, t);
  }
  prepared_ = false;
  // Recovering, the SQP iterate of the failed steps is not trusted: the plan flown is.
  if (recovery == Recovery::converged) has_iterate_ = false;
  return replan_converged(start, t, scratch, recovery != Recovery::none);
}

bool RecedingHorizonPlanner::plan_state(const ContinuousState& state, double t, double ahead,
                                        ContinuousState& planned) const {
  if (!applied_tracking_ || !has_plan_ || origin_ == PlanOrigin::hover) return false;
  if (!(options_.plan_start_position_tolerance > 0.0)) return false;
  // A plan made ahead that starts when this replan's would (t + latency) counts as begun:
  // its state at t is its first knot's.
  const double along = std::max(t - plan_start_, 0.0);
  if (!(t - plan_start_ >= -options_.latency - 1e-6 && along + ahead <= plan_.duration()))
    return false;
  HelicopterParameters vehicle = base_.vehicle;
  vehicle.external_force = plan_force_;
  const ContinuousState now = state_at(vehicle, plan_, along);
  const bool close = (now.p - state.p).norm() <= options_.plan_start_position_tolerance &&
                     (now.v - state.v).norm() <= options_.plan_start_velocity_tolerance;
  if (!close) return false;
  planned = ahead > 0.0 ? state_at(vehicle, plan_, along + ahead) : now;
  return planned.R.allFinite() && planned.p.allFinite() && planned.v.allFinite() &&
         planned.Omega.allFinite();
}

bool RecedingHorizonPlanner::plan_pending(double t) const {
  // Within a microsecond of t + latency it begins with the plan this replan would make.
  return has_plan_ && plan_start_ > t + options_.latency + 1e-6;
}

ReplanResult RecedingHorizonPlanner::replan_converged(const ContinuousState& state, double t,
                                                      bool scratch, bool recovering) {
  ReplanResult result;
  const double start = t + options_.latency + state_lead_;
  Status status = Status::ok;
  const double mu = build_window(start, scratch, &state, t, status, following_ && !recovering);
  if (status != Status::ok) {
    result.reason = "window problem has the wrong structure";
    hover_plan(state, t, result);
    return result;
  }
  const bool long_deadline = scratch || recovering || origin_ == PlanOrigin::full;
  result.summary = window_solver_->solve(
      candidate_, WarmStart{mu, long_deadline ? options_.first_window_deadline : -1.0});
  // A window stopped by its deadline or cap on a feasible iterate is flown (dynamically
  // exact, not optimal) rather than a shifted plan the vehicle has already left.
  if (usable(result.summary, AcceptancePolicy::feasible_when_late)) {
    if (result.summary.status != SolveStatus::converged &&
        result.summary.status != SolveStatus::acceptable) {
      result.reason = "feasible, not optimal (deadline or iteration cap)";
    }
    adopt_candidate(start, result);
    return result;
  }
  result.reason = to_string(result.summary.status);
  fall_back(state, t, result);
  return result;
}

SolveSummary RecedingHorizonPlanner::prepare(double t_next) {
  prepared_ = false;
  preparation_failure_ = "no real-time window to prepare";
  if (options_.window_mode != WindowMode::real_time || !has_goal_ ||
      origin_ != PlanOrigin::window) {
    return SolveSummary{};
  }
  const double start = t_next + options_.latency + (following_ ? options_.window_lead : 0.0);
  Status status = Status::ok;
  build_window(start, false, nullptr, t_next, status, following_);
  prepared_following_ = following_;
  preparation_failure_ = "the window could not be built";
  if (status != Status::ok) return SolveSummary{};
  const SolveSummary summary = window_solver_->prepare(candidate_, options_.real_time_mu);
  prepared_ = summary.status == SolveStatus::real_time_step;
  preparation_failure_ = summary.evaluation_status != Status::ok
                             ? to_string(summary.evaluation_status)
                             : to_string(summary.status);
  prepared_start_ = start;
  return summary;
}

ReplanResult RecedingHorizonPlanner::replan_real_time(const ContinuousState& state, double t) {
  ReplanResult result;
  const double wanted = t + options_.latency + state_lead_;
  result.prepared = prepared_ && prepared_start_ >= t &&
                    std::abs(prepared_start_ - wanted) <= options_.prepared_time_tolerance &&
                    prepared_following_ == following_;
  if (!result.prepared) prepare(t);  // late or unprepared: the preparation joins this replan
  if (!prepared_) {
    result.reason = preparation_failure_;  // why the preparation failed
    fall_back(state, t, result);
    return result;
  }
  const double start = prepared_start_;
  prepared_ = false;
  BoundaryConditions measured;
  boundary_from_state(state, start - t - state_lead_, measured);
  // The window starts at the measured state: the plan flown is the step's controls
  // re-integrated from it, and the reference leads in from it (the NLP reads reference_ in
  // place).
  window_problem_.boundary.R_initial = measured.R_initial;
  window_problem_.boundary.p_initial = measured.p_initial;
  window_problem_.boundary.Omega_initial = measured.Omega_initial;
  window_problem_.boundary.velocity_initial = measured.velocity_initial;
  lead_reference(window_problem_);
  result.summary = window_solver_->feedback(measured, candidate_);
  if (!usable(result.summary, AcceptancePolicy::real_time)) {
    result.reason = to_string(result.summary.status);
    fall_back(state, t, result);
    return result;
  }
  next_iterate_.assign(candidate_);
  // The held initial controls exactly (a QP cut by its iteration cap holds its linear rows
  // only in part): plans stay continuous in the controls.
  candidate_.knots[0].u = window_problem_.boundary.u_initial;
  candidate_.knots[0].alpha = window_problem_.boundary.alpha_initial;
  SimulationReport report;
  const Status integrated = reintegrate(window_problem_, candidate_, &report);
  result.dynamics_residual = report.max_newton_residual;
  result.terminal_miss =
      (candidate_.knots[candidate_.N].p - window_problem_.boundary.p_final).norm();
  if (integrated != Status::ok || !(result.terminal_miss <= options_.terminal_tolerance)) {
    result.reason = integrated != Status::ok ? "re-integration failed"
                                             : "re-integrated plan misses the window's end";
    fall_back(state, t, result);
    return result;
  }
  adopt_candidate(start, result, &next_iterate_);
  return result;
}

void RecedingHorizonPlanner::adopt_candidate(double start, ReplanResult& result,
                                             const Trajectory* iterate) {
  keep_previous();
  plan_.assign(candidate_);
  has_iterate_ = iterate != nullptr;
  if (iterate) iterate_.assign(*iterate);
  plan_force_ = window_problem_.vehicle.external_force;
  plan_start_ = start;
  origin_ = PlanOrigin::window;
  window_good_.copy_from(window_solver_->multipliers());  // same sizes: no allocation
  result.source = PlanSource::new_plan;
  result.start_time = plan_start_;
}

void RecedingHorizonPlanner::fall_back(const ContinuousState& state, double t,
                                       ReplanResult& result) {
  const double start = t + options_.latency;
  if (has_plan_ && start - plan_start_ < plan_.duration()) {
    result.source = PlanSource::previous_shifted;  // keep flying the last plan in time
    result.start_time = plan_start_;
    return;
  }
  hover_plan(state, t, result);
}

void RecedingHorizonPlanner::keep_previous() {
  if (has_plan_)
    previous_.keep(plan_, plan_force_, plan_start_, origin_);
  else
    previous_.forget();
}

ReplanResult RecedingHorizonPlanner::reject_new_plan(const ContinuousState& state, double t,
                                                     const char* reason) {
  ReplanResult result;
  result.reason = reason;
  prepared_ = false;
  const double start = t + options_.latency;
  if (previous_.covers(start)) {
    plan_.assign(previous_.plan());
    has_iterate_ = false;
    plan_force_ = previous_.force();
    plan_start_ = previous_.start();
    origin_ = previous_.origin();
    previous_.forget();
    result.source = PlanSource::previous_shifted;
    result.start_time = plan_start_;
    return result;
  }
  hover_plan(state, t, result);
  return result;
}

ReplanResult RecedingHorizonPlanner::stop(const ContinuousState& state, double t,
                                          const char* reason) {
  ReplanResult result;
  result.reason = reason;
  keep_previous();
  hover_plan(state, t, result);
  return result;
}

namespace {

// A stop takes at least this long (s): a slow vehicle brakes gently, at a small tilt, not
// with a short pulse at the full deceleration's (which the attitude cannot follow: in a
// real-time fleet such pulses kicked hovering vehicles off their plans).
constexpr double kShortestStop = 1.0;

// The deceleration of a stop from speed: stop_deceleration, kept to the tighter tilt bound
// (at 80 % of it, room for the tracking controller), and to speed / kShortestStop.
double braking_deceleration(const ProblemDefinition& problem, double wanted, double speed) {
  wanted = std::min(wanted, speed / kShortestStop);
  double tilt = 0.0;
  for (const double bound : {problem.tilt_max, problem.envelope.tilt_max})
    if (bound > 0.0) tilt = tilt > 0.0 ? std::min(tilt, bound) : bound;
  return tilt > 0.0 ? std::min(wanted, problem.vehicle.g * std::tan(0.8 * std::min(tilt, 1.5)))
                    : wanted;
}

// The deceleration that stops a vertical speed v_z: a climb as braking_deceleration's (over
// at least kShortestStop), a sink within kShortestSink (what a slow stop sinks is what
// meets the terrain below), both kept to what the collective allows.
constexpr double kShortestSink = 0.25;

double sink_deceleration(const ProblemDefinition& problem, double wanted, double v_z) {
  if (!(std::abs(v_z) > 1e-3)) return 0.0;
  const HelicopterParameters& vehicle = problem.vehicle;
  const double m = vehicle.m, g = vehicle.g;
  if (v_z > 0.0)
    return std::min({wanted, v_z / kShortestStop, std::max(g - vehicle.bounds.u_c_min / m, 0.1)});
  return std::min(
      {wanted, -v_z / kShortestSink, std::max(0.8 * (vehicle.bounds.u_c_max / m - g), 0.1)});
}

}  // namespace

void RecedingHorizonPlanner::hover_plan(const ContinuousState& state, double t,
                                        ReplanResult& result) {
  // A stop: braking the horizontal velocity along itself and the vertical one apart, body z
  // tilted against the deceleration at the thrust that gives it, then hovering level at
  // the heading where the vehicle comes to rest (a level hover at the current point, flown
  // from speed, was overshot by metres into what the stop was for; the state's own tilt,
  // held, was flown into the ground). A sink is stopped sooner than the rest: braked
  // along the velocity over a second, a stop sank a vehicle into the ridge below it. At rest,
  // within 1 m of a previous hover's point, that point (a run of fallbacks must not ratchet the
  // vehicle away); a stop still braking goes on as it is.
  const double start = t + options_.latency;
  const Vector3 v = state.v.allFinite() ? state.v : Vector3::Zero();
  const double speed = v.norm();
  if (origin_ == PlanOrigin::hover && has_plan_ && start - plan_start_ < plan_.duration() &&
      (state.p - sample(plan_, start - plan_start_).p).norm() < 1.0 &&
      (plan_.knots[0].p - plan_.knots[plan_.N].p).norm() > 0.0) {
    result.source = PlanSource::hover;
    result.start_time = plan_start_;
    prepared_ = false;
    has_iterate_ = false;
    return;
  }
  const bool keep = origin_ == PlanOrigin::hover && has_plan_ && speed < 1.0 &&
                    (state.p - plan_.knots[plan_.N].p).norm() < 1.0;
  const Matrix3 level = keep ? plan_.knots[plan_.N].R
                             : Matrix3(Eigen::AngleAxisd(so3::heading(state.R), Vector3::UnitZ()));
  const Vector3 v_h(v.x(), v.y(), 0.0);
  const double speed_h = keep ? 0.0 : v_h.norm(), v_z = keep ? 0.0 : v.z();
  const Vector3 d = speed_h > 1e-3 ? Vector3(v_h / speed_h) : Vector3::Zero();
  const double m = base_.vehicle.m, g = base_.vehicle.g;
  const double a_h =
      d.isZero() ? 0.0 : braking_deceleration(base_, options_.stop_deceleration, speed_h);
  const double a_z = sink_deceleration(base_, options_.stop_deceleration, v_z);
  const double b_z = v_z > 0.0 ? a_z : -a_z;  // the vertical deceleration, against v_z
  const double t_h = a_h > 0.0 ? speed_h / a_h : 0.0, t_z = a_z > 0.0 ? v_z / b_z : 0.0;
  // After e s of braking, each part until it is at rest: where the vehicle is, how fast.
  auto braked = [&](double e, Vector3& velocity) {
    const double e_h = std::min(e, t_h), e_z = std::min(e, t_z);
    velocity = (speed_h - a_h * e_h) * d + (v_z - b_z * e_z) * Vector3::UnitZ();
    return Vector3(state.p + (speed_h - 0.5 * a_h * e_h) * e_h * d +
                   (v_z - 0.5 * b_z * e_z) * e_z * Vector3::UnitZ());
  };
  Vector3 velocity;
  const Vector3 p_rest = keep ? plan_.knots[plan_.N].p : braked(std::max(t_h, t_z), velocity);
  const int N = options_.horizon_N;
  plan_.N = N;
  plan_.h = options_.window / N;
  for (int k = 0; k <= N; ++k) {
    const double e = (start - t) + k * plan_.h;  // since the state's time
    // Per unit mass: the deceleration while each part brakes, and the thrust that gives it.
    const Vector3 a = (e < t_h ? a_h : 0.0) * d + (e < t_z ? b_z : 0.0) * Vector3::UnitZ();
    const Vector3 thrust = g * Vector3::UnitZ() - a;
    Knot& knot = plan_.knots[k];
    knot.R = a.isZero()
                 ? level
                 : Matrix3(Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), thrust) * level);
    knot.p = keep ? p_rest : braked(e, velocity);
    knot.u = Vector2(m * thrust.norm(), 0.0);
    knot.alpha.setZero();
    if (plan_.knot_velocities()) plan_.v[k] = keep ? Vector3::Zero() : velocity;
  }
  // The body rates: at the knots (collocation: at rest in attitude but for the one step from
  // braking to level), or of each segment by (10).
  for (int k = 0; k <= N && plan_.knot_velocities(); ++k)
    plan_.Omega[k].setZero();
  for (int k = 0; k < N && !plan_.knot_velocities(); ++k) {
    const Matrix3 Q = plan_.knots[k].R.transpose() * plan_.knots[k + 1].R;
    plan_.Omega[k] = plan_.transcription == Transcription::exponential_dmoc
                         ? Vector3(so3::log(Q) / plan_.h)
                         : Vector3(so3::cay_inverse(Q) / plan_.h);
  }
  plan_start_ = start;
  plan_force_ = model_force();
  has_plan_ = true;
  origin_ = PlanOrigin::hover;
  prepared_ = false;
  has_iterate_ = false;
  result.source = PlanSource::hover;
  result.start_time = plan_start_;
}

}  // namespace dmoc::planner
