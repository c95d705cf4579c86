#include "dmoc/planner/transcription/clearance.hpp"

#include "dmoc/core/discrete_hessians.hpp"

namespace dmoc::planner {

namespace {

// f(x) = mu . cay(x) b with its gradient and Hessian in x (cay(x) = I + s (X + X^2/2),
// s = 4/(4 + |x|^2)).
struct CayleyAction {
  Vector3 gradient;
  Matrix3 hessian;
};
CayleyAction cayley_action(const Vector3& x, const Vector3& b, const Vector3& mu) {
  const double s = 4.0 / (4.0 + x.squaredNorm());
  const double a = mu.dot(x.cross(b));
  const double q = 0.5 * (x.dot(b) * x.dot(mu) - x.squaredNorm() * mu.dot(b));
  const Vector3 s_grad = -0.5 * s * s * x;
  const Matrix3 s_hess = -0.5 * s * s * Matrix3::Identity() + 0.5 * s * s * s * x * x.transpose();
  const Vector3 aq_grad = b.cross(mu) + 0.5 * (x.dot(mu) * b + x.dot(b) * mu) - mu.dot(b) * x;
  const Matrix3 q_hess =
      0.5 * (b * mu.transpose() + mu * b.transpose()) - mu.dot(b) * Matrix3::Identity();
  CayleyAction f;
  f.gradient = (a + q) * s_grad + s * aq_grad;
  f.hessian =
      (a + q) * s_hess + s_grad * aq_grad.transpose() + aq_grad * s_grad.transpose() + s * q_hess;
  return f;
}

}  // namespace

void knot_clearance(const SignedDistanceField& field, const Matrix3& R, const Vector3& p,
                    const Vector3& b, double radius, double safety, bool with_hessian,
                    ClearanceDerivatives& out) {
  const Vector3 w = R * b;
  Vector3 nu;
  Matrix3 field_hessian;
  out.value = field.distance(p + w, &nu, with_hessian ? &field_hessian : nullptr) - radius - safety;
  // dc/d delta = -R b^, dc/dp = I.
  Eigen::Matrix<double, 3, 6> C;
  C << -R * so3::hat(b), Matrix3::Identity();
  out.gradient.setZero();
  out.gradient.head<6>() = C.transpose() * nu;
  if (!with_hessian) return;
  out.hessian.setZero();
  out.hessian.topLeftCorner<6, 6>() = C.transpose() * field_hessian * C;
  out.hessian.topLeftCorner<3, 3>() += rotated_vector_hessian(R.transpose() * nu, b);
}

void midpoint_clearance(const SignedDistanceField& field, const Matrix3& R_k, const Vector3& p_k,
                        const Vector3& p_next, const Vector3& Omega, double h, const Vector3& b,
                        double radius, double safety, bool with_hessian,
                        ClearanceDerivatives& out) {
  const Vector3 x = 0.5 * h * Omega;
  Matrix3 dcay;
  const Matrix3 Q = so3::cay(x, &dcay);
  const Vector3 w = Q * b;                  // body offset in knot k's frame
  const Matrix3 w_x = -so3::hat(w) * dcay;  // dw/dx
  const Vector3 c = 0.5 * (p_k + p_next) + R_k * w;
  Vector3 nu;
  Matrix3 field_hessian;
  out.value = field.distance(c, &nu, with_hessian ? &field_hessian : nullptr) - radius - safety;
  // dc/dz over (delta, p_k, p_next, Omega, h).
  Eigen::Matrix<double, 3, 13> C;
  C.block<3, 3>(0, 0) = -R_k * so3::hat(w);
  C.block<3, 3>(0, 3) = 0.5 * Matrix3::Identity();
  C.block<3, 3>(0, 6) = 0.5 * Matrix3::Identity();
  C.block<3, 3>(0, 9) = 0.5 * h * R_k * w_x;
  C.col(12) = R_k * w_x * (0.5 * Omega);
  out.gradient = C.transpose() * nu;
  if (!with_hessian) return;
  out.hessian = C.transpose() * field_hessian * C;
  // Curvature of nu . R_k cay(delta) cay(x) b with nu held fixed.
  const Vector3 mu = R_k.transpose() * nu;
  const CayleyAction f = cayley_action(x, b, mu);
  const Matrix3 delta_x = -so3::hat(mu) * w_x;  // d^2 / d delta dx
  const Vector3 half_Omega = 0.5 * Omega;
  out.hessian.block<3, 3>(0, 0) += rotated_vector_hessian(mu, w);
  const Matrix3 delta_Omega = 0.5 * h * delta_x;
  const Vector3 delta_h = delta_x * half_Omega;
  out.hessian.block<3, 3>(0, 9) += delta_Omega;
  out.hessian.block<3, 3>(9, 0) += delta_Omega.transpose();
  out.hessian.block<3, 1>(0, 12) += delta_h;
  out.hessian.block<1, 3>(12, 0) += delta_h.transpose();
  out.hessian.block<3, 3>(9, 9) += 0.25 * h * h * f.hessian;
  const Vector3 Omega_h = 0.5 * h * f.hessian * half_Omega + 0.5 * f.gradient;
  out.hessian.block<3, 1>(9, 12) += Omega_h;
  out.hessian.block<1, 3>(12, 9) += Omega_h.transpose();
  out.hessian(12, 12) += half_Omega.dot(f.hessian * half_Omega);
}

}  // namespace dmoc::planner
