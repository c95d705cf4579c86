#include "dmoc/sim/simulator.hpp"

#include <cmath>
#include <random>
#include <utility>

namespace dmoc::sim {

Simulator::Simulator(const HelicopterParameters& vehicle, const SimulatorOptions& options,
                     const ContinuousState& initial, std::int64_t start_utime)
    : nominal_vehicle_(vehicle),
      true_vehicle_(vehicle),
      options_(options),
      state_(initial),
      utime_(start_utime),
      start_utime_(start_utime),
      mode_(options.control == VehicleControl::tracking ? vehicle_state_t::MODE_HOLDING
                                                        : vehicle_state_t::MODE_OPEN_LOOP_HOVER),
      controller_(vehicle, options.gains),
      hold_position_(initial.p),
      hold_yaw_(so3::heading(initial.R)) {
  messages::reserve(plan_);  // set_plan copies into this capacity
  messages::reserve(pending_);
  true_vehicle_.m *= options.mass_scale;
  true_vehicle_.inertia *= options.inertia_scale;
  std::mt19937 random(options.wind.seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  for (double& p : gust_phase_)
    p = phase(random);
  applied_ = open_loop_controls(utime_);
}

bool Simulator::set_plan(const plan_t& plan) {
  const double lead = 1e-6 * static_cast<double>(plan.start_utime - utime_);
  if (!(lead <= options_.max_plan_lead)) return false;
  plan_received_ = utime_;  // the stream of plans goes on
  if (lead > 0.0) {
    // Starts later: the current plan is flown until then (a newer plan replaces this one).
    pending_ = plan;
    has_pending_ = true;
    return true;
  }
  has_pending_ = false;
  plan_ = plan;
  start_plan();
  return true;
}

void Simulator::start_plan() {
  has_plan_ = true;
  flying_plan_ = false;
  braking_ = false;
}

Vector3 Simulator::wind(double t) const {
  const WindModel& w = options_.wind;
  Vector3 gust;
  for (int i = 0; i < 3; ++i) {
    gust[i] = w.gust_amplitude * std::sin(2.0 * M_PI * t / w.gust_period + gust_phase_[i]);
  }
  return w.steady + gust;
}

bool Simulator::fresh(std::int64_t utime) const {
  const double t = 1e-6 * static_cast<double>(utime - plan_.start_utime);
  return has_plan_ && t <= plan_.knots[plan_.n - 1].t + options_.hold_after;
}

Vector3 Simulator::air_force(std::int64_t utime) const {
  const double seconds = 1e-6 * static_cast<double>(utime - start_utime_);
  return options_.wind.drag * (wind(seconds) - state_.v);
}

ControlInput Simulator::open_loop_controls(std::int64_t utime) const {
  ControlInput c;
  if (fresh(utime)) {
    c = messages::controls_at(plan_, 1e-6 * static_cast<double>(utime - plan_.start_utime));
  } else {
    // The planner's idea of hover: the thrust that holds its nominal mass.
    c.u = Vector2(nominal_vehicle_.m * nominal_vehicle_.g, 0.0);
  }
  c.external_force = air_force(utime);
  return c;
}

ControlInput Simulator::tracking_controls() {
  TrackingReference reference;
  const double t = 1e-6 * static_cast<double>(utime_ - plan_.start_utime);
  const double end = has_plan_ ? plan_.knots[plan_.n - 1].t : 0.0;
  const Vector3 estimate =
      has_plan_ ? Vector3(plan_.external_force[0], plan_.external_force[1], plan_.external_force[2])
                : Vector3::Zero();
  if (!braking_ && has_plan_ && flying_plan_ && t <= end && options_.plan_timeout > 0.0 &&
      1e-6 * static_cast<double>(utime_ - plan_received_) > options_.plan_timeout) {
    // The plans stopped coming: stop along this one, at the plan's time rate falling
    // linearly to zero, within the time it has left.
    braking_ = true;
    brake_utime_ = utime_;
    brake_from_ = t;
    const double speed = plan_reference(nominal_vehicle_, plan_, t).v.norm();
    brake_duration_ =
        std::max(1e-3, std::min(speed / std::max(options_.braking, 1e-3), 2.0 * (end - t)));
  }
  if (braking_) {
    const double e = std::min(1e-6 * static_cast<double>(utime_ - brake_utime_), brake_duration_);
    const double rate = 1.0 - e / brake_duration_;
    const double tau = brake_from_ + e - 0.5 * e * e / brake_duration_;
    const TrackingReference along = plan_reference(nominal_vehicle_, plan_, tau);
    hold_position_ = along.p;
    hold_yaw_ = so3::heading(along.R);
    // The reference's acceleration, d/dt (rate v(tau)) = -v / T + rate^2 dv/dtau, as the
    // feedforward (the plan's own attitude and thrust are for its full speed).
    Vector3 acceleration = Vector3::Zero();
    if (rate > 0.0) {
      constexpr double delta = 0.005;
      const Vector3 curve = (plan_reference(nominal_vehicle_, plan_, tau + delta).v -
                             plan_reference(nominal_vehicle_, plan_, tau - delta).v) /
                            (2.0 * delta);
      acceleration = -along.v / brake_duration_ + rate * rate * curve;
    }
    reference = hold_reference(nominal_vehicle_, along.p, hold_yaw_,
                               estimate - nominal_vehicle_.m * acceleration);
    reference.v = rate * along.v;
    mode_ = vehicle_state_t::MODE_HOLDING;
    reference_ = reference;
    return controller_.update(reference, state_, options_.dt);
  }
  if (has_plan_ && t <= end) {
    reference = plan_reference(nominal_vehicle_, plan_, t);
    hold_position_ = reference.p;  // the last commanded position and heading
    hold_yaw_ = so3::heading(reference.R);
    flying_plan_ = true;
  } else {
    if (flying_plan_) {  // the plan just ended: its last knot is the last commanded
      const plan_knot_t& last = plan_.knots[plan_.n - 1];
      hold_position_ = Vector3(last.p[0], last.p[1], last.p[2]);
      hold_yaw_ = so3::heading(messages::rotation(last.q));
      flying_plan_ = false;
    }
    // Past the plan's end (its last knot's controls belong to the boundary condition, not
    // to a hover), or without a plan: hold, with the planner's disturbance estimate.
    reference = hold_reference(nominal_vehicle_, hold_position_, hold_yaw_, estimate);
  }
  // The mode says holding once no plan has been fresh for hold_after.
  mode_ = fresh(utime_) ? vehicle_state_t::MODE_TRACKING : vehicle_state_t::MODE_HOLDING;
  reference_ = reference;
  return controller_.update(reference, state_, options_.dt);
}

bool Simulator::step() {
  const std::int64_t dt_us = static_cast<std::int64_t>(std::llround(options_.dt * 1e6));
  if (has_pending_ && utime_ >= pending_.start_utime) {
    std::swap(plan_, pending_);  // no copy, no allocation
    has_pending_ = false;
    start_plan();
  }
  ControlInput start, middle, end;
  if (options_.control == VehicleControl::open_loop) {
    mode_ = fresh(utime_) ? vehicle_state_t::MODE_OPEN_LOOP : vehicle_state_t::MODE_OPEN_LOOP_HOVER;
    start = open_loop_controls(utime_);
    middle = open_loop_controls(utime_ + dt_us / 2);
    end = open_loop_controls(utime_ + dt_us);
  } else {
    // A flight controller's output is held over its control period.
    start = middle = end = tracking_controls();
    start.external_force = air_force(utime_);
    middle.external_force = air_force(utime_ + dt_us / 2);
    end.external_force = air_force(utime_ + dt_us);
  }
  ContinuousState next;
  if (rk4_step(true_vehicle_, state_, start, middle, end, options_.dt, true, next) != Status::ok) {
    return false;
  }
  state_ = next;
  utime_ += dt_us;
  applied_ = end;
  return true;
}

void Simulator::state_message(vehicle_state_t& message) const {
  messages::from_state(state_, applied_, utime_, message, mode_);
}

}  // namespace dmoc::sim
