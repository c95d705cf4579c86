// The continuous helicopter equations (3)-(8) of section III-A and a classical RK4 step,
// for reference solutions and for the simulated vehicle (which must not use the
// planner's discretization).
#pragma once

#include "dmoc/core/helicopter.hpp"
#include "dmoc/core/status.hpp"

namespace dmoc {

struct ContinuousState {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
  Vector3 v = Vector3::Zero();      ///< world velocity dp/dt
  Vector3 Omega = Vector3::Zero();  ///< body angular velocity
};

/// Controls held or interpolated by the caller at one instant.
struct ControlInput {
  Vector2 u = Vector2::Zero();
  Vector2 alpha = Vector2::Zero();
  Vector3 external_force = Vector3::Zero();  ///< world frame (N): wind, disturbances
};

struct ContinuousDerivative {
  Matrix3 R_dot;
  Vector3 p_dot;
  Vector3 v_dot;
  Vector3 Omega_dot;
};

/// dR/dt = R Omega^ (6); I dOmega/dt = I Omega x Omega + F_Omega u (7, 8);
/// m dv/dt = R F_V u + f_g + external force.
ContinuousDerivative continuous_derivative(const HelicopterParameters& parameters,
                                           const ContinuousState& state, const ControlInput& input);

/// One classical RK4 step of length dt with controls at t, t + dt/2 and t + dt. R is
/// integrated as a matrix (it drifts off SO(3) at O(dt^4) per step); pass
/// reorthonormalize to project it back after the step.
Status rk4_step(const HelicopterParameters& parameters, const ContinuousState& state,
                const ControlInput& input_start, const ControlInput& input_middle,
                const ControlInput& input_end, double dt, bool reorthonormalize,
                ContinuousState& next);

/// The nearest rotation to a nearly orthogonal R, by Newton-Schulz iterations of the
/// polar decomposition (two iterations: exact to round-off when |R^T R - I| < 1e-4).
Matrix3 project_to_rotation(const Matrix3& R);

/// 1/2 Omega . I Omega.
inline double rotational_energy(const Matrix3& inertia, const Vector3& Omega) {
  return 0.5 * Omega.dot(inertia * Omega);
}

}  // namespace dmoc
