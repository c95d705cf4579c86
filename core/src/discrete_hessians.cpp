#include "dmoc/core/discrete_hessians.hpp"

#include <cmath>

namespace dmoc {

// cay(x) cay(y) = cay(C(x, y)) with C = n/d, n = x + y + x x y/2, d = 1 - x.y/4, so
// lambda . cay^-1(cay(-a) Q cay(b)) = lambda . C(C(-a, x0), b), x0 = cay^-1(Q). The
// blocks follow from the quotient rule on the bilinear n and d.
ReconstructionHessian reconstruction_hessian(const Matrix3& Q, const Vector3& lambda) {
  const Vector3 x0 = so3::cay_inverse(Q);
  const double q = lambda.dot(x0);
  const Vector3 d_grad = -0.25 * x0;
  auto quotient_hessian = [&](const Vector3& q_grad) {
    return Matrix3(-(q_grad * d_grad.transpose() + d_grad * q_grad.transpose()) +
                   2.0 * q * d_grad * d_grad.transpose());
  };
  ReconstructionHessian H;
  H.d_bb = quotient_hessian(lambda - 0.5 * x0.cross(lambda));  // C(x0, b) in b
  H.d_aa = quotient_hessian(lambda + 0.5 * x0.cross(lambda));  // C(x, x0) in x = -a
  // d^2 (lambda . C) / dx dy at (x0, 0), chained with dC(-a, x0)/da = -dcay^-1(x0).
  const Matrix3 mixed =
      -0.5 * so3::hat(lambda) + 0.25 * lambda * x0.transpose() + 0.25 * q * Matrix3::Identity();
  H.d_ab = -so3::dcay_inverse(x0).transpose() * mixed;
  return H;
}

Matrix4 torque_hessian(const HelicopterParameters& parameters, const Vector2& u,
                       const Vector2& alpha, const Vector3& lambda) {
  const double sin_p = std::sin(alpha[0]), cos_p = std::cos(alpha[0]);
  const double sin_r = std::sin(alpha[1]), cos_r = std::cos(alpha[1]);
  const double d_t = parameters.d_t, u_c = u[0];
  Matrix4 H = Matrix4::Zero();
  H(0, 2) = d_t * lambda.y() * cos_p * cos_r;
  H(0, 3) = d_t * (lambda.x() * cos_r - lambda.y() * sin_p * sin_r);
  H(2, 2) = -d_t * u_c * lambda.y() * sin_p * cos_r;
  H(2, 3) = -d_t * u_c * lambda.y() * cos_p * sin_r;
  H(3, 3) = -d_t * u_c * (lambda.x() * sin_r + lambda.y() * sin_p * cos_r);
  H(2, 0) = H(0, 2);
  H(3, 0) = H(0, 3);
  H(3, 2) = H(2, 3);
  return H;
}

Matrix4 force_hessian(const Vector2& u, const Vector2& alpha, const Vector3& lambda) {
  const double sin_p = std::sin(alpha[0]), cos_p = std::cos(alpha[0]);
  const double sin_r = std::sin(alpha[1]), cos_r = std::cos(alpha[1]);
  const double u_c = u[0];
  const double l1 = lambda.x(), l2 = lambda.y(), l3 = lambda.z();
  Matrix4 H = Matrix4::Zero();
  H(0, 2) = l1 * cos_p * cos_r - l3 * sin_p * cos_r;
  H(0, 3) = -l1 * sin_p * sin_r - l2 * cos_r - l3 * cos_p * sin_r;
  H(2, 2) = -u_c * (l1 * sin_p * cos_r + l3 * cos_p * cos_r);
  H(2, 3) = u_c * (-l1 * cos_p * sin_r + l3 * sin_p * sin_r);
  H(3, 3) = u_c * (-l1 * sin_p * cos_r + l2 * sin_r - l3 * cos_p * cos_r);
  H(2, 0) = H(0, 2);
  H(3, 0) = H(0, 3);
  H(3, 2) = H(2, 3);
  return H;
}

namespace {

constexpr std::array<double, 3> kForceWeight = {1.0, 2.0, 1.0};

// Parts of lambda . dcay^-1(s h Omega)^T I Omega = lambda.Pi + s h/2 a + h^2/4 b with
// a = lambda . (Omega x I Omega) and b = (Omega . I Omega)(lambda . Omega).
struct MomentumTerms {
  Vector3 a_grad, b_grad;
  Matrix3 a_hess, b_hess;
  double b;
};

MomentumTerms momentum_terms(const Matrix3& I, const Vector3& Omega, const Vector3& lambda) {
  MomentumTerms t;
  const Matrix3 lambda_hat = so3::hat(lambda);
  const Vector3 Pi = I * Omega;
  const double lambda_Omega = lambda.dot(Omega);
  const double energy2 = Omega.dot(Pi);
  t.a_grad = -lambda_hat * Pi + I * lambda_hat * Omega;
  t.a_hess = -lambda_hat * I + I * lambda_hat;
  t.b = energy2 * lambda_Omega;
  t.b_grad = 2.0 * lambda_Omega * Pi + energy2 * lambda;
  t.b_hess = 2.0 * lambda_Omega * I + 2.0 * Pi * lambda.transpose() + 2.0 * lambda * Pi.transpose();
  return t;
}

}  // namespace

void rotation_hessian(const HelicopterParameters& parameters,
                      const std::array<const Knot*, 3>& knots, const Vector3& Omega_previous,
                      const Vector3& Omega, double h, const Vector3& lambda, RotationHessian& H) {
  const MomentumTerms current = momentum_terms(parameters.inertia, Omega, lambda);
  const MomentumTerms previous = momentum_terms(parameters.inertia, Omega_previous, lambda);
  // + lambda . A(Omega_k) with s = +1, - lambda . B(Omega_{k-1}) with s = -1.
  H.d_Omega_Omega = 0.5 * h * current.a_hess + 0.25 * h * h * current.b_hess;
  H.d_Omega_h = 0.5 * current.a_grad + 0.5 * h * current.b_grad;
  H.d_Omega_previous_Omega_previous = 0.5 * h * previous.a_hess - 0.25 * h * h * previous.b_hess;
  H.d_Omega_previous_h = 0.5 * previous.a_grad - 0.5 * h * previous.b_grad;
  H.d_h_h = 0.5 * current.b - 0.5 * previous.b;
  for (std::size_t j = 0; j < 3; ++j) {
    KnotForces forces;
    evaluate_knot_forces(parameters, knots[j]->u, knots[j]->alpha, true, forces);
    H.d_control_control[j] = -0.25 * h * kForceWeight[j] *
                             torque_hessian(parameters, knots[j]->u, knots[j]->alpha, lambda);
    H.d_control_h[j].head<2>() = -0.25 * kForceWeight[j] * forces.torque_d_u.transpose() * lambda;
    H.d_control_h[j].tail<2>() =
        -0.25 * kForceWeight[j] * forces.torque_d_alpha.transpose() * lambda;
  }
}

void translation_hessian(const HelicopterParameters& parameters,
                         const std::array<const Knot*, 3>& knots, double h, const Vector3& lambda,
                         TranslationHessian& H) {
  const double m = parameters.m;
  const Vector3 second_difference = knots[2]->p - 2.0 * knots[1]->p + knots[0]->p;
  H.d_h_h = 2.0 * m / (h * h * h) * lambda.dot(second_difference);
  const std::array<double, 3> difference_weight = {1.0, -2.0, 1.0};
  for (std::size_t j = 0; j < 3; ++j) {
    H.d_p_h[j] = -m / (h * h) * difference_weight[j];
    KnotForces forces;
    evaluate_knot_forces(parameters, knots[j]->u, knots[j]->alpha, true, forces);
    world_force_hessian(*knots[j], forces, lambda, -0.25 * kForceWeight[j], h, H.d_knot_knot[j],
                        H.d_knot_h[j]);
  }
}

void world_force_hessian(const Knot& knot, const KnotForces& forces, const Vector3& lambda,
                         double w, double h, Matrix7& d_knot_knot, Vector7& d_knot_h) {
  const Vector3 mu = knot.R.transpose() * lambda;  // body-frame multiplier
  const double s = w * h;
  Eigen::Matrix<double, 3, 4> force_d_control;
  force_d_control << forces.force_d_u, forces.force_d_alpha;
  Matrix7& K = d_knot_knot;
  K.topLeftCorner<3, 3>() = s * rotated_vector_hessian(mu, forces.force);
  K.topRightCorner<3, 4>() = -s * so3::hat(mu) * force_d_control;
  K.bottomLeftCorner<4, 3>() = K.topRightCorner<3, 4>().transpose();
  K.bottomRightCorner<4, 4>() = s * force_hessian(knot.u, knot.alpha, mu);
  d_knot_h.head<3>() = w * forces.force.cross(mu);
  d_knot_h.tail<4>() = w * force_d_control.transpose() * mu;
}

}  // namespace dmoc
