// The discrete LDAP equations of the helicopter, eqs. (10), (12)/(16) and (17), as
// residuals of neighbouring knots, with hand-derived Jacobians.
//
// Rotations are perturbed on the right, R <- R cay(delta); every d_R block below is the
// derivative in delta at delta = 0 (identical for any tau with tau'(0) = I).
// Residuals, all in momentum units per step:
//   reconstruction (10):  tau^-1(R_k^T R_{k+1}) - h Omega_k                 (k = 0..N-1)
//   rotation (12), (16):  dtau^-1(h Omega_k)^T I Omega_k
//                         - dtau^-1(-h Omega_{k-1})^T I Omega_{k-1}
//                         - h/4 (T_{k-1} + 2 T_k + T_{k+1}),  T_j = F_Omega(alpha_j) u_j
//   translation (17) * h: m (p_{k+1} - 2 p_k + p_{k-1}) / h
//                         - h/4 (R_{k-1} V_{k-1} + 2 R_k V_k + R_{k+1} V_{k+1}) - h f_g,
//                         V_j = F_V(alpha_j) u_j                            (k = 1..N-1)
// Eq. (17) is multiplied by h so that it is an impulse balance like (16).
#pragma once

#include <array>

#include "dmoc/core/group_map.hpp"
#include "dmoc/core/helicopter.hpp"
#include "dmoc/core/status.hpp"

namespace dmoc {

/// One knot of the discrete trajectory: g_k = (R_k, p_k), controls u_k, blade angles alpha_k.
struct Knot {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
  Vector2 u = Vector2::Zero();      ///< (u_c, u_psi)
  Vector2 alpha = Vector2::Zero();  ///< (alpha_p, alpha_r)
};

/// Relative rotations with 1 + tr(R_k^T R_{k+1}) below this are reported as singular.
inline constexpr double kMinimumDomainMargin = 1e-8;

struct ReconstructionJacobian {
  Matrix3 d_R_k;     ///< -dtau^-1(x), x = tau^-1(R_k^T R_{k+1})
  Matrix3 d_R_next;  ///< dtau^-1(-x)
  double d_Omega;    ///< the block is d_Omega * I (= -h)
  Vector3 d_h;       ///< -Omega_k
};

/// Eq. (10). Errors: non_finite_input, invalid_time_step, singular_rotation.
template <class Map>
Status reconstruction_residual(const Matrix3& R_k, const Matrix3& R_next, const Vector3& Omega,
                               double h, Vector3& residual,
                               ReconstructionJacobian* jacobian = nullptr);

/// Blocks of the rotational residual at knot k; index 0, 1, 2 = knots k-1, k, k+1.
struct RotationJacobian {
  Matrix3 d_Omega_previous;
  Matrix3 d_Omega;
  std::array<Matrix32, 3> d_u;
  std::array<Matrix32, 3> d_alpha;
  Vector3 d_h;
};

/// Blocks of the translational residual at knot k; index 0, 1, 2 = knots k-1, k, k+1.
struct TranslationJacobian {
  std::array<double, 3> d_p;  ///< each block is d_p[j] * I
  std::array<Matrix3, 3> d_R;
  std::array<Matrix32, 3> d_u;
  std::array<Matrix32, 3> d_alpha;
  Vector3 d_h;
};

/// Eq. (16) (or its exponential-map form) from precomputed knot forces.
template <class Map>
void rotation_residual(const Matrix3& inertia, const std::array<const KnotForces*, 3>& forces,
                       const Vector3& Omega_previous, const Vector3& Omega, double h,
                       Vector3& residual, RotationJacobian* jacobian = nullptr);

/// h times eq. (17) from precomputed knot forces.
void translation_residual(const HelicopterParameters& parameters,
                          const std::array<const Knot*, 3>& knots,
                          const std::array<const KnotForces*, 3>& forces, double h,
                          Vector3& residual, TranslationJacobian* jacobian = nullptr);

/// The three residuals of one stage k (1 <= k <= N-1): reconstruction of segment k,
/// rotation and translation at knot k.
struct StageResiduals {
  Vector3 reconstruction;
  Vector3 rotation;
  Vector3 translation;
};

struct StageJacobians {
  ReconstructionJacobian reconstruction;
  RotationJacobian rotation;
  TranslationJacobian translation;
};

/// Evaluates one stage from knots k-1, k, k+1 and Omega_{k-1}, Omega_k. All inputs are
/// checked: non-finite values give non_finite_input, h <= 0 invalid_time_step, a relative
/// rotation at the edge of the map's domain singular_rotation. Allocation-free.
template <class Map>
Status evaluate_stage(const HelicopterParameters& parameters, const Knot& previous,
                      const Knot& current, const Knot& next, const Vector3& Omega_previous,
                      const Vector3& Omega, double h, StageResiduals& residuals,
                      StageJacobians* jacobians = nullptr);

/// The discrete spatial angular momentum R_k dtau^-1(h Omega_k)^T I Omega_k, conserved
/// by eq. (12) without forces.
template <class Map>
Vector3 discrete_spatial_momentum(const Matrix3& inertia, const Matrix3& R, const Vector3& Omega,
                                  double h) {
  return R * Map::dtau_inverse_transpose_times(h * Omega, inertia * Omega);
}

bool all_finite(const Knot& knot);

}  // namespace dmoc
