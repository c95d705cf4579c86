// The simulated vehicle's onboard flight controller: it tracks a plan's states with the
// plan's controls as feedforward, and holds a position and heading when plans stop.
// A geometric tracking law on SE(3) (Lee, Leok, McClamroch 2010) mapped to the model of
// section III-A: the main rotor's thrust u_c is the force along its axis, and the blade
// angles alpha_p, alpha_r tilt that axis, which is how the rotor makes roll and pitch
// torque; u_psi makes yaw torque. Allocation-free; nothing here throws.
#pragma once

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/sim/options.hpp"

namespace dmoc::sim {

/// A state to track, with the controls that hold it in the nominal model.
struct TrackingReference {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
  Vector3 v = Vector3::Zero();
  Vector3 Omega = Vector3::Zero();
  Vector2 u = Vector2::Zero();
  Vector2 alpha = Vector2::Zero();
};

/// The plan at time t (s from its start_utime), between knots: R along the geodesic from
/// R_k to R_{k+1} at its constant body rate, p a cubic Hermite segment with knot
/// velocities from the plan's forces (v_k = (p_{k+1} - p_k)/h - h a_k / 2, second order),
/// controls linear. Before the first knot the first; after the last, the last at rest.
TrackingReference plan_reference(const HelicopterParameters& nominal, const plan_t& plan, double t);

/// Hover at p with the heading yaw: the attitude and thrust that balance gravity and the
/// given disturbance estimate (world, N) in the nominal model.
TrackingReference hold_reference(const HelicopterParameters& nominal, const Vector3& p, double yaw,
                                 const Vector3& disturbance);

/// Blade angles and tail thrust that give the body torque tau at collective u_c > 0: the
/// inverse of F_Omega of section III-A, each value clamped to its bound. Returns false
/// (alpha zero, u_psi from the yaw torque) when u_c is too small to make roll or pitch
/// torque.
bool controls_for_torque(const HelicopterParameters& nominal, double u_c, const Vector3& tau,
                         Vector2& alpha, double& u_psi);

class TrackingController {
 public:
  TrackingController(const HelicopterParameters& nominal, const TrackingGains& gains);

  /// The controls for one control period of dt: feedforward from the reference, feedback
  /// on position, velocity, attitude and body rate, and a position integral that removes
  /// a constant offset (wind, mass error) the reference does not know of.
  ControlInput update(const TrackingReference& reference, const ContinuousState& state, double dt);

 private:
  HelicopterParameters nominal_;
  TrackingGains gains_;
  Vector3 integral_ = Vector3::Zero();  ///< world force (N)
  bool upset_ = false;                  ///< righting the vehicle first (TrackingGains::upset_*)
};

}  // namespace dmoc::sim
