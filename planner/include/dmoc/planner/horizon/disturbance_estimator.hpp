// Offset-free tracking for the receding-horizon planner: a constant world force (wind, mass
// error) estimated from successive measured velocities and the applied forces, and integral
// action on the goal that moves the windows' terminal position by what the estimate misses.
// Allocation-free; every measurement is bounded, so the estimate stays finite whatever a
// state says.
#pragma once

#include "dmoc/core/continuous_dynamics.hpp"

namespace dmoc::planner {

struct DisturbanceEstimatorOptions {
  /// Low-pass time constant of the force estimate (s; 0 disables it), and its bound as a
  /// fraction of m g.
  double time_constant = 0.5;
  double max_fraction = 1.0;
  /// The goal integral (1/s; 0 disables it): once the goal's full plan has ended and the
  /// vehicle is within `radius` (m) of the goal and slower than `speed` (m/s), the windows'
  /// end moves by gain times the integrated error, at most `limit` m.
  double goal_gain = 0.3;
  double goal_radius = 2.0;
  double goal_speed = 0.3;
  double goal_limit = 0.5;
};

class DisturbanceEstimator {
 public:
  DisturbanceEstimator() = default;
  explicit DisturbanceEstimator(const DisturbanceEstimatorOptions& options) : options_(options) {}

  /// One measurement at time t. applied_force: the world force of the vehicle's rotors then
  /// (what it reports applying, or the plan's). goal: the goal while its full plan has ended
  /// (nullptr otherwise), for the integral. m (v - v_last) / dt = mean applied force + f_g +
  /// disturbance; a state implying more than 10 g of unexplained force is forgotten.
  void observe(const HelicopterParameters& vehicle, const ContinuousState& state, double t,
               const Vector3& applied_force, const Vector3* goal);
  /// A new goal: its integral starts from zero.
  void reset_goal_correction() { goal_correction_.setZero(); }

  /// The force estimate (N, world frame) every solve's model adds to gravity.
  const Vector3& disturbance() const { return disturbance_; }
  /// The integral correction of the windows' terminal position at the goal (m).
  const Vector3& goal_correction() const { return goal_correction_; }

 private:
  DisturbanceEstimatorOptions options_;
  Vector3 disturbance_ = Vector3::Zero();
  Vector3 goal_correction_ = Vector3::Zero();
  Vector3 last_velocity_ = Vector3::Zero(), last_force_ = Vector3::Zero();
  double last_time_ = 0.0;
  bool has_last_ = false;
};

}  // namespace dmoc::planner
