// SO(3) maps of the paper, section II-B and eqs. (13)-(14), in closed form.
//
// Conventions: vectors in R^3 stand for elements of so(3) through hat(); tangents are
// right-trivialized as in the paper, D tau(x) . y = (dtau(x) y)^ tau(x), so a
// perturbation of a group element Q is written cay(delta) Q (left) or Q cay(delta) (right)
// where said. Every function is pure and allocation-free; optional Jacobian outputs
// are filled when the pointer is not null.
#pragma once

#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dmoc {

using Vector2 = Eigen::Matrix<double, 2, 1>;
using Vector3 = Eigen::Matrix<double, 3, 1>;
using Matrix3 = Eigen::Matrix<double, 3, 3>;
using Matrix32 = Eigen::Matrix<double, 3, 2>;

namespace so3 {

/// v^ : R^3 -> so(3), the skew matrix with v^ w = v x w.
inline Matrix3 hat(const Vector3& v) {
  Matrix3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// vee(M) = (M32, M13, M21): the inverse of hat on skew matrices.
inline Vector3 vee(const Matrix3& m) {
  return Vector3(m(2, 1), m(0, 2), m(1, 0));
}

/// vee(M - M^T), without forming the difference.
inline Vector3 vee_of_skew_part(const Matrix3& m) {
  return Vector3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

/// dcay(x) = 4/(4+|x|^2) (I + x^/2), the right-trivialized tangent of cay, eq. (14).
inline Matrix3 dcay(const Vector3& x) {
  return (4.0 / (4.0 + x.squaredNorm())) * (Matrix3::Identity() + 0.5 * hat(x));
}

/// dcay^-1(x) = I - x^/2 + x x^T/4, eq. (14).
inline Matrix3 dcay_inverse(const Vector3& x) {
  return Matrix3::Identity() - 0.5 * hat(x) + 0.25 * x * x.transpose();
}

/// cay(x) = (I - x^/2)^-1 (I + x^/2) = I + 4/(4+|x|^2) (x^ + x^ x^/2).
/// jacobian: dcay(x), so that cay(x + d) ~ cay(dcay(x) d) cay(x).
inline Matrix3 cay(const Vector3& x, Matrix3* jacobian = nullptr) {
  const Matrix3 x_hat = hat(x);
  const double scale = 4.0 / (4.0 + x.squaredNorm());
  if (jacobian) *jacobian = scale * (Matrix3::Identity() + 0.5 * x_hat);
  return Matrix3::Identity() + scale * (x_hat + 0.5 * x_hat * x_hat);
}

/// cay^-1(Q) = 2/(1 + tr Q) vee(Q - Q^T). Defined for rotations by less than pi; at
/// 1 + tr Q = 0 it returns non-finite values, which callers check (see discrete_dynamics).
/// jacobian: dcay^-1(cay^-1(Q)), so that cay^-1(cay(d) Q) ~ cay^-1(Q) + jacobian d.
inline Vector3 cay_inverse(const Matrix3& Q, Matrix3* jacobian = nullptr) {
  const Vector3 x = (2.0 / (1.0 + Q.trace())) * vee_of_skew_part(Q);
  if (jacobian) *jacobian = dcay_inverse(x);
  return x;
}

namespace detail {

// Coefficients of exp and dexp, each in a form without cancellation or with a series
// below the threshold where the closed form loses digits.
struct ExpCoefficients {
  double a;  // sin(t)/t
  double b;  // (1 - cos t)/t^2
  double c;  // (t - sin t)/t^3
};

inline ExpCoefficients exp_coefficients(double theta_squared) {
  const double t2 = theta_squared;
  ExpCoefficients k;
  if (t2 < 1e-4) {  // theta < 1e-2: series to the theta^8 term, truncation < 1e-20.
    k.a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0)));
    k.b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0 * (1.0 - t2 / 90.0)));
    k.c = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0 * (1.0 - t2 / 110.0)));
    return k;
  }
  const double theta = std::sqrt(t2);
  const double s = std::sin(theta);
  const double half_sin = std::sin(0.5 * theta);
  k.a = s / theta;
  k.b = 2.0 * half_sin * half_sin / t2;
  k.c = (theta - s) / (t2 * theta);
  return k;
}

// D(t) = 1/t^2 - cot(t/2)/(2t), the coefficient of x^ x^ in dexp^-1(x), and
// E(t) = D'(t)/t, needed by its derivative. Series below t = 0.1 (from the series of cot).
struct ExpInverseCoefficients {
  double d;
  double e;
};

