// Helpers shared by the NLP's translation units (not installed).
#pragma once

#include <cmath>

#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/transcription/nlp.hpp"

namespace dmoc::planner::detail {

inline const Vector3 kE3 = Vector3::UnitZ();

inline void put3(std::span<double> out, int row, const Vector3& v) {
  out[row] = v[0];
  out[row + 1] = v[1];
  out[row + 2] = v[2];
}

// d/dOmega (I Omega x Omega) = hat(I Omega) - hat(Omega) I.
inline Matrix3 gyroscopic_jacobian(const Matrix3& I, const Vector3& Omega) {
  return so3::hat(I * Omega) - so3::hat(Omega) * I;
}
// Hessian of lambda . (I Omega x Omega) = -Omega^T I hat(lambda) Omega in Omega.
inline Matrix3 gyroscopic_hessian(const Matrix3& I, const Vector3& lambda) {
  return so3::hat(lambda) * I - I * so3::hat(lambda);
}

// The effort's quadrature weights c_k: the trapezoid's 1/2, 1, ..., 1, 1/2, or Simpson's
// 1/3, 4/3, 2/3, ..., 4/3, 1/3 for Hermite-Simpson (the quadrature of its dynamics).
inline double quadrature_weight(int k, int N, Transcription transcription) {
  if (transcription == Transcription::hermite_simpson)
    return (k == 0 || k == N) ? 1.0 / 3.0 : k % 2 == 1 ? 4.0 / 3.0 : 2.0 / 3.0;
  return (k == 0 || k == N) ? 0.5 : 1.0;
}

// Gradient and Hessian of the floor height a sin(fx x) cos(fy y) + offset.
struct FloorDerivatives {
  Vector2 gradient;
  Eigen::Matrix2d hessian;
};
inline FloorDerivatives floor_derivatives(const AnalyticFloor& floor, double x, double y) {
  const double a = floor.amplitude, fx = floor.frequency_x, fy = floor.frequency_y;
  const double sx = std::sin(fx * x), cx = std::cos(fx * x);
  const double sy = std::sin(fy * y), cy = std::cos(fy * y);
  FloorDerivatives d;
  d.gradient = Vector2(a * fx * cx * cy, -a * fy * sx * sy);
  d.hessian << -a * fx * fx * sx * cy, -a * fx * fy * cx * sy, -a * fx * fy * cx * sy,
      -a * fy * fy * sx * cy;
  return d;
}

// The flight envelope's cost term, gradient (added) and sigma-weighted Hessian
// (nlp_envelope.cpp).
double envelope_cost(const ProblemDefinition& P, const Trajectory& x);
void add_envelope_gradient(const ProblemDefinition& P, const VariableLayout& v, const Trajectory& x,
                           std::span<double> gradient);
void write_envelope_hessian(const ProblemDefinition& P, const VariableLayout& v,
                            const Trajectory& x, double sigma, BlockWriter& w);

// The path reference's cost terms, gradient (added) and sigma-weighted Hessian
// (nlp_reference.cpp).
double reference_cost(const ProblemDefinition& P, const Trajectory& x);
void add_reference_gradient(const ProblemDefinition& P, const VariableLayout& v,
                            const Trajectory& x, std::span<double> gradient);
void write_reference_hessian(const ProblemDefinition& P, const VariableLayout& v,
                             const Trajectory& x, double sigma, BlockWriter& w);

// The per-knot blocks of the dynamics Hessian at knot `knot` (entry j of a stage's
// rotation and translation Hessians): (u, alpha) and (delta, u, alpha) squares and their
// h columns.
inline void write_knot_dynamics_hessian(BlockWriter& w, const VariableLayout& v, int knot,
                                        const RotationHessian& r, const TranslationHessian& t,
                                        int j) {
  const int H = v.h();
  w.symmetric(v.u(knot), v.u(knot), r.d_control_control[j]);  // (u, alpha) contiguous
  w.symmetric(v.u(knot), H, r.d_control_h[j]);
  const Matrix7& K = t.d_knot_knot[j];
  w.symmetric(v.delta(knot), v.delta(knot), K.topLeftCorner<3, 3>());
  w.symmetric(v.delta(knot), v.u(knot), K.topRightCorner<3, 4>());
  w.symmetric(v.u(knot), v.u(knot), K.bottomRightCorner<4, 4>());
  w.symmetric(v.delta(knot), H, t.d_knot_h[j].head<3>());
  w.symmetric(v.u(knot), H, t.d_knot_h[j].tail<4>());
}

}  // namespace dmoc::planner::detail
