// Clearance of one body sphere (section V): H = phi(c) - r - d_s with c the sphere's centre
// in the world, phi the signed distance field. At a knot c = p_k + R_k b; at a segment
// midpoint, the configuration g_k cay(h Omega_k / 2) with the translation averaged:
// c = (p_k + p_{k+1})/2 + R_k cay(h Omega_k / 2) b. Value, gradient and exact Hessian
// (through the field's Hessian and the curvature of R cay(delta) cay(x) b).
#pragma once

#include "dmoc/planner/map/distance_field.hpp"

namespace dmoc::planner {

/// Derivatives over z = (delta_k, p_k, p_{k+1}, Omega_k, h) (13); the knot form uses only
/// the first six entries.
struct ClearanceDerivatives {
  double value = 0.0;
  Eigen::Matrix<double, 13, 1> gradient;
  Eigen::Matrix<double, 13, 13> hessian;
};

/// phi(p + R b) - radius - safety.
void knot_clearance(const SignedDistanceField& field, const Matrix3& R, const Vector3& p,
                    const Vector3& b, double radius, double safety, bool with_hessian,
                    ClearanceDerivatives& out);

/// phi((p_k + p_next)/2 + R_k cay(h Omega / 2) b) - radius - safety.
void midpoint_clearance(const SignedDistanceField& field, const Matrix3& R_k, const Vector3& p_k,
                        const Vector3& p_next, const Vector3& Omega, double h, const Vector3& b,
                        double radius, double safety, bool with_hessian, ClearanceDerivatives& out);

}  // namespace dmoc::planner
