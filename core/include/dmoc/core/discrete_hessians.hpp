// Hand-derived second derivatives of the multiplier-weighted residuals lambda . r of
// eqs. (10), (16) and h (17) for tau = cay (and for (10), (16) with tau = exp), as used by the
// exact Hessian of the Lagrangian of problem (18). Rotations are perturbed on the right, R
// cay(delta), and the Hessians are those of the pulled-back functions at delta = 0 (they include
// the second order term delta^ delta^ / 2 of cay).
#pragma once

#include <array>

#include "dmoc/core/discrete_dynamics.hpp"

namespace dmoc {

using Matrix4 = Eigen::Matrix<double, 4, 4>;
using Vector4 = Eigen::Matrix<double, 4, 1>;
using Matrix7 = Eigen::Matrix<double, 7, 7>;
using Vector7 = Eigen::Matrix<double, 7, 1>;

/// Hessian of lambda . tau^-1(cay(-a) Q cay(b)) in (a, b) at 0: the reconstruction (10)
/// with a = delta_k, b = delta_{k+1}; also the boundary condition cay^-1(R_ref^T R) (d_bb).
/// tau = cay (default) or exp (cay and exp agree to second order, so the perturbation
/// by cay is the same).
struct ReconstructionHessian {
  Matrix3 d_aa;
  Matrix3 d_ab;  ///< rows a, columns b
  Matrix3 d_bb;
};
template <class Map = Cayley>
ReconstructionHessian reconstruction_hessian(const Matrix3& Q, const Vector3& lambda);

/// Hessian of mu^T cay(delta) v in delta at 0: sym(mu v^T) - (mu . v) I.
/// (Its gradient is v x mu.)
inline Matrix3 rotated_vector_hessian(const Vector3& mu, const Vector3& v) {
  return 0.5 * (mu * v.transpose() + v * mu.transpose()) - mu.dot(v) * Matrix3::Identity();
}

/// Hessians of lambda . F_Omega(alpha) u and lambda . F_V(alpha) u over (u_c, u_psi,
/// alpha_p, alpha_r).
Matrix4 torque_hessian(const HelicopterParameters& parameters, const Vector2& u,
                       const Vector2& alpha, const Vector3& lambda);
Matrix4 force_hessian(const Vector2& u, const Vector2& alpha, const Vector3& lambda);

/// Hessian of lambda . r_rotation (eq. 16) over Omega_{k-1}, Omega_k, h and, per knot
/// j = k-1, k, k+1, (u_j, alpha_j). Omega_{k-1} and Omega_k do not mix.
struct RotationHessian {
  Matrix3 d_Omega_previous_Omega_previous;
  Matrix3 d_Omega_Omega;
  Vector3 d_Omega_previous_h;
  Vector3 d_Omega_h;
  double d_h_h;
  std::array<Matrix4, 3> d_control_control;  ///< (u, alpha) x (u, alpha) at knot j
  std::array<Vector4, 3> d_control_h;
};
template <class Map = Cayley>
void rotation_hessian(const HelicopterParameters& parameters,
                      const std::array<const Knot*, 3>& knots, const Vector3& Omega_previous,
                      const Vector3& Omega, double h, const Vector3& lambda,
                      RotationHessian& hessian);

/// Hessian of lambda . r_translation (h eq. 17) over, per knot j, (delta_j, u_j, alpha_j)
/// (7 x 7, no coupling between knots), p_j x h, and h x h.
struct TranslationHessian {
  std::array<Matrix7, 3> d_knot_knot;  ///< (delta, u, alpha) at knot j
  std::array<Vector7, 3> d_knot_h;
  std::array<double, 3> d_p_h;  ///< the p_j x h block is d_p_h[j] * lambda
  double d_h_h;
};
void translation_hessian(const HelicopterParameters& parameters,
                         const std::array<const Knot*, 3>& knots, double h, const Vector3& lambda,
                         TranslationHessian& hessian);

/// w h lambda . R cay(delta) F_V(alpha) u, the world force of one knot weighted by w h:
/// its Hessian over (delta, u, alpha) at delta = 0, and the column of those times h
/// (w times the gradient). Used by (17) (w = -weight/4) and by trapezoidal collocation.
void world_force_hessian(const Knot& knot, const KnotForces& forces, const Vector3& lambda,
                         double w, double h, Matrix7& d_knot_knot, Vector7& d_knot_h);

}  // namespace dmoc
