// Exact initial velocities (section IV, "Velocity at the boundary"): instead of taking
// Omega_0 and (p_1 - p_0)/h as the measured velocities, the discrete Legendre transform
// at t_0 with the half impulses f_0^- of the midpoint forces (12):
//   dtau^-1(h Omega_0)^T I Omega_0 - h/4 (T_0 + T_1)          = I Omega(0)
//   m (p_1 - p_0)/h - h/4 (R_0 V_0 + R_1 V_1) - h/2 f_g       = m v(0)
// These are the residuals (16) and h (17) at k = 0 with a virtual knot -1 that coincides
// with g_0, is at rest and carries no force, so the stage derivatives are reused exactly.
// Also the held rows (linear): u_0, alpha_0 at the applied controls, h at duration / N.
#include <algorithm>
#include <array>

#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/nlp.hpp"
#include "nlp_detail.hpp"

namespace dmoc::planner {

namespace {

constexpr int kRotationRow = 6, kTranslationRow = 9;

struct InitialStage {
  Knot rest;  // the virtual knot: g_0, no control
  KnotForces first, none, second;
  std::array<const Knot*, 3> knots;
  std::array<const KnotForces*, 3> forces;
};

void make_stage(const HelicopterParameters& vehicle, const Trajectory& x, bool with_derivatives,
                InitialStage& s) {
  s.rest.R = x.knots[0].R;
  s.rest.p = x.knots[0].p;
  s.rest.u.setZero();
  s.rest.alpha.setZero();
  evaluate_knot_forces(vehicle, x.knots[0].u, x.knots[0].alpha, with_derivatives, s.first);
  evaluate_knot_forces(vehicle, s.rest.u, s.rest.alpha, with_derivatives, s.none);
  evaluate_knot_forces(vehicle, x.knots[1].u, x.knots[1].alpha, with_derivatives, s.second);
  // Force weights (1, 2, 1) of (16)/(17) give T_0 + 0 + T_1; positions give p_1 - p_0.
  s.knots = {&x.knots[0], &s.rest, &x.knots[1]};
  s.forces = {&s.first, &s.none, &s.second};
}

}  // namespace

void TrajectoryNlp::write_initial_velocity_values(const Trajectory& x, std::span<double> c) const {
  const ProblemDefinition& P = problem_;
  InitialStage s;
  make_stage(P.vehicle, x, false, s);
  Vector3 rotation, translation;
  rotation_residual<Cayley>(P.vehicle.inertia, s.forces, Vector3::Zero(), x.Omega[0], x.h,
                            rotation);
  translation_residual(P.vehicle, s.knots, s.forces, x.h, translation);
  rotation -= P.vehicle.inertia * P.boundary.Omega_initial;
  translation += 0.5 * x.h * constant_force(P.vehicle) - P.vehicle.m * P.boundary.velocity_initial;
  for (int i = 0; i < 3; ++i) {
    c[kRotationRow + i] = rotation[i];
    c[kTranslationRow + i] = translation[i];
  }
}

void TrajectoryNlp::write_initial_velocity_jacobian(const Trajectory& x, BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  InitialStage s;
  make_stage(P.vehicle, x, true, s);
  Vector3 residual;
  RotationJacobian r;
  rotation_residual<Cayley>(P.vehicle.inertia, s.forces, Vector3::Zero(), x.Omega[0], x.h, residual,
                            &r);
  TranslationJacobian t;
  translation_residual(P.vehicle, s.knots, s.forces, x.h, residual, &t);
  w.block(kRotationRow, v.Omega(0), r.d_Omega);
  w.block(kRotationRow, v.h(), r.d_h);
  w.diagonal(kTranslationRow, v.p(0), t.d_p[0] + t.d_p[1], 3);
  w.diagonal(kTranslationRow, v.p(1), t.d_p[2], 3);
  w.block(kTranslationRow, v.h(), Vector3(t.d_h + 0.5 * constant_force(P.vehicle)));
  for (int j : {0, 2}) {
    const int knot = j / 2;
    w.block(kRotationRow, v.u(knot), r.d_u[j]);
    w.block(kRotationRow, v.alpha(knot), r.d_alpha[j]);
    w.block(kTranslationRow, v.delta(knot), t.d_R[j]);
    w.block(kTranslationRow, v.u(knot), t.d_u[j]);
    w.block(kTranslationRow, v.alpha(knot), t.d_alpha[j]);
  }
}

void TrajectoryNlp::write_initial_velocity_hessian(const Trajectory& x, std::span<const double> y,
                                                   BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  const int H = v.h();
  InitialStage s;
  make_stage(P.vehicle, x, false, s);
  const Vector3 lr(y[kRotationRow], y[kRotationRow + 1], y[kRotationRow + 2]);
  const Vector3 lt(y[kTranslationRow], y[kTranslationRow + 1], y[kTranslationRow + 2]);
  RotationHessian r;
  rotation_hessian(P.vehicle, s.knots, Vector3::Zero(), x.Omega[0], x.h, lr, r);
  TranslationHessian t;
  translation_hessian(P.vehicle, s.knots, x.h, lt, t);
  w.symmetric(v.Omega(0), v.Omega(0), r.d_Omega_Omega);
  w.symmetric(v.Omega(0), H, r.d_Omega_h);
  w.symmetric(H, H, Eigen::Matrix<double, 1, 1>(r.d_h_h + t.d_h_h));
  w.symmetric(v.p(0), H, (t.d_p_h[0] + t.d_p_h[1]) * lt);
  w.symmetric(v.p(1), H, t.d_p_h[2] * lt);
  for (int j : {0, 2})
    detail::write_knot_dynamics_hessian(w, v, j / 2, r, t, j);
}

void TrajectoryNlp::held_values(double values[5]) const {
  // Strictly inside the bounds, where the barrier is defined.
  const BoundaryConditions& bc = problem_.boundary;
  const int index[4] = {variables_.u(0), variables_.u(0) + 1, variables_.alpha(0),
                        variables_.alpha(0) + 1};
  const double wanted[4] = {bc.u_initial[0], bc.u_initial[1], bc.alpha_initial[0],
                            bc.alpha_initial[1]};
  for (int i = 0; i < 4; ++i) {
    values[i] = std::clamp(wanted[i], lower_[index[i]] + kInitialControlPlay,
                           upper_[index[i]] - kInitialControlPlay);
  }
  const int h = variables_.h();
  const double play = 1e-6 * (upper_[h] - lower_[h]);
  values[4] = std::clamp(problem_.duration / problem_.N, lower_[h] + play, upper_[h] - play);
}

void TrajectoryNlp::write_held_values(const Trajectory& x, std::span<double> c) const {
  if (constraints_.held_rows == 0) return;
  double values[5];
  held_values(values);
  int row = constraints_.held();
  if (problem_.boundary.fix_initial_controls) {
    c[row++] = x.knots[0].u[0] - values[0];
    c[row++] = x.knots[0].u[1] - values[1];
    c[row++] = x.knots[0].alpha[0] - values[2];
    c[row++] = x.knots[0].alpha[1] - values[3];
  }
  if (problem_.hold_duration) c[row] = x.h - values[4];
}

void TrajectoryNlp::write_held_jacobian(BlockWriter& w) const {
  int row = constraints_.held();
  if (problem_.boundary.fix_initial_controls) {
    w.diagonal(row, variables_.u(0), 1.0, 2);
    w.diagonal(row + 2, variables_.alpha(0), 1.0, 2);
    row += 4;
  }
  if (problem_.hold_duration) w.scalar(row, variables_.h(), 1.0);
}

}  // namespace dmoc::planner
