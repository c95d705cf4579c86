#include "dmoc/daemon/planner_service.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>

#include "dmoc/core/option_check.hpp"
#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/planner/verify/defect_check.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/planner/verify/separation_check.hpp"

namespace dmoc::daemon {

using namespace dmoc::planner;

std::string ServiceOptions::validate() const {
  constexpr double inf = OptionCheck::infinity;
  return OptionCheck("ServiceOptions")
      .nested("horizon", horizon.validate())
      .range("traffic_horizon", traffic_horizon, 0.0, 60.0)
      .range("stop_within", stop_within, 0.0, 60.0)
      .range("yield_interval", yield_interval, 0.0, 60.0)
      .range("rate", rate, 0.1, 1000.0)
      .above("far_from_plan", far_from_plan, 0.0, inf)
      .range("check_substeps", check_substeps, 1, 100)
      .range("full_lead_factor", full_lead_factor, 0.0, 100.0)
      .range("full_lead_min", full_lead_min, 0.0, 60.0)
      .range("full_lead_max", full_lead_max, full_lead_min, 60.0)
      .range("failures_before_converged", failures_before_converged, 1, 1e6)
      .range("failures_before_scratch", failures_before_scratch, failures_before_converged, 1e6)
      .range("failures_before_full_plan", failures_before_full_plan, failures_before_scratch, 1e6)
      .range("goal_attempts", goal_attempts, 1, 1000)
      .range("goal_retry_interval", goal_retry_interval, 0.0, 3600.0)
      .range("goal_retry_soonest", goal_retry_soonest, 0.0, 3600.0)
      .range("goal_patience", goal_patience, 0.0, 3600.0)
      .above("max_state_jump", max_state_jump, 0.0)
      .range("clock_reset_states", clock_reset_states, 1, 1000)
      .above("max_state_age", max_state_age, 0.0, inf)
      .above("max_goal_offset", max_goal_offset, 0.0, inf)
      .range("max_traffic_ahead", max_traffic_ahead, 0.0, 3600.0)
      .range("commit_delay", commit_delay, -1.0, 10.0)
      .range("commit_margin", commit_margin, 0.0, 10.0)
      .range("commit_delay_max", commit_delay_max, 0.0, 10.0)
      .range("clock_resolution", clock_resolution, 0.0, 10.0)
      .range("envelope.position_margin", envelope.position_margin, 0.0)
      .above("envelope.position_limit", envelope.position_limit, 0.0)
      .above("envelope.max_speed", envelope.max_speed, 0.0)
      .above("envelope.max_rate", envelope.max_rate, 0.0)
      .range("envelope.control_margin", envelope.control_margin, 0.0, 10.0)
      .range("vehicle_id", vehicle_id, 0, 9999)
      .message();
}

namespace {
// The planner's options, with this vehicle's id for the priority rule.
ServiceOptions with_identity(ServiceOptions options) {
  options.horizon.vehicle_id = options.vehicle_id;
  return options;
}
}  // namespace

PlannerService::PlannerService(const ServiceOptions& options, config::Scenario& scenario,
                               ServiceOutput output)
    : options_(with_identity(options)),
      options_error_(options.validate()),
      scenario_(scenario),
      output_(std::move(output)),
      planner_(std::make_unique<RecedingHorizonPlanner>(scenario.problem, options_.horizon)) {
  messages::reserve(plan_);
  messages::reserve(traffic_in_);
  messages::reserve(traffic_out_);
}

void PlannerService::log(int level, const char* format, ...) const {
  if (!output_.log) return;
  char text[256];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  output_.log(level, text);
}

void PlannerService::log_guide(const planner::GuideResult& guide) const {
  using planner::GuideStatus;
  if (guide.status == GuideStatus::routed) {
    log(2, "goal %lld: the guide's route, %d waypoints over %.0f m (%d samples, %.1f ms)",
        static_cast<long long>(goal_id_), guide.waypoints, guide.length, guide.samples,
        guide.milliseconds);
  } else if (guide.status != GuideStatus::direct && guide.status != GuideStatus::not_run) {
    log(1,
        "goal %lld: the guide found no route (%s after %d samples, %.1f ms): from the straight "
        "line",
        static_cast<long long>(goal_id_), planner::to_string(guide.status), guide.samples,
        guide.milliseconds);
  }
}

bool PlannerService::cycle_on_state_time() {
  if (!has_state_) return false;
  const auto period = static_cast<std::int64_t>(std::llround(1e6 / options_.rate));
  if (next_cycle_ == 0) next_cycle_ = state_utime_;
  if (state_utime_ < next_cycle_) return false;
  cycle(state_utime_);
  while (next_cycle_ <= state_utime_)
    next_cycle_ += period;
  return true;
}

namespace {

// The farthest any body sphere reaches from the centre of mass, in any attitude (m).
double body_reach(const BodyGeometry& body) {
  double reach = 0.0;
  for (int j = 0; j < body.sphere_count; ++j)
    reach = std::max(reach, body.spheres[j].center.norm() + body.spheres[j].radius);
  return reach;
}

}  // namespace

Vector3 PlannerService::clear_of_terrain(const Vector3& p) const {
  // A vehicle inside d_s holds where every body sphere, in any attitude, clears d_s by
  // 0.1 m: moved out along the distance field's gradient (a few steps, as the field is not
  // exactly a distance far from the surface).
  const SignedDistanceField* field = scenario_.problem.terrain.field;
  if (!field || !p.allFinite()) return p;
  const double reach = body_reach(scenario_.problem.vehicle.body);
  const double wanted = scenario_.problem.terrain.safety_distance + reach + 0.1;
  Vector3 q = p;
  for (int step = 0; step < 4; ++step) {
    Vector3 gradient;
    const double d = field->distance(q, &gradient);
    if (!(d < wanted) || !(gradient.norm() > 0.5)) break;
    q += (wanted - d) * gradient.normalized();
  }
  return q.allFinite() ? q : p;
}

Vector3 PlannerService::stopping_point(const Vector3& p, const Vector3& v) const {
  // A hold begun in flight (e.g. a planner restarted while the vehicle moves) is where the
  // vehicle stops braking at the stop's deceleration (a hold where the vehicle is would ask
  // for a violent reversal): over v^2 / 2a of path ahead, sliding along the terrain where it
  // comes closer than the vehicle is (or than d_s and a reach, clear in any attitude): a
  // canyon's bend is followed, not cut short, so that the stop needs no more than that.
  const double speed = v.norm();
  const double a = options_.horizon.stop_deceleration;
  if (!(speed > 0.5) || !(a > 0.0) || !p.allFinite()) return p;
  const double distance = speed * speed / (2.0 * a);
  const SignedDistanceField* field = scenario_.problem.terrain.field;
  if (!field) return p + (distance / speed) * v;
  const double reach = body_reach(scenario_.problem.vehicle.body);
  const double wanted = std::min(scenario_.problem.terrain.safety_distance + reach,
                                 field->distance(p, nullptr) - 0.05);
  constexpr double step = 0.5;  // m
  Vector3 q = p, direction = v / speed;
  for (double s = step; s <= distance + 1e-9; s += step) {
    Vector3 next = q + step * direction;
    Vector3 gradient;
    const double d = field->distance(next, &gradient);
    if (!(d >= wanted)) {
      // Slide: back out along the gradient; a wall head-on (no sideways way) ends it.
      if (!(gradient.norm() > 0.5)) break;
      next += (wanted - d) * gradient.normalized();
      if (!(field->distance(next, nullptr) >= wanted - 0.05)) break;
    }
    const Vector3 moved = next - q;
    if (!(moved.norm() > 0.25 * step) || !(moved.dot(direction) > 0.5 * step)) break;
    direction = moved.normalized();
    q = next;
  }
  return q.allFinite() ? q : p;
}

const char* to_string(ServiceMode mode) {
  switch (mode) {
    case ServiceMode::idle:
      return "idle";
    case ServiceMode::planning:
      return "planning";
    case ServiceMode::flying:
      return "flying";
  }
  return "unknown";
}

planner::Recovery window_recovery(int failures, bool far, const ServiceOptions& options) {
  if (far || failures >= options.failures_before_scratch) return Recovery::from_full_plan;
  if (failures >= options.failures_before_converged) return Recovery::converged;
  return Recovery::none;
}

void PlannerService::cycle(std::int64_t t_us) {
  planner_status_t& status = status_;
  status = planner_status_t{};
  status.utime = t_us;
  status.allocations = -1;
  if (!fresh_state(t_us, status)) return;
  // Timed from the measurement: the plan starts at its time plus the latency.
  const double t = 1e-6 * static_cast<double>(state_utime_);
  const auto start = std::chrono::steady_clock::now();
  const bool far =
      mode_ == ServiceMode::flying && has_plan_ &&
      (state_.p - sample(planner_->plan(), t - plan_start_).p).norm() > options_.far_from_plan;
  if (!decide(t_us, t) && pending_plan_clear(t)) {
    publish_pending(status, t_us, t);
    return;
  }
  // Waiting to try a goal again, the windows hold (the planner has no goal meanwhile);
  // sooner when a neighbour that stayed moves on.
  if (neighbour_moved_on_ && goal_retry_at_ > 0.0 && options_.goal_retry_soonest > 0.0) {
    goal_retry_at_ = std::min(goal_retry_at_, goal_retry_at_ - options_.goal_retry_interval +
                                                  options_.goal_retry_soonest);
  }
  neighbour_moved_on_ = false;
  const bool waiting = mode_ == ServiceMode::planning && t < goal_retry_at_;
  ReplanResult result = mode_ == ServiceMode::planning && !waiting
                            ? solve_full(t_us, t, start, status)
                            : solve_window(t, far, status);
  const auto solved = std::chrono::steady_clock::now();
  const double min_clearance = exact_gate(t, status.kind == planner_status_t::KIND_FULL, result);
  char text[planner_status_t::TEXT_SIZE];
  status_text(status, result, text);
  const auto checked = std::chrono::steady_clock::now();
  status.solve_us =
      static_cast<std::int64_t>(std::chrono::duration<double, std::micro>(solved - start).count());
  status.check_us = static_cast<std::int64_t>(
      std::chrono::duration<double, std::micro>(checked - solved).count());
  publish(t_us, result, min_clearance, text, status);
  prepare_next(t);
}

bool PlannerService::fresh_state(std::int64_t t_us, planner_status_t& status) {
  if (!options_error_.empty()) {
    publish_status(status, 0, options_error_.c_str());
    return false;
  }
  if (!has_state_) {
    publish_status(status, 0, "waiting for a vehicle state");
    return false;
  }
  const double age = 1e-6 * static_cast<double>(t_us - state_utime_);
  if (!(std::abs(age) <= options_.max_state_age)) {
    char text[80];
    std::snprintf(text, sizeof text, "no fresh vehicle state (the last is %.3g s %s)",
                  std::abs(age), age > 0.0 ? "old" : "ahead of this clock");
    publish_status(status, 0, text);
    return false;
  }
  return true;
}

void PlannerService::set_hold_target(const Vector3& p, double yaw) {
  goal_ = p;
  goal_yaw_ = yaw;
  goal_id_ = 0;
  goal_arrival_ = 0.0;
}

void PlannerService::begin_hold(const Vector3& p, double yaw) {
  set_hold_target(p, yaw);
  mode_ = next_mode(mode_, ServiceEvent::hold);
}

bool PlannerService::decide(std::int64_t t_us, double t) {
  if (mode_ == ServiceMode::idle && options_.hold) {
    // Station keeping until a goal comes: where the vehicle can stop, or, within 2 m of
    // the last point held, that point again (refused goals must not ratchet it away).
    const Vector3 stop = clear_of_terrain(stopping_point(state_.p, state_.v));
    const bool near_last = has_hold_ && (stop - hold_).norm() < 2.0;
    begin_hold(near_last ? hold_ : stop, near_last ? hold_yaw_ : so3::heading(state_.R));
    hold_ = goal_;
    hold_yaw_ = goal_yaw_;
    has_hold_ = true;
    log(2, "holding position (%.1f, %.1f, %.1f)", goal_.x(), goal_.y(), goal_.z());
  }
  // A full plan made ahead is flown from its start: replanning before then would undo it.
  if (mode_ != ServiceMode::planning && has_plan_ && planner_->plan_pending(t)) return false;
  // Recovery: a run of failed window replans solves the window to convergence from the plan
  // flown, a longer one (or a state far from the plan) from the full plan, and a longer one
  // still (windows from the full plan failing too) plans the goal again from the vehicle.
  if (mode_ == ServiceMode::flying && failures_ >= options_.failures_before_full_plan) {
    log(1, "%d failed replans: planning goal %lld again from the vehicle's state", failures_,
        static_cast<long long>(goal_id_));
    mode_ = next_mode(mode_, ServiceEvent::windows_failing);
  } else if (mode_ == ServiceMode::flying && full_plan_yields(t)) {
    mode_ = next_mode(mode_, ServiceEvent::windows_failing);
  } else if (mode_ == ServiceMode::flying && planner_->staged() && t >= restage_at_) {
    // Waiting short of a goal a neighbour stays on: the goal again, every retry interval.
    mode_ = next_mode(mode_, ServiceEvent::windows_failing);
  }
  if (mode_ == ServiceMode::planning && goal_arrival_ > 0.0 &&
      !(std::abs(1e-6 * static_cast<double>(t_us - goal_utime_)) <= options_.max_goal_offset)) {
    // As on_goal refuses it, for a goal that came before any vehicle state.
    log(1, "goal %lld refused: its utime is %.3g s from the vehicle's clock (more than %.0f s)",
        static_cast<long long>(goal_id_), 1e-6 * static_cast<double>(goal_utime_ - t_us),
        options_.max_goal_offset);
    mode_ = next_mode(mode_, ServiceEvent::goal_refused);
    set_hold_target(state_.p, so3::heading(state_.R));  // no goal; with holds on, held here
    if (options_.hold) mode_ = next_mode(mode_, ServiceEvent::hold);
  }
  return true;
}

ReplanResult PlannerService::solve_full(std::int64_t t_us, double t,
                                        std::chrono::steady_clock::time_point start,
                                        planner_status_t& status) {
  // A goal's arrival time counts from its utime; a hold has none.
  const double arrival =
      goal_arrival_ > 0.0 ? goal_arrival_ - 1e-6 * static_cast<double>(t_us - goal_utime_) : 0.0;
  if (goal_arrival_ > 0.0 && arrival <= 0.0) {
    log(1, "goal %lld: its arrival time has passed; flying it at the optimal duration",
        static_cast<long long>(goal_id_));
  }
  planner_->set_applied_controls(applied_u_, applied_alpha_, tracking_plan_);
  const int kind = goal_id_ != 0;  // a goal's plan, or a hold's
  planner_->set_full_lead(full_lead(kind));
  status.kind = planner_status_t::KIND_FULL;
  planner_->set_holding(holding());
  const ReplanResult result =
      planner_->set_goal(goal_, goal_yaw_, state_, t, std::max(arrival, 0.0));
  log_guide(result.guide);
  full_solve_seconds_[kind][full_solves_[kind]++ % 4] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (result.source == PlanSource::new_plan) {
    mode_ = next_mode(mode_, ServiceEvent::plan_accepted);
    goal_attempts_ = 0;
    goal_first_failure_ = goal_retry_at_ = -1.0;
    if (planner_->staged()) {
      restage_at_ = t + options_.goal_retry_interval;
      const Vector3& stage = planner_->goal();
      log(2, "goal %lld: a neighbour with the right of way stays on it; waiting %.1f m short of it",
          static_cast<long long>(goal_id_), (stage - goal_).norm());
    }
  } else if (++goal_attempts_ < options_.goal_attempts) {
    mode_ = next_mode(mode_, ServiceEvent::plan_refused);  // e.g. cut by its deadline
    log(1, "goal %lld: %s; trying again", static_cast<long long>(goal_id_), result.reason);
  } else if (goal_id_ != 0 && planner_->neighbours().size() > 0 &&
             (goal_first_failure_ < 0.0 || t - goal_first_failure_ < options_.goal_patience)) {
    // Neighbours may be in the way: hold, say so, and try again.
    if (goal_first_failure_ < 0.0) {
      goal_first_failure_ = t;
      log(1,
          "goal %lld: %s; holding and trying again every %.1f s (neighbours may be in the "
          "way)",
          static_cast<long long>(goal_id_), result.reason, options_.goal_retry_interval);
    }
    mode_ = next_mode(mode_, ServiceEvent::plan_refused);
    goal_attempts_ = 0;
    goal_retry_at_ = t + options_.goal_retry_interval;
  } else {
    mode_ = next_mode(mode_, ServiceEvent::goal_refused);
    log(1, "goal %lld refused after %d attempts: %s", static_cast<long long>(goal_id_),
        goal_attempts_, result.reason);
    // Its traffic says it holds until the next goal: it found no safe plan.
    refused_with_neighbours_ = goal_id_ != 0 && planner_->neighbours().size() > 0;
    goal_attempts_ = 0;
    goal_first_failure_ = goal_retry_at_ = -1.0;
  }
  return result;
}

ReplanResult PlannerService::solve_window(double t, bool far, planner_status_t& status) {
  const bool flying = mode_ == ServiceMode::flying;
  const Recovery recovery = flying ? window_recovery(failures_, far, options_) : Recovery::none;
  if (far) log(1, "state is far from the plan: replanning from the full plan");
  if (flying && failures_ >= options_.failures_before_scratch) {
    log(1, "%d failed replans: replanning from the full plan", failures_);
  } else if (recovery == Recovery::converged) {
    log(1, "%d failed replans: solving the window to convergence from the plan flown", failures_);
  }
  const long before = diagnostics::allocation_count();
  planner_->set_applied_controls(applied_u_, applied_alpha_, tracking_plan_);
  planner_->set_window_lead(planner_->neighbours().size() > 0 ? commit_delay() : 0.0);
  const ReplanResult result = planner_->replan(state_, t, recovery);
  status.kind = planner_status_t::KIND_WINDOW;
  if (diagnostics::counting())
    status.allocations = diagnostics::allocation_count() - before + prepare_allocations_;
  status.prepare_us = result.prepared ? prepare_us_ : 0;
  return result;
}

double PlannerService::exact_gate(double t, bool full, ReplanResult& result) {
  // The exact checks of what will be published; a new plan that fails one is not flown.
  // Without a map only the separation check runs.
  if (!scenario_.map) {
    separation_gate(t, full, result);
    return -1.0;
  }
  ExactCheckOptions check;
  check.substeps = options_.check_substeps;
  check.recover_from_start = true;  // as the optimizer's rows (admit_initial_clearance)
  const BodyGeometry& body = scenario_.problem.vehicle.body;
  const double d_s = scenario_.problem.terrain.safety_distance;
  ExactCheckResult exact = check_plan(planner_->plan(), body, *scenario_.map, d_s, check);
  if (!exact.ok && result.source == PlanSource::new_plan) {
    log(1,
        "plan fails the exact check (clearance %.3f m at %.2f s, below its bound from %.2f s): "
        "falling back",
        exact.min_clearance, exact.min_clearance_time, exact.first_violation_time);
    const SolveSummary summary = result.summary;
    result = planner_->reject_new_plan(state_, t, "new plan failed the exact clearance check");
    result.summary = summary;
    exact = check_plan(planner_->plan(), body, *scenario_.map, d_s, check);
  }
  min_clearance_ = exact.min_clearance;
  log_terrain_changes(exact);
  separation_gate(t, full, result);
  return exact.min_clearance;
}

bool PlannerService::full_plan_yields(double t) {
  // The priority rule: a full plan that a neighbour with the right of way now crosses is
  // made again around it (at most every yield_interval s).
  if (!right_of_way_heard_ || goal_id_ == 0 || t - last_yield_ < options_.yield_interval)
    return false;
  right_of_way_heard_ = false;
  const Trajectory& full = planner_->full_plan();
  Separation separation = planner_->full_plan_separation();
  separation.start_time = planner_->full_plan_start();
  separation.now = t;
  const planner::Neighbours& neighbours = planner_->neighbours();
  planner_->ignore_without_right_of_way(separation, holding());
  SeparationCheckOptions check;
  check.from = t - separation.start_time;
  const SeparationCheckResult result =
      check_separation(full, scenario_.problem.vehicle.body, neighbours, separation,
                       options_.horizon.separation_distance, check);
  if (result.ok) return false;
  last_yield_ = t;
  ++yields_;
  log(1,
      "vehicle %d, which has the right of way, crosses the full plan at %.2f s: planning goal "
      "%lld again around it",
      result.closest_vehicle, result.first_violation_time, static_cast<long long>(goal_id_));
  return true;
}

bool PlannerService::pending_plan_clear(double t) {
  // The plan was checked against the traffic heard when it was made; a neighbour may have
  // changed its plan since (stopped across this one's path, say) while this one waits for
  // its start. Checked again as a new full plan is (the priority rule), every cycle.
  const planner::Neighbours& neighbours = planner_->neighbours();
  if (options_.horizon.max_neighbours == 0 || neighbours.size() == 0) return true;
  // A window against every neighbour, a full plan by the priority rule (their rows').
  const bool window = planner_->plan_is_window();
  Separation separation = window ? planner_->plan_separation() : planner_->full_plan_separation();
  separation.start_time = plan_start_;
  separation.now = t;
  const double d_v = options_.horizon.separation_distance;
  const SeparationCheckResult check = check_separation(
      planner_->plan(), scenario_.problem.vehicle.body, neighbours, separation, d_v);
  if (check.ok) return true;
  dropped_windows_ += window;
  log(1,
      "the plan made ahead now comes within %.2f m of vehicle %d at %.2f s (d_v %.2f m): "
      "dropping it before its start",
      check.min_separation, check.closest_vehicle, check.min_separation_time, d_v);
  ++dropped_ahead_;
  planner_->reject_new_plan(state_, t, "the plan made ahead failed the separation check again");
  return false;
}

void PlannerService::separation_gate(double t, bool full, ReplanResult& result) {
  // Hull to hull against the neighbours' plans; a new plan that fails it is not flown.
  const planner::Neighbours& neighbours = planner_->neighbours();
  if (options_.horizon.max_neighbours == 0 || neighbours.size() == 0) return;
  // A new full plan is held to the priority rule (its rows'); windows to every neighbour.
  Separation separation = full && result.source == PlanSource::new_plan
                              ? planner_->full_plan_separation()
                              : planner_->plan_separation();
  separation.start_time = result.start_time;
  separation.now = t;
  const BodyGeometry& body = scenario_.problem.vehicle.body;
  const double d_v = options_.horizon.separation_distance;
  SeparationCheckResult check =
      check_separation(planner_->plan(), body, neighbours, separation, d_v);
  if (!check.ok && result.source == PlanSource::new_plan) {
    log(1, "plan comes within %.2f m of vehicle %d at %.2f s (d_v %.2f m): falling back",
        check.min_separation, check.closest_vehicle, check.min_separation_time, d_v);
    const SolveSummary summary = result.summary;
    result = planner_->reject_new_plan(state_, t, "new plan failed the exact separation check");
    result.summary = summary;
    separation.start_time = result.start_time;
    check = check_separation(planner_->plan(), body, neighbours, separation, d_v);
  }
  auto stop = [&](const char* reason) {
    const SolveSummary summary = result.summary;
    result = planner_->stop(state_, t, reason);
    result.summary = summary;
    separation = planner_->plan_separation();
    separation.start_time = result.start_time;
    separation.now = t;
    check = check_separation(planner_->plan(), body, neighbours, separation, d_v);
  };
  const planner::NeighbourAllowance& allowance = options_.horizon.neighbour_allowance;
  overflowing_ = t - unheld_heard_ < allowance.stale_after;
  // Hearing none of the neighbours it knows (its receiver, or the network, may be down)
  // while one may still be flying: it holds until one is heard again, or all are lost.
  bool silent = true, lost = true;
  for (int i = 0; i < neighbours.size(); ++i) {
    silent = silent && neighbours[i].silent(t, allowance);
    lost = lost && neighbours[i].lost(t, allowance);
  }
  if (silent && !lost && !unheard_)
    log(1, "none of the %d neighbours heard for %.1f s: stopping until one is", neighbours.size(),
        allowance.stale_after);
  if (unheard_ && !(silent && !lost))
    log(2, silent ? "every neighbour is lost: flying on around where they came to rest"
                  : "a neighbour is heard again");
  unheard_ = silent && !lost;
  if (overflowing_ && result.source != PlanSource::hover) {
    stop("a vehicle beyond the neighbours held is heard");
  } else if (unheard_ && result.source != PlanSource::hover) {
    stop("no neighbour heard");
  } else if (result.source != PlanSource::hover && soon_below_d_v(t, check, result)) {
    // What would be flown instead (the previous plan, shifted) crosses a neighbour soon:
    // stop rather than fly on into it; the neighbours plan around a vehicle at rest.
    log(1, "the plan flown instead comes within %.2f m of vehicle %d at %.2f s: stopping",
        check.min_separation, check.closest_vehicle, check.min_separation_time);
    stop("the plan flown instead failed the separation check");
  }
  min_separation_ = check.min_separation;
}

bool PlannerService::soon_below_d_v(double t, const SeparationCheckResult& check,
                                    const ReplanResult& result) const {
  // Its first violation is before now + stop_within; one in the part already flown counts
  // too (the neighbour's plan is now where this one just was: measured in real time with
  // eight vehicles, stopping only for violations ahead let two of six runs collide).
  return options_.stop_within > 0.0 && !check.ok &&
         check.first_violation_time - (t - result.start_time) < options_.stop_within;
}

double PlannerService::commit_delay() const {
  if (options_.commit_delay >= 0.0 || latenesses_ == 0) return std::max(options_.commit_delay, 0.0);
  // The p99 of the lateness measured: delay (and skew) the neighbours' traffic shows.
  auto& sorted = lateness_sorted_;
  std::copy_n(lateness_.begin(), latenesses_, sorted.begin());
  const auto p99 = sorted.begin() + static_cast<int>(0.99 * (latenesses_ - 1));
  std::nth_element(sorted.begin(), p99, sorted.begin() + latenesses_);
  return std::clamp(*p99 + options_.commit_margin, 0.0, options_.commit_delay_max);
}

void PlannerService::publish_traffic(std::int64_t t_us, const ReplanResult& result) {
  if (options_.vehicle_id == 0 || !output_.traffic) return;
  HelicopterParameters vehicle = scenario_.problem.vehicle;
  vehicle.external_force = planner_->plan_external_force();  // the model it was made with
  // Holding: a goal without a safe plan, waiting to try again or refused (every neighbour
  // plans around it); station keeping without a goal is flying its hold plan.
  const std::int8_t state = holding() ? traffic_t::STATE_HOLDING : traffic_t::STATE_FLYING;
  // The plan flown, continued by the full plan it rejoins at its end (windows end on it).
  const bool continued = mode_ == ServiceMode::flying && goal_id_ != 0 && planner_->has_goal() &&
                         result.source != planner::PlanSource::hover;
  if (messages::to_traffic(
          vehicle, planner_->plan(), options_.vehicle_id, plan_id_, ++traffic_sequence_, t_us,
          static_cast<std::int64_t>(std::llround(result.start_time * 1e6)), state, traffic_out_,
          continued ? &planner_->full_plan() : nullptr,
          planner_->full_plan_start() - result.start_time, options_.traffic_horizon))
    output_.traffic(traffic_out_);
}

void PlannerService::log_terrain_changes(const planner::ExactCheckResult& exact) {
  // A hull in occupied space at the plan's start: no plan from there passes the check.
  const bool inside = exact.start_clearance < 0.0;
  if (inside != inside_terrain_) {
    if (inside) {
      auto tenths = [](double v) { return std::round(10.0 * v) / 10.0 + 0.0; };  // no -0.0
      log(0,
          "the vehicle is inside the terrain at (%.1f, %.1f, %.1f): its hull is %.2f m into "
          "it, so no plan from there passes the exact check (a simulator starts at its "
          "--scenario's start or at its config's simulator.initial)",
          tenths(state_.p.x()), tenths(state_.p.y()), tenths(state_.p.z()), -exact.start_clearance);
    } else {
      log(2, "the vehicle is out of the terrain again");
    }
    inside_terrain_ = inside;
  }
  const bool recovering = exact.ok && exact.allowance > 0.0;
  if (recovering != recovering_) {
    if (recovering) {
      log(1, "the vehicle is inside d_s (%.2f m from the terrain): the plan regains it",
          exact.start_clearance);
    } else {
      log(2, "clear of the terrain by d_s again");
    }
    recovering_ = recovering;
  }
}

void PlannerService::status_text(const planner_status_t& status, const ReplanResult& result,
                                 char (&text)[planner_status_t::TEXT_SIZE]) const {
  // "ok" for a new plan, or for a full plan still above the defect tolerance (refined or
  // not) what it is, never "ok". It is flown: the windows are cut from it at their own h.
  std::snprintf(text, sizeof text, "%s",
                result.source == PlanSource::new_plan ? "ok" : result.reason);
  if (status.kind != planner_status_t::KIND_FULL || result.source != PlanSource::new_plan) return;
  const DefectCheckResult& defect = result.defect;
  const planner::DefectCheckOptions& tolerance = options_.horizon.defect;
  if (result.refined) {
    log(2, "full plan refined to N = %d for its continuous-time defect: now %.3f m, %.1f deg",
        planner_->plan().N, defect.max_position, defect.max_attitude * 180.0 / M_PI);
  }
  if (defect.status == Status::ok && !defect.ok) {
    const double degrees = defect.max_attitude * 180.0 / M_PI;
    const double tolerance_degrees = tolerance.attitude_tolerance * 180.0 / M_PI;
    log(1,
        "full plan flies off its knots between them: %.3f m and %.1f deg in segment %d (the "
        "continuous equations at 1 kHz; tolerance %.3f m, %.1f deg)",
        defect.max_position, degrees, defect.worst_segment, tolerance.position_tolerance,
        tolerance_degrees);
    std::snprintf(text, sizeof text, "defect above tolerance: %.3f m, %.1f deg (%.3f m, %.1f deg)",
                  defect.max_position, degrees, tolerance.position_tolerance, tolerance_degrees);
  }
}

void PlannerService::publish(std::int64_t t_us, const ReplanResult& result, double min_clearance,
                             const char* text, planner_status_t& status) {
  failures_ = result.source == PlanSource::new_plan ? 0 : failures_ + 1;
  std::int32_t plan_status = plan_t::STATUS_OK;
  if (result.source == PlanSource::previous_shifted) plan_status = plan_t::STATUS_PREVIOUS_SHIFTED;
  if (result.source == PlanSource::hover) plan_status = plan_t::STATUS_HOVER;
  plan_start_ = result.start_time;
  has_plan_ = true;
  ++plan_id_;
  messages::to_plan(planner_->plan(), t_us, plan_id_,
                    static_cast<std::int64_t>(std::llround(result.start_time * 1e6)), plan_status,
                    plan_);
  for (int i = 0; i < 3; ++i)
    plan_.external_force[i] = planner_->plan_external_force()[i];
  if (output_.plan) output_.plan(plan_);
  publish_traffic(t_us, result);
  status.plan_id = plan_id_;
  status.goal_id = goal_id_;
  status.iterations = result.summary.iterations;
  status.cost = result.summary.cost;
  // A real-time plan is its step re-integrated: its violation is the re-integration's.
  status.max_violation = result.summary.status == SolveStatus::real_time_step
                             ? result.dynamics_residual
                             : result.summary.max_violation;
  status.min_clearance = min_clearance;
  publish_status(status, plan_status, text);
  log(3, "plan %lld: %s, %d iterations, %lld us", static_cast<long long>(plan_id_),
      to_string(result.source), result.summary.iterations, static_cast<long long>(status.solve_us));
}

double PlannerService::full_lead(bool goal) const {
  const double most = std::max(options_.full_lead_min, options_.full_lead_max);
  if (full_solves_[goal] == 0)
    return options_.full_lead_factor > 0.0 ? most : options_.full_lead_min;
  double longest = 0.0;
  for (int i = 0; i < std::min(full_solves_[goal], 4LL); ++i)
    longest = std::max(longest, full_solve_seconds_[goal][i]);
  return std::clamp(options_.full_lead_factor * longest, options_.full_lead_min, most);
}

void PlannerService::publish_pending(planner_status_t& status, std::int64_t t_us, double t) {
  // Unchanged (it passed the exact check when it was made): the stream of plans goes on.
  ++plan_id_;
  plan_.utime = t_us;
  plan_.plan_id = plan_id_;
  if (output_.plan) output_.plan(plan_);
  // Its traffic again, sent now: a neighbour that heard nothing for a plan's lead would
  // take this vehicle for silent.
  if (options_.vehicle_id != 0 && output_.traffic && traffic_out_.n > 0) {
    traffic_out_.utime = t_us;
    traffic_out_.sequence = ++traffic_sequence_;
    output_.traffic(traffic_out_);
  }
  status.kind = planner_status_t::KIND_PENDING;
  status.plan_id = plan_id_;
  status.goal_id = goal_id_;
  status.min_clearance = min_clearance_;
  char text[64];
  std::snprintf(text, sizeof text, "made ahead: starts in %.0f ms",
                1e3 * (1e-6 * static_cast<double>(plan_.start_utime) - t));
  publish_status(status, plan_.status, text);
}

void PlannerService::prepare_next(double t) {
  // Real time: the step of the next cycle that replans (after a window made ahead has
  // begun) is linearized and factorized now, before its state.
  const long before = diagnostics::allocation_count();
  const auto start = std::chrono::steady_clock::now();
  double t_next = t + 1.0 / options_.rate;
  for (int i = 0; i < 1000 && planner_->plan_pending(t_next); ++i)
    t_next += 1.0 / options_.rate;
  planner_->prepare(t_next);
  prepare_us_ = static_cast<std::int64_t>(
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
  prepare_allocations_ = diagnostics::allocation_count() - before;
}

void PlannerService::publish_status(planner_status_t& status, std::int32_t code, const char* text) {
  status.status = code;
  std::memset(status.text, 0, sizeof status.text);
  std::snprintf(reinterpret_cast<char*>(status.text), sizeof status.text, "%s", text);
  if (output_.status) output_.status(status);
}

}  // namespace dmoc::daemon
