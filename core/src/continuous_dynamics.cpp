#include "dmoc/core/continuous_dynamics.hpp"

#include <Eigen/LU>
#include <cmath>

namespace dmoc {

ContinuousDerivative continuous_derivative(const HelicopterParameters& parameters,
                                           const ContinuousState& state,
                                           const ControlInput& input) {
  KnotForces forces;
  evaluate_knot_forces(parameters, input.u, input.alpha, false, forces);
  const Vector3 Pi = parameters.inertia * state.Omega;
  ContinuousDerivative d;
  d.R_dot = state.R * so3::hat(state.Omega);
  d.p_dot = state.v;
  d.v_dot =
      (state.R * forces.force + constant_force(parameters) + input.external_force) / parameters.m;
  d.Omega_dot = parameters.inertia.inverse() * (Pi.cross(state.Omega) + forces.torque);
  return d;
}

namespace {
ContinuousState advance(const ContinuousState& s, const ContinuousDerivative& d, double dt) {
  ContinuousState out;
  out.R = s.R + dt * d.R_dot;
  out.p = s.p + dt * d.p_dot;
  out.v = s.v + dt * d.v_dot;
  out.Omega = s.Omega + dt * d.Omega_dot;
  return out;
}
}  // namespace

Status rk4_step(const HelicopterParameters& parameters, const ContinuousState& state,
                const ControlInput& input_start, const ControlInput& input_middle,
                const ControlInput& input_end, double dt, bool reorthonormalize,
                ContinuousState& next) {
  if (!state.R.allFinite() || !state.p.allFinite() || !state.v.allFinite() ||
      !state.Omega.allFinite() || !input_start.u.allFinite() || !input_start.alpha.allFinite() ||
      !input_middle.u.allFinite() || !input_middle.alpha.allFinite() || !input_end.u.allFinite() ||
      !input_end.alpha.allFinite() || !std::isfinite(dt)) {
    return Status::non_finite_input;
  }
  if (!(dt > 0.0)) return Status::invalid_time_step;
  const ContinuousDerivative k1 = continuous_derivative(parameters, state, input_start);
  const ContinuousDerivative k2 =
      continuous_derivative(parameters, advance(state, k1, 0.5 * dt), input_middle);
  const ContinuousDerivative k3 =
      continuous_derivative(parameters, advance(state, k2, 0.5 * dt), input_middle);
  const ContinuousDerivative k4 =
      continuous_derivative(parameters, advance(state, k3, dt), input_end);
  const double w = dt / 6.0;
  next.R = state.R + w * (k1.R_dot + 2.0 * k2.R_dot + 2.0 * k3.R_dot + k4.R_dot);
  next.p = state.p + w * (k1.p_dot + 2.0 * k2.p_dot + 2.0 * k3.p_dot + k4.p_dot);
  next.v = state.v + w * (k1.v_dot + 2.0 * k2.v_dot + 2.0 * k3.v_dot + k4.v_dot);
  next.Omega =
      state.Omega + w * (k1.Omega_dot + 2.0 * k2.Omega_dot + 2.0 * k3.Omega_dot + k4.Omega_dot);
  if (reorthonormalize) next.R = project_to_rotation(next.R);
  if (!next.R.allFinite() || !next.p.allFinite() || !next.v.allFinite() ||
      !next.Omega.allFinite()) {
    return Status::non_finite_result;
  }
  return Status::ok;
}

Matrix3 project_to_rotation(const Matrix3& R) {
  // X <- X (3 I - X^T X) / 2 converges quadratically to the polar factor.
  Matrix3 X = R;
  for (int i = 0; i < 2; ++i)
    X = 0.5 * X * (3.0 * Matrix3::Identity() - X.transpose() * X);
  return X;
}

}  // namespace dmoc
