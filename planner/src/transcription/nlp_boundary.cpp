// Exact end velocities (section IV, "Velocity at the boundary"), for DMOC with tau = cay
// or exp (dtau^-1 below is the transcription's): instead of taking the
// first and last segments' average velocities as the given ones, the discrete Legendre
// transform with the half impulses of the midpoint forces (12), f_0^- at t_0 and
// f_{N-1}^+ at t_N:
//   dtau^-1(h Omega_0)^T I Omega_0 - h/4 (T_0 + T_1)                 = I Omega(0)
//   m (p_1 - p_0)/h - h/4 (R_0 V_0 + R_1 V_1) - h/2 f_g              = m v(0)
//   dtau^-1(-h Omega_{N-1})^T I Omega_{N-1} + h/4 (T_{N-1} + T_N)    = I Omega(T)
//   m (p_N - p_{N-1})/h + h/4 (R_{N-1} V_{N-1} + R_N V_N) + h/2 f_g  = m v(T)
// These are the residuals (16) and h (17) of a stage whose middle knot is a virtual one,
// at rest at g_0 (start) or g_N (end) and carrying no force, so the stage derivatives
// are reused exactly: at the start the stage is (g_0, virtual, g_1) with Omega_{-1} = 0,
// at the end (g_{N-1}, virtual, g_N) with Omega_N = 0, and its residuals are minus the
// end's momenta.
// Also the held rows (linear): u_0, alpha_0 at the applied controls, h at duration / N.
#include <algorithm>
#include <array>

#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/transcription/nlp.hpp"
#include "nlp_detail.hpp"

