// The difference map tau : so(3) -> SO(3) of the discrete LDAP principle, eq. (9)-(12),
// as a policy type. The discrete equations are written once against this interface and
// instantiated for the Cayley map (eqs. 14-16, the default) and the exponential map
// (eq. 13), so the two can be compared.
#pragma once

#include "dmoc/core/so3.hpp"

namespace dmoc {

/// tau = cay.
struct Cayley {
  static constexpr const char* name = "cayley";

  static Matrix3 tau(const Vector3& x) { return so3::cay(x); }
  /// tau^-1(Q); non-finite at rotations by pi (1 + tr Q = 0).
  static Vector3 tau_inverse(const Matrix3& Q) { return so3::cay_inverse(Q); }
  /// How close Q is to the edge of tau^-1's domain: 1 + tr Q (0 at a half turn).
  static double domain_margin(const Matrix3& Q) { return 1.0 + Q.trace(); }
  static Matrix3 dtau(const Vector3& x) { return so3::dcay(x); }
  static Matrix3 dtau_inverse(const Vector3& x) { return so3::dcay_inverse(x); }

  /// dcay^-1(x)^T y = y + x x y/2 + (x.y) x/4: the discrete momentum of eq. (12).
  /// d_x: its derivative in x.
  static Vector3 dtau_inverse_transpose_times(const Vector3& x, const Vector3& y,
                                              Matrix3* d_x = nullptr) {
    const double xy = x.dot(y);
    if (d_x) {
      *d_x = -0.5 * so3::hat(y) + 0.25 * (xy * Matrix3::Identity() + x * y.transpose());
    }
    return y + 0.5 * x.cross(y) + 0.25 * xy * x;
  }
};

/// tau = exp.
struct Exponential {
  static constexpr const char* name = "exponential";

  static Matrix3 tau(const Vector3& x) { return so3::exp(x); }
  static Vector3 tau_inverse(const Matrix3& Q) { return so3::log(Q); }
  /// 1 + tr Q as for Cayley: log is defined up to pi but is not smooth there.
  static double domain_margin(const Matrix3& Q) { return 1.0 + Q.trace(); }
  static Matrix3 dtau(const Vector3& x) { return so3::dexp(x); }
  static Matrix3 dtau_inverse(const Vector3& x) { return so3::dexp_inverse(x); }

  /// dexp^-1(x)^T y = y + x x y/2 + D(|x|) x x (x x y), D as in so3::dexp_inverse.
  static Vector3 dtau_inverse_transpose_times(const Vector3& x, const Vector3& y,
                                              Matrix3* d_x = nullptr) {
    const so3::detail::ExpInverseCoefficients k =
        so3::detail::exp_inverse_coefficients(x.squaredNorm());
    const double xy = x.dot(y);
    const Vector3 xxy = xy * x - x.squaredNorm() * y;  // x x (x x y)
    if (d_x) {
      // d/dx [x x (x x y)] = (x.y) I + x y^T - 2 y x^T; dD/dx = D'(t)/t x^T = E x^T.
      *d_x = -0.5 * so3::hat(y) +
             k.d * (xy * Matrix3::Identity() + x * y.transpose() - 2.0 * y * x.transpose()) +
             k.e * xxy * x.transpose();
    }
    return y + 0.5 * x.cross(y) + k.d * xxy;
  }
};

}  // namespace dmoc