inline ExpInverseCoefficients exp_inverse_coefficients(double theta_squared) {
  const double t2 = theta_squared;
  ExpInverseCoefficients k;
  if (t2 < 1e-2) {
    k.d = 1.0 / 12.0 +
          t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)));
    k.e = 1.0 / 360.0 + t2 * (1.0 / 7560.0 + t2 * (1.0 / 201600.0 + t2 / 5987520.0));
    return k;
  }
  const double theta = std::sqrt(t2);
  const double half = 0.5 * theta;
  const double cot_half = std::cos(half) / std::sin(half);
  const double sin_half = std::sin(half);
  k.d = 1.0 / t2 - cot_half / (2.0 * theta);
  k.e = -2.0 / (t2 * t2) + 1.0 / (4.0 * t2 * sin_half * sin_half) + cot_half / (2.0 * t2 * theta);
  return k;
}

}  // namespace detail

/// dexp(x) = I + (1 - cos t)/t^2 x^ + (t - sin t)/t^3 x^ x^, t = |x|: eq. (13) summed.
inline Matrix3 dexp(const Vector3& x) {
  const detail::ExpCoefficients k = detail::exp_coefficients(x.squaredNorm());
  const Matrix3 x_hat = hat(x);
  return Matrix3::Identity() + k.b * x_hat + k.c * x_hat * x_hat;
}

/// dexp^-1(x) = I - x^/2 + (1/t^2 - cot(t/2)/(2t)) x^ x^: eq. (13) summed, |x| < 2 pi.
inline Matrix3 dexp_inverse(const Vector3& x) {
  const detail::ExpInverseCoefficients k = detail::exp_inverse_coefficients(x.squaredNorm());
  const Matrix3 x_hat = hat(x);
  return Matrix3::Identity() - 0.5 * x_hat + k.d * x_hat * x_hat;
}

/// exp(x) = I + sin t/t x^ + (1 - cos t)/t^2 x^ x^ (Rodrigues). jacobian: dexp(x).
inline Matrix3 exp(const Vector3& x, Matrix3* jacobian = nullptr) {
  const detail::ExpCoefficients k = detail::exp_coefficients(x.squaredNorm());
  const Matrix3 x_hat = hat(x);
  const Matrix3 x_hat2 = x_hat * x_hat;
  if (jacobian) *jacobian = Matrix3::Identity() + k.b * x_hat + k.c * x_hat2;
  return Matrix3::Identity() + k.a * x_hat + k.b * x_hat2;
}

/// log(R), the rotation vector of angle in [0, pi]. Near pi the axis comes from the
/// symmetric part of R, which stays accurate where the skew part vanishes.
/// jacobian: dexp^-1(log(R)).
inline Vector3 log(const Matrix3& R, Matrix3* jacobian = nullptr) {
  const Vector3 s = 0.5 * vee_of_skew_part(R);  // sin(t) a
  const double c = 0.5 * (R.trace() - 1.0);     // cos(t)
  const double s_norm = s.norm();
  const double theta = std::atan2(s_norm, c);
  Vector3 x;
  if (c > -0.9) {
    // t/sin(t), with its series where sin(t) ~ t.
    const double t2 = theta * theta;
    const double scale = t2 < 1e-4 ? 1.0 + t2 / 6.0 * (1.0 + 7.0 * t2 / 60.0) : theta / s_norm;
    x = scale * s;
  } else {
    // (R + R^T)/2 - c I = (1 - c) a a^T: take the column with the largest diagonal.
    const Matrix3 S = 0.5 * (R + R.transpose()) - c * Matrix3::Identity();
    Eigen::Index j = 0;
    S.diagonal().maxCoeff(&j);
    Vector3 axis = S.col(j) / std::sqrt(S(j, j) * (1.0 - c));
    if (axis.dot(s) < 0.0) axis = -axis;
    x = theta * axis;
  }
  if (jacobian) *jacobian = dexp_inverse(x);
  return x;
}

/// Relative rotation angle between two rotations, in [0, pi].
inline double angle_between(const Matrix3& A, const Matrix3& B) {
  return log(A.transpose() * B).norm();
}

/// The geodesic from R_a (s = 0) to R_b (s = 1): R_a exp(s log(R_a^T R_b)). The relative
/// rotation log(R_a^T R_b), when asked for, goes to *rotation (e.g. Omega = rotation / h).
inline Matrix3 interpolate(const Matrix3& R_a, const Matrix3& R_b, double s,
                           Vector3* rotation = nullptr) {
  const Vector3 relative = log(R_a.transpose() * R_b);
  if (rotation) *rotation = relative;
  return R_a * exp(s * relative);
}

/// Heading of R: the angle about z of the body x axis's horizontal projection,
/// atan2(R(1,0), R(0,0)), in (-pi, pi].
inline double heading(const Matrix3& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace so3
}  // namespace dmoc
