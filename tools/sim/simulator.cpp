#include "simulator.hpp"

#include <cmath>
#include <random>

namespace dmoc::sim {

Simulator::Simulator(const HelicopterParameters& vehicle, const SimulatorOptions& options,
                     const ContinuousState& initial, std::int64_t start_utime)
    : true_vehicle_(vehicle),
      options_(options),
      state_(initial),
      utime_(start_utime),
      start_utime_(start_utime) {
  messages::reserve(plan_);  // set_plan copies into this capacity
  true_vehicle_.m *= options.mass_scale;
  true_vehicle_.inertia *= options.inertia_scale;
  std::mt19937 random(options.wind.seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  for (double& p : gust_phase_)
    p = phase(random);
  applied_ = controls(utime_);
}

void Simulator::set_plan(const plan_t& plan) {
  plan_ = plan;
  has_plan_ = true;
}

Vector3 Simulator::wind(double t) const {
  const WindModel& w = options_.wind;
  Vector3 gust;
  for (int i = 0; i < 3; ++i) {
    gust[i] = w.gust_amplitude * std::sin(2.0 * M_PI * t / w.gust_period + gust_phase_[i]);
  }
  return w.steady + gust;
}

ControlInput Simulator::controls(std::int64_t utime) const {
  ControlInput c;
  const double t = 1e-6 * static_cast<double>(utime - plan_.start_utime);
  const bool fresh = has_plan_ && t <= plan_.knots[plan_.n - 1].t + options_.stale_after;
  if (fresh) {
    c = messages::controls_at(plan_, t);
  } else {
    // The planner's idea of hover: the thrust that holds its nominal mass.
    c.u = Vector2(true_vehicle_.m / options_.mass_scale * true_vehicle_.g, 0.0);
  }
  const double seconds = 1e-6 * static_cast<double>(utime - start_utime_);
  c.external_force = options_.wind.drag * (wind(seconds) - state_.v);
  return c;
}

bool Simulator::step() {
  const std::int64_t dt_us = static_cast<std::int64_t>(std::llround(options_.dt * 1e6));
  const ControlInput start = controls(utime_);
  const ControlInput middle = controls(utime_ + dt_us / 2);
  const ControlInput end = controls(utime_ + dt_us);
  ContinuousState next;
  if (rk4_step(true_vehicle_, state_, start, middle, end, options_.dt, true, next) != Status::ok) {
    return false;
  }
  state_ = next;
  utime_ += dt_us;
  applied_ = end;
  const double t = 1e-6 * static_cast<double>(utime_ - plan_.start_utime);
  hovering_ = !(has_plan_ && t <= plan_.knots[plan_.n - 1].t + options_.stale_after);
  return true;
}

void Simulator::state_message(vehicle_state_t& message) const {
  messages::from_state(state_, applied_, utime_, message);
}

}  // namespace dmoc::sim
