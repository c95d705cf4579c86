// Trapezoidal direct collocation of the continuous equations (3)-(8) (problem.hpp,
// Transcription::trapezoidal): the dynamics rows of segment k between knots a = k and
// b = k + 1, with the velocities Omega_j, v_j as variables at the knots:
//   attitude  cay^-1(R_a^T R_b) - h (Omega_a + Omega_b)/2         (R retracted by cay)
//   position  p_b - p_a - h (v_a + v_b)/2
//   rate      I (Omega_b - Omega_a) - h (G_a + G_b)/2,  G_j = I Omega_j x Omega_j + T_j
//   velocity  m (v_b - v_a) - h (R_a V_a + R_b V_b)/2 - h f,  f = f_g + external force
// with T_j = F_Omega(alpha_j) u_j, V_j = F_V(alpha_j) u_j. Hand-derived Jacobian and
// Hessian (tests: PlannerNlp.*, PlannerHessian.* over every transcription).
#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/transcription/nlp.hpp"
#include "nlp_detail.hpp"

namespace dmoc::planner {

using detail::gyroscopic_hessian;
using detail::gyroscopic_jacobian;

Status TrajectoryNlp::write_collocation_values(const Trajectory& x, std::span<double> c) const {
  const HelicopterParameters& vehicle = problem_.vehicle;
  const Matrix3& I = vehicle.inertia;
  const double h = x.h;
  const Vector3 f = constant_force(vehicle);
  KnotForces forces[2];
  evaluate_knot_forces(vehicle, x.knots[0].u, x.knots[0].alpha, false, forces[0]);
  for (int k = 0; k < problem_.N; ++k) {
    const Knot& a = x.knots[k];
    const Knot& b = x.knots[k + 1];
    const Vector3& Omega_a = x.Omega[k];
    const Vector3& Omega_b = x.Omega[k + 1];
    KnotForces& fa = forces[k % 2];
    KnotForces& fb = forces[(k + 1) % 2];
    evaluate_knot_forces(vehicle, b.u, b.alpha, false, fb);
    Vector3 attitude;
    const Status status =
        reconstruction_residual<Cayley>(a.R, b.R, 0.5 * (Omega_a + Omega_b), h, attitude);
    if (status != Status::ok) return status;
    const Vector3 G_a = (I * Omega_a).cross(Omega_a) + fa.torque;
    const Vector3 G_b = (I * Omega_b).cross(Omega_b) + fb.torque;
    const int row = rows_.row(RowFamily::dynamics, k);
    detail::put3(c, row + kCollocationAttitude, attitude);
    detail::put3(c, row + kCollocationPosition, b.p - a.p - 0.5 * h * (x.v[k] + x.v[k + 1]));
    detail::put3(c, row + kCollocationRate, I * (Omega_b - Omega_a) - 0.5 * h * (G_a + G_b));
    detail::put3(
        c, row + kCollocationVelocity,
        vehicle.m * (x.v[k + 1] - x.v[k]) - 0.5 * h * (a.R * fa.force + b.R * fb.force) - h * f);
  }
  return Status::ok;
}

void TrajectoryNlp::write_collocation_jacobian(const Trajectory& x, BlockWriter& w,
                                               Status& status) const {
  const HelicopterParameters& vehicle = problem_.vehicle;
  const VariableLayout& v = variables_;
  const Matrix3& I = vehicle.inertia;
  const double h = x.h, m = vehicle.m;
  const Vector3 f = constant_force(vehicle);
  for (int k = 0; k < problem_.N; ++k) {
    const int knot[2] = {k, k + 1};
    const Knot* at[2] = {&x.knots[k], &x.knots[k + 1]};
    KnotForces forces[2];
    for (int j = 0; j < 2; ++j)
      evaluate_knot_forces(vehicle, at[j]->u, at[j]->alpha, true, forces[j]);
    const int row = rows_.row(RowFamily::dynamics, k);
    // Attitude: (10) at the mean rate.
    Vector3 residual;
    ReconstructionJacobian J;
    const Status s = reconstruction_residual<Cayley>(
        at[0]->R, at[1]->R, 0.5 * (x.Omega[k] + x.Omega[k + 1]), h, residual, &J);
    if (s != Status::ok) status = s;
    const int attitude = row + kCollocationAttitude;
    w.block(attitude, v.delta(k), J.d_R_k);
    w.block(attitude, v.delta(k + 1), J.d_R_next);
    w.diagonal(attitude, v.Omega(k), 0.5 * J.d_Omega, 3);
    w.diagonal(attitude, v.Omega(k + 1), 0.5 * J.d_Omega, 3);
    w.block(attitude, v.h(), J.d_h);
    // Position.
    const int position = row + kCollocationPosition;
    w.diagonal(position, v.p(k), -1.0, 3);
    w.diagonal(position, v.p(k + 1), 1.0, 3);
    w.diagonal(position, v.v(k), -0.5 * h, 3);
    w.diagonal(position, v.v(k + 1), -0.5 * h, 3);
    w.block(position, v.h(), Vector3(-0.5 * (x.v[k] + x.v[k + 1])));
    // Rate.
    const int rate = row + kCollocationRate;
    Vector3 G_sum = Vector3::Zero();
    for (int j = 0; j < 2; ++j) {
      const Vector3& Omega = x.Omega[knot[j]];
      const double sign = j == 0 ? -1.0 : 1.0;
      w.block(rate, v.Omega(knot[j]), Matrix3(sign * I - 0.5 * h * gyroscopic_jacobian(I, Omega)));
      w.block(rate, v.u(knot[j]), Matrix32(-0.5 * h * forces[j].torque_d_u));
      w.block(rate, v.alpha(knot[j]), Matrix32(-0.5 * h * forces[j].torque_d_alpha));
      G_sum += (I * Omega).cross(Omega) + forces[j].torque;
    }
    w.block(rate, v.h(), Vector3(-0.5 * G_sum));
    // Velocity.
    const int velocity = row + kCollocationVelocity;
    Vector3 F_sum = Vector3::Zero();
    for (int j = 0; j < 2; ++j) {
      const Matrix3& R = at[j]->R;
      w.diagonal(velocity, v.v(knot[j]), j == 0 ? -m : m, 3);
      w.block(velocity, v.delta(knot[j]), Matrix3(0.5 * h * R * so3::hat(forces[j].force)));
      w.block(velocity, v.u(knot[j]), Matrix32(-0.5 * h * R * forces[j].force_d_u));
      w.block(velocity, v.alpha(knot[j]), Matrix32(-0.5 * h * R * forces[j].force_d_alpha));
      F_sum += R * forces[j].force;
    }
    w.block(velocity, v.h(), Vector3(-0.5 * F_sum - f));
  }
}

void TrajectoryNlp::write_collocation_hessian(const Trajectory& x, std::span<const double> y,
                                              BlockWriter& w) const {
  const HelicopterParameters& vehicle = problem_.vehicle;
  const VariableLayout& v = variables_;
  const Matrix3& I = vehicle.inertia;
  const double h = x.h;
  const int H = v.h();
  auto y3 = [&](int row) { return Vector3(y[row], y[row + 1], y[row + 2]); };
  // Per knot of the segment, the blocks that write_knot_dynamics_hessian writes: (u,
  // alpha) from the rate rows (as RotationHessian), (delta, u, alpha) from the velocity
  // rows (as TranslationHessian).
  RotationHessian r;
  TranslationHessian t;
  for (int k = 0; k < problem_.N; ++k) {
    const int row = rows_.row(RowFamily::dynamics, k);
    const Vector3 l_attitude = y3(row + kCollocationAttitude);
    const Vector3 l_position = y3(row + kCollocationPosition);
    const Vector3 l_rate = y3(row + kCollocationRate);
    const Vector3 l_velocity = y3(row + kCollocationVelocity);
    const ReconstructionHessian c =
        reconstruction_hessian(x.knots[k].R.transpose() * x.knots[k + 1].R, l_attitude);
    w.symmetric(v.delta(k), v.delta(k), c.d_aa);
    w.symmetric(v.delta(k), v.delta(k + 1), c.d_ab);
    w.symmetric(v.delta(k + 1), v.delta(k + 1), c.d_bb);
    const Matrix3 gyroscopic = gyroscopic_hessian(I, l_rate);
    for (int j = 0; j < 2; ++j) {
      const int knot = k + j;
      const Knot& at = x.knots[knot];
      const Vector3& Omega = x.Omega[knot];
      w.symmetric(v.Omega(knot), H, Vector3(-0.5 * l_attitude));
      w.symmetric(v.v(knot), H, Vector3(-0.5 * l_position));
      w.symmetric(v.Omega(knot), v.Omega(knot), Matrix3(-0.5 * h * gyroscopic));
      w.symmetric(v.Omega(knot), H,
                  Vector3(-0.5 * gyroscopic_jacobian(I, Omega).transpose() * l_rate));
      KnotForces forces;
      evaluate_knot_forces(vehicle, at.u, at.alpha, true, forces);
      r.d_control_control[j] = -0.5 * h * torque_hessian(vehicle, at.u, at.alpha, l_rate);
      r.d_control_h[j].head<2>() = -0.5 * forces.torque_d_u.transpose() * l_rate;
      r.d_control_h[j].tail<2>() = -0.5 * forces.torque_d_alpha.transpose() * l_rate;
      world_force_hessian(at, forces, l_velocity, -0.5, h, t.d_knot_knot[j], t.d_knot_h[j]);
      detail::write_knot_dynamics_hessian(w, v, knot, r, t, j);
    }
  }
}

}  // namespace dmoc::planner
