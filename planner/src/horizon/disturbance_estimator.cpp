#include "dmoc/planner/horizon/disturbance_estimator.hpp"

namespace dmoc::planner {

void DisturbanceEstimator::observe(const HelicopterParameters& vehicle,
                                   const ContinuousState& state, double t,
                                   const Vector3& applied_force, const Vector3* goal) {
  const double dt = t - last_time_;
  const bool follows = has_last_ && dt > 0.0 && dt < 0.5;  // the previous measurement is usable
  // Integral action at the goal, from the second measurement on, gated on speed (anti-windup:
  // integrated while the vehicle still swings past, it builds up against the return).
  const bool settling = goal && (state.p - *goal).norm() < options_.goal_radius &&
                        state.v.norm() < options_.goal_speed;
  if (settling && follows && state.p.allFinite()) {
    goal_correction_ += options_.goal_gain * dt * (*goal - state.p);
    const double norm = goal_correction_.norm();
    if (norm > options_.goal_limit) goal_correction_ *= options_.goal_limit / norm;
  }
  const double tau = options_.time_constant;
  if (tau > 0.0 && follows) {
    const Vector3 raw = vehicle.m * (state.v - last_velocity_) / dt -
                        0.5 * (last_force_ + applied_force) - gravity_force(vehicle);
    if (!(raw.norm() <= 10.0 * vehicle.m * vehicle.g)) return;  // an outlier: forgotten
    const double limit = options_.max_fraction * vehicle.m * vehicle.g;
    disturbance_ += (dt / (tau + dt)) * (raw - disturbance_);
    if (disturbance_.norm() > limit) disturbance_ *= limit / disturbance_.norm();
  }
  last_velocity_ = state.v;
  last_force_ = applied_force;
  last_time_ = t;
  has_last_ = true;
}

}  // namespace dmoc::planner