namespace dmoc::planner {

namespace {

// The stage of one end: its real knots `first` and `first + 1`, the virtual knot at the
// end's own knot (first at the start, first + 1 at the end).
struct EndStage {
  Knot rest;  // the virtual knot: no control
  KnotForces first, none, second;
  std::array<const Knot*, 3> knots;
  std::array<const KnotForces*, 3> forces;
  int knot = 0;  // the real knot of index 0 of the stage (index 2 is knot + 1)
  bool final = false;
};

void make_stage(const HelicopterParameters& vehicle, const Trajectory& x, bool final,
                bool with_derivatives, EndStage& s) {
  s.final = final;
  s.knot = final ? x.N - 1 : 0;
  const Knot& a = x.knots[s.knot];
  const Knot& b = x.knots[s.knot + 1];
  const Knot& end = final ? b : a;
  s.rest.R = end.R;
  s.rest.p = end.p;
  s.rest.u.setZero();
  s.rest.alpha.setZero();
  evaluate_knot_forces(vehicle, a.u, a.alpha, with_derivatives, s.first);
  evaluate_knot_forces(vehicle, s.rest.u, s.rest.alpha, with_derivatives, s.none);
  evaluate_knot_forces(vehicle, b.u, b.alpha, with_derivatives, s.second);
  // Force weights (1, 2, 1) of (16)/(17) give T_a + 0 + T_b; positions give p_b - p_a at
  // the start and p_a - p_b at the end.
  s.knots = {&a, &s.rest, &b};
  s.forces = {&s.first, &s.none, &s.second};
}

// The stage's angular rates: (Omega_{-1} = 0, Omega_0) or (Omega_{N-1}, Omega_N = 0).
Vector3 previous_rate(const Trajectory& x, const EndStage& s) {
  return s.final ? x.Omega[x.N - 1] : Vector3::Zero();
}
Vector3 next_rate(const Trajectory& x, const EndStage& s) {
  return s.final ? Vector3::Zero() : x.Omega[0];
}

}  // namespace

void TrajectoryNlp::write_end_velocity_values(const Trajectory& x, bool final,
                                              std::span<double> c) const {
  const ProblemDefinition& P = problem_;
  const BoundaryConditions& bc = P.boundary;
  EndStage s;
  make_stage(P.vehicle, x, final, false, s);
  Vector3 rotation, translation;
  if (P.transcription == Transcription::exponential_dmoc) {
    rotation_residual<Exponential>(P.vehicle.inertia, s.forces, previous_rate(x, s),
                                   next_rate(x, s), x.h, rotation);
  } else {
    rotation_residual<Cayley>(P.vehicle.inertia, s.forces, previous_rate(x, s), next_rate(x, s),
                              x.h, rotation);
  }
  translation_residual(P.vehicle, s.knots, s.forces, x.h, translation);
  translation += 0.5 * x.h * constant_force(P.vehicle);
  if (final) {
    rotation += P.vehicle.inertia * bc.Omega_final;
    translation += P.vehicle.m * bc.velocity_final;
  } else {
    rotation -= P.vehicle.inertia * bc.Omega_initial;
    translation -= P.vehicle.m * bc.velocity_initial;
  }
  const int row =
      rows_.row(final ? RowFamily::final_velocity_exact : RowFamily::initial_velocity_exact);
  for (int i = 0; i < 3; ++i) {
    c[row + i] = rotation[i];
    c[row + 3 + i] = translation[i];
  }
}

void TrajectoryNlp::write_end_velocity_jacobian(const Trajectory& x, bool final,
                                                BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  EndStage s;
  make_stage(P.vehicle, x, final, true, s);
  Vector3 residual;
  RotationJacobian r;
  if (P.transcription == Transcription::exponential_dmoc) {
    rotation_residual<Exponential>(P.vehicle.inertia, s.forces, previous_rate(x, s),
                                   next_rate(x, s), x.h, residual, &r);
  } else {
    rotation_residual<Cayley>(P.vehicle.inertia, s.forces, previous_rate(x, s), next_rate(x, s),
                              x.h, residual, &r);
  }
  TranslationJacobian t;
  translation_residual(P.vehicle, s.knots, s.forces, x.h, residual, &t);
  const int rotation =
      rows_.row(final ? RowFamily::final_velocity_exact : RowFamily::initial_velocity_exact);
  const int translation = rotation + 3;
  const int a = s.knot, b = s.knot + 1;
  w.block(rotation, final ? v.Omega(a) : v.Omega(0), final ? r.d_Omega_previous : r.d_Omega);
  w.block(rotation, v.h(), r.d_h);
  // The virtual knot sits on g_a at the start, on g_b at the end.
  w.diagonal(translation, v.p(a), t.d_p[0] + (final ? 0.0 : t.d_p[1]), 3);
  w.diagonal(translation, v.p(b), t.d_p[2] + (final ? t.d_p[1] : 0.0), 3);
  w.block(translation, v.h(), Vector3(t.d_h + 0.5 * constant_force(P.vehicle)));
  for (int j : {0, 2}) {
    const int knot = j == 0 ? a : b;
    w.block(rotation, v.u(knot), r.d_u[j]);
    w.block(rotation, v.alpha(knot), r.d_alpha[j]);
    w.block(translation, v.delta(knot), t.d_R[j]);
    w.block(translation, v.u(knot), t.d_u[j]);
    w.block(translation, v.alpha(knot), t.d_alpha[j]);
  }
}

void TrajectoryNlp::write_end_velocity_hessian(const Trajectory& x, bool final,
                                               std::span<const double> y, BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  const int H = v.h();
  EndStage s;
  make_stage(P.vehicle, x, final, false, s);
  const int rotation =
      rows_.row(final ? RowFamily::final_velocity_exact : RowFamily::initial_velocity_exact);
  const int translation = rotation + 3;
  const Vector3 lr(y[rotation], y[rotation + 1], y[rotation + 2]);
  const Vector3 lt(y[translation], y[translation + 1], y[translation + 2]);
  RotationHessian r;
  if (P.transcription == Transcription::exponential_dmoc)
    rotation_hessian<Exponential>(P.vehicle, s.knots, previous_rate(x, s), next_rate(x, s), x.h, lr,
                                  r);
  else
    rotation_hessian<Cayley>(P.vehicle, s.knots, previous_rate(x, s), next_rate(x, s), x.h, lr, r);
  TranslationHessian t;
  translation_hessian(P.vehicle, s.knots, x.h, lt, t);
  const int a = s.knot, b = s.knot + 1;
  if (final) {
    w.symmetric(v.Omega(a), v.Omega(a), r.d_Omega_previous_Omega_previous);
    w.symmetric(v.Omega(a), H, r.d_Omega_previous_h);
  } else {
    w.symmetric(v.Omega(0), v.Omega(0), r.d_Omega_Omega);
    w.symmetric(v.Omega(0), H, r.d_Omega_h);
  }
  w.symmetric(H, H, Eigen::Matrix<double, 1, 1>(r.d_h_h + t.d_h_h));
  w.symmetric(v.p(a), H, (t.d_p_h[0] + (final ? 0.0 : t.d_p_h[1])) * lt);
  w.symmetric(v.p(b), H, (t.d_p_h[2] + (final ? t.d_p_h[1] : 0.0)) * lt);
  for (int j : {0, 2})
    detail::write_knot_dynamics_hessian(w, v, j == 0 ? a : b, r, t, j);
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
  if (!rows_.has(RowFamily::held_controls) && !rows_.has(RowFamily::held_duration)) return;
  double values[5];
  held_values(values);
  if (rows_.has(RowFamily::held_controls)) {
    const int row = rows_.row(RowFamily::held_controls);
    c[row] = x.knots[0].u[0] - values[0];
    c[row + 1] = x.knots[0].u[1] - values[1];
    c[row + 2] = x.knots[0].alpha[0] - values[2];
    c[row + 3] = x.knots[0].alpha[1] - values[3];
  }
  if (rows_.has(RowFamily::held_duration)) c[rows_.row(RowFamily::held_duration)] = x.h - values[4];
}

void TrajectoryNlp::write_held_jacobian(BlockWriter& w) const {
  if (rows_.has(RowFamily::held_controls)) {
    const int row = rows_.row(RowFamily::held_controls);
    w.diagonal(row, variables_.u(0), 1.0, 2);
    w.diagonal(row + 2, variables_.alpha(0), 1.0, 2);
  }
  if (rows_.has(RowFamily::held_duration))
    w.scalar(rows_.row(RowFamily::held_duration), variables_.h(), 1.0);
}

}  // namespace dmoc::planner
