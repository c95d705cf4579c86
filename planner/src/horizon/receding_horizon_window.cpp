// The receding-horizon planner's windows (receding_horizon.hpp): the terminal condition
// on the full plan, the initial guess and the warm start a window is built from.
#include <algorithm>
#include <cmath>

#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/refine/multiplier_resampling.hpp"
#include "receding_horizon_detail.hpp"

namespace dmoc::planner {

using namespace detail;

void RecedingHorizonPlanner::window_terminal(double start, ProblemDefinition& problem) const {
  // A window ends on the full plan or, once the full plan ends inside it, at rest at the
  // goal: the vehicle arrives and holds there.
  const double along = start - full_start_;  // time along the full plan
  const double window = options_.window;
  if (full_.duration() - along <= window) {
    problem.boundary.p_final = goal_ + estimator_.goal_correction();
    problem.boundary.yaw_final = goal_yaw_;
    problem.boundary.Omega_final.setZero();
    problem.boundary.velocity_final.setZero();
  } else {
    // End on the full plan: its position, heading and velocities there.
    const ContinuousState target = state_at(problem.vehicle, full_, along + window);
    problem.boundary.p_final = target.p;
    problem.boundary.yaw_final = so3::heading(target.R);
    problem.boundary.Omega_final = target.Omega;
    problem.boundary.velocity_final = target.v;
  }
}

void RecedingHorizonPlanner::window_reference(double start, ProblemDefinition& problem,
                                              bool track) {
  // The full plan at the window's knots; past its end, the window's terminal pose.
  const int N = problem.N;
  const double h = problem.duration / N;
  for (int j = 0; j <= N; ++j) {
    const double along = start + j * h - full_start_;
    if (along < full_.duration()) {
      const Knot knot = sample(full_, along);
      reference_plan_[j] = knot.p;
      reference_plan_yaw_[j] = so3::heading(knot.R);
    } else {
      reference_plan_[j] = problem.boundary.p_final;
      reference_plan_yaw_[j] = problem.boundary.yaw_final;
    }
  }
  deconflict_reference(start, problem);
  lead_reference(problem);
  // Recovering (from the full plan or after failed steps), windows only meet the full plan
  // at their end: the way back is theirs to choose.
  problem.reference = {reference_.data(), reference_yaw_.data(),
                       track ? options_.track_weight : 0.0,
                       track ? options_.track_heading_weight : 0.0};
}

void RecedingHorizonPlanner::window_separation(double start, double t,
                                               ProblemDefinition& problem) const {
  problem.separation = separation_head(start, t, 0.0);
  problem.separation.scale = options_.separation_scale;
  // The passing rule: relative motion from this vehicle's intent (its full plan, at rest
  // without a goal) and each neighbour's plan, now.
  Vector3 own_velocity = Vector3::Zero();
  if (has_goal_) {
    const double tau = std::clamp(t - full_start_, 0.0, full_.duration());
    const double step = 0.05;
    own_velocity = (sample(full_, tau + step).p - sample(full_, tau - step).p) / (2.0 * step);
  }
  const int held = std::min(neighbours_.size(), options_.max_neighbours);
  const Vector3 downwash(1.0, 1.0, 1.0 / options_.separation_vertical_scale);
  const double h = problem.duration / options_.horizon_N;
  for (int j = 0; j < held; ++j) {
    Vector3 w = own_velocity - neighbours_[j].velocity(t);
    problem.separation.sweep[j] = 0.5 * h * downwash.cwiseProduct(w).norm();
    w.z() = 0.0;
    const double speed = w.norm();
    const double scale = speed > 1e-9 ? options_.passing_offset *
                                            std::min(1.0, speed / options_.passing_speed) / speed
                                      : 0.0;
    problem.separation.offset[j] = scale * Vector3::UnitZ().cross(w);
  }
}

Separation RecedingHorizonPlanner::separation_head(double start, double t, double margin) const {
  // The neighbours' plans from `start`, aged at t; d_v between hulls asked as d_v + this
  // hull's radius + a margin from its origin to their bounding spheres (+ `margin`).
  return {options_.max_neighbours,
          &neighbours_,
          start,
          options_.separation_distance + hull_radius(base_.vehicle.body) +
              options_.separation_margin + margin,
          options_.separation_vertical_scale,
          t,
          options_.neighbour_allowance};
}

int RecedingHorizonPlanner::goal_taker(const Vector3& goal, const Separation& separation) const {
  // No plan can end where a neighbour planned around stays (it holds, or its plan ends at
  // rest there) until that neighbour moves.
  const int held = std::min(neighbours_.size(), separation.capacity);
  for (int j = 0; j < held; ++j) {
    const NeighbourPlan& q = neighbours_[j];
    if (separation.ignored[j] || q.n == 0 || !q.stays_at_end(separation.allowance)) continue;
    if (separation.within_reach(j, goal, std::max(q.end(), separation.start_time))) return j;
  }
  return -1;
}

bool RecedingHorizonPlanner::goal_taken(const Vector3& goal, const Separation& separation) const {
  return goal_taker(goal, separation) >= 0;
}

bool RecedingHorizonPlanner::stage_point(const Vector3& goal, const Vector3& from,
                                         const Separation& separation, Vector3& stage) const {
  // Only a holder is waited for: a vehicle at rest at its plan's end (about to leave, as
  // at a circle swap's start) is tried again instead; waited for, all eight of a real-time
  // circle flew for the far side at once, and one run came within 0.11 m.
  const int j = goal_taker(goal, separation);
  if (j < 0 || neighbours_[j].state != NeighbourState::holding) return false;
  const double t_end = std::max(neighbours_[j].end(), separation.start_time);
  // Where the neighbour is planned around (its end, passing offset included), and the level
  // way from it back towards the vehicle.
  const Vector3 centre =
      goal - separation.apart(j, goal, t_end).cwiseQuotient(separation.downwash());
  Vector3 back = from - centre;
  back.z() = 0.0;
  back = back.norm() > 1e-6 ? Vector3(back.normalized()) : Vector3::UnitX();
  for (double extra = 1.0; extra <= 4.0; extra += 1.0) {
    stage =
        Vector3(centre.x(), centre.y(), goal.z()) + (separation.required(j, t_end) + extra) * back;
    if (!goal_taken(stage, separation)) return true;
  }
  return false;
}

bool RecedingHorizonPlanner::has_right_of_way(const NeighbourPlan& neighbour, bool holding) const {
  return (neighbour.state == NeighbourState::holding && !holding) ||
         neighbour.vehicle_id < options_.vehicle_id;
}

void RecedingHorizonPlanner::ignore_without_right_of_way(Separation& separation,
                                                         bool holding) const {
  const int held = std::min(neighbours_.size(), separation.capacity);
  for (int j = 0; j < held; ++j)
    separation.ignored[j] = options_.vehicle_id == 0 || !has_right_of_way(neighbours_[j], holding);
}

void RecedingHorizonPlanner::full_separation(double start, double t,
                                             ProblemDefinition& problem) const {
  // The priority rule: rows against the neighbours with the right of way (a lower id),
  // d_v plus what windows may stray from the plan; none against a neighbour already
  // within reach at the start (no plan from there keeps the rows: windows part them).
  // What the pair closes between knots is the iterate's own segments' (segment_sweep): a
  // constant guess from both speeds made a neighbour flying alongside, or waiting at the
  // goal, unreachable.
  problem.separation = separation_head(start, t, options_.full_separation_margin);
  problem.separation.segment_sweep = true;
  ignore_without_right_of_way(problem.separation, holding_);
  Separation& separation = problem.separation;
  const int held = std::min(neighbours_.size(), options_.max_neighbours);
  for (int j = 0; j < held; ++j)
    separation.ignored[j] =
        separation.ignored[j] || separation.within_reach(j, problem.boundary.p_initial, start);
}

void RecedingHorizonPlanner::deconflict_reference(double start, ProblemDefinition& problem) {
  // The full plan where it runs through a neighbour (offset by the passing rule) moved
  // radially out of it to the rows' distance and a cushion, in the downwash metric, and
  // the window's end with it: tracking then leads the way the rows push, and the window's
  // end is never inside a neighbour (an end on the full plan there would be infeasible).
  const Separation& separation = problem.separation;
  const int held = std::min(neighbours_.size(), separation.capacity);
  if (held == 0) return;
  const int N = problem.N;
  const double h = problem.duration / N;
  const Vector3 s = separation.downwash();
  for (int j = 1; j <= N; ++j) {
    const double t_j = start + j * h;
    for (int i = 0; i < held; ++i) {
      const double need = separation.required(i, t_j) + options_.separation_cushion;
      Vector3 a = separation.apart(i, reference_plan_[j], t_j);
      if (a.norm() >= need) continue;
      const Vector3 center = neighbours_[i].position(t_j) + separation.offset[i];
      // Straight at it: away from the offset (to the right of the relative motion).
      if (a.norm() < 1e-6) a = -s.cwiseProduct(separation.offset[i]);
      if (a.norm() < 1e-6) a = Vector3::UnitY();
      reference_plan_[j] = center + (need / a.norm()) * a.cwiseQuotient(s);
    }
  }
  problem.boundary.p_final = reference_plan_[N];
}

void RecedingHorizonPlanner::lead_reference(const ProblemDefinition& problem) {
  // The sampled full plan offset to start where the window starts, the offset fading out
  // (to none at the window's end) with time constant
  // tau = max(track_return_time, sqrt(|offset| / track_return_acceleration)): a vehicle off
  // the plan is led back to it, the farther the gentler, not pulled at once.
  const int N = problem.N;
  const double h = problem.duration / N;
  const Vector3 offset = problem.boundary.p_initial - reference_plan_[0];
  const double turn =
      std::remainder(so3::heading(problem.boundary.R_initial) - reference_plan_yaw_[0], 2 * M_PI);
  double tau = options_.track_return_time;
  if (offset.allFinite())
    tau = std::max(tau, std::sqrt(offset.norm() / options_.track_return_acceleration));
  for (int j = 0; j <= N; ++j) {
    const double fade =
        tau > 0.0 ? std::exp(-j * h / tau) * (1.0 - static_cast<double>(j) / N) : 0.0;
    reference_[j] = reference_plan_[j] + fade * offset;
    reference_yaw_[j] = reference_plan_yaw_[j] + fade * turn;
  }
}

const Trajectory& RecedingHorizonPlanner::warm_reference(bool scratch) const {
  // The real-time iterate is the SQP's own sequence (what contracts); plan_ is its exact
  // re-integration, flown. They start together at plan_start_.
  if (scratch) return full_;
  return has_iterate_ ? iterate_ : plan_;
}

void RecedingHorizonPlanner::window_guess(double start, bool scratch, const Vector3& p_initial) {
  // The current plan resampled over the new window. From scratch (or after a hover), the
  // full plan is the reference instead, offset so that it starts at p_initial, the offset
  // fading out over the window.
  const Trajectory& reference = warm_reference(scratch);
  const double reference_start = scratch ? full_start_ : plan_start_;
  const double shift = std::max(start - reference_start, 0.0);
  const int N = options_.horizon_N;
  candidate_.N = N;
  candidate_.h = window_problem_.duration / N;
  // Past the end of the reference, the guess continues along the full plan, re-anchored
  // at that end (a window's end matches the full plan only in p and yaw):
  // g = g_end * (full(tau_end)^-1 full(tau)), so the last segments keep the full plan's
  // body velocities.
  const double end = reference.duration();
  const Knot reference_end = sample(reference, end);
  const Knot full_end = sample(full_, reference_start + end - full_start_);
  const Vector3 offset = p_initial - sample(reference, shift).p;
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
  // The knots past the reference's end are simulated with the discrete equations, its
  // last controls held, so the appended stages hold (16), (17) instead of putting an
  // impulse jump at the junction that only the last knot's controls could absorb.
  const int first_beyond = static_cast<int>(std::floor((end - shift) / candidate_.h)) + 1;
  StepResult step;
  for (int j = std::max(first_beyond, 2); j <= N; ++j) {
    Knot& knot = candidate_.knots[j];
    knot.u = reference_end.u;
    knot.alpha = reference_end.alpha;
    if (forward_step<Cayley>(window_problem_.vehicle, candidate_.knots[j - 2],
                             candidate_.knots[j - 1], knot.u, knot.alpha, candidate_.Omega[j - 2],
                             candidate_.h, NewtonOptions{}, step) != Status::ok) {
      break;  // keep the re-anchored guess
    }
    candidate_.Omega[j - 1] = step.Omega;
    knot.R = step.R_next;
    knot.p = step.p_next;
  }
}

double RecedingHorizonPlanner::build_window(double start, bool scratch,
                                            const ContinuousState* state, double t, Status& status,
                                            bool track) {
  ProblemDefinition& problem = window_problem_;
  problem = window_structure(base_, options_);
  problem.vehicle.external_force = model_force();
  window_terminal(start, problem);
  // Continuity: the plan starts with the controls the vehicle applies at its start.
  const Knot applied = sample(plan_, start - plan_start_);
  problem.boundary.u_initial = applied.u;
  problem.boundary.alpha_initial = applied.alpha;
  if (state) {
    boundary_from_state(*state, start - t - state_lead_, problem.boundary);  // the latency
  } else {
    // Predicted by the plan being flown (the feedback replaces it with the measurement).
    HelicopterParameters vehicle = problem.vehicle;
    vehicle.external_force = plan_force_;  // the model the flown plan was made with
    const ContinuousState predicted = state_at(vehicle, plan_, std::max(start - plan_start_, 0.0));
    problem.boundary.R_initial = applied.R;
    problem.boundary.p_initial = applied.p;
    problem.boundary.Omega_initial = predicted.Omega;
    problem.boundary.velocity_initial = predicted.v;
  }
  admit_initial_position(problem);
  admit_initial_clearance(problem);
  window_separation(start, t, problem);
  window_reference(start, problem, track);
  status = window_solver_->update_problem(problem);
  if (status != Status::ok) return 0.0;
  window_guess(start, scratch, problem.boundary.p_initial);
  Knot& first = candidate_.knots[0];
  first.R = problem.boundary.R_initial;
  first.p = problem.boundary.p_initial;
  first.u = problem.boundary.u_initial;
  first.alpha = problem.boundary.alpha_initial;
  // Multipliers of whichever solve produced the reference.
  const Trajectory& reference = warm_reference(scratch);
  const double shift = std::max(start - (scratch ? full_start_ : plan_start_), 0.0);
  const PlanOrigin reference_origin = scratch ? PlanOrigin::full : origin_;
  if (reference_origin == PlanOrigin::window) {
    resample_multipliers(window_solver_->nlp(), window_good_, reference, shift, problem.duration,
                         window_solver_->nlp(), window_solver_->multipliers());
  } else {
    const InteriorPointSolver& full = full_solver_->plan_solver();
    resample_multipliers(full.nlp(), full.multipliers(), reference, shift, problem.duration,
                         window_solver_->nlp(), window_solver_->multipliers());
  }
  // From the full plan (another resolution: close to, not on, the window's solution) the
  // barrier starts higher, as a refined level of coarse-to-fine does.
  return reference_origin == PlanOrigin::full ? options_.refine_mu : options_.window_mu;
}

}  // namespace dmoc::planner
