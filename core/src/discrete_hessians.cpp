#include "dmoc/core/discrete_hessians.hpp"

#include <cmath>

namespace dmoc {

// cay(x) cay(y) = cay(C(x, y)) with C = n/d, n = x + y + x x y/2, d = 1 - x.y/4, so
// lambda . cay^-1(cay(-a) Q cay(b)) = lambda . C(C(-a, x0), b), x0 = cay^-1(Q). The
// blocks follow from the quotient rule on the bilinear n and d.
template <>
ReconstructionHessian reconstruction_hessian<Cayley>(const Matrix3& Q, const Vector3& lambda) {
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

// y(s, t) = log(exp(-s a) Q exp(t b)) moves as dy/dt = J_r^-1(y) b and dy/ds = -J_l^-1(y) a
// (J_l^-1(x) = dexp^-1(x), J_r^-1(x) = dexp^-1(-x)), so with g(x) = J_l^-1(x)^T lambda and
// k(x) = J_r^-1(x)^T lambda the second derivatives of lambda . y at 0 are
//   aa: sym(g'(x0) J_l^-1(x0)),  bb: sym(k'(x0) J_r^-1(x0)),  ab: -(k'(x0) J_l^-1(x0))^T.
template <>
ReconstructionHessian reconstruction_hessian<Exponential>(const Matrix3& Q, const Vector3& lambda) {
  const Vector3 x0 = so3::log(Q);
  Matrix3 g_prime, k_prime;
  Exponential::dtau_inverse_transpose_times(x0, lambda, &g_prime);
  Exponential::dtau_inverse_transpose_times(-x0, lambda, &k_prime);
  k_prime = -k_prime;  // k(x) = G(-x)
  const Matrix3 left = so3::dexp_inverse(x0), right = so3::dexp_inverse(-x0);
  const Matrix3 aa = g_prime * left, bb = k_prime * right;
  ReconstructionHessian H;
  H.d_aa = 0.5 * (aa + aa.transpose());
  H.d_bb = 0.5 * (bb + bb.transpose());
  H.d_ab = -(k_prime * left).transpose();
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

namespace {

// The map's own term of lambda . dtau^-1(s h Omega)^T I Omega (even in s), its second
// derivatives over (Omega, h). Cayley: h^2/4 b. Exponential: D(t) h^2 c with t = h^2 |Omega|^2,
// D as in so3::dexp_inverse and c = (Omega . I Omega)(lambda . Omega) - |Omega|^2 (lambda . I
// Omega).
struct MapTerm {
  Matrix3 d_Omega_Omega;
  Vector3 d_Omega_h;
  double d_h_h;
};

MapTerm map_term(Cayley, const MomentumTerms& m, double h) {
  return {0.25 * h * h * m.b_hess, 0.5 * h * m.b_grad, 0.5 * m.b};
}

// D(t), D'(t), D''(t): the series sum_n |B_2n|/(2n)! t^(n-1) below t = 1 (where D''s closed
// form cancels), closed forms above.
struct SeriesD {
  double D, D1, D2;
};
SeriesD exp_inverse_d(double t) {
  static constexpr double c[] = {1.0 / 12.0,
                                 1.0 / 720.0,
                                 1.0 / 30240.0,
                                 1.0 / 1209600.0,
                                 1.0 / 47900160.0,
                                 691.0 / 1307674368000.0,
                                 1.0 / 74724249600.0,
                                 3617.0 / 10670622842880000.0,
                                 43867.0 / 5109094217170944000.0,
                                 174611.0 / 802857662698291200000.0,
                                 77683.0 / 14101100039391805440000.0,
                                 236364091.0 / 1693824136731743669452800000.0};
  SeriesD d{0.0, 0.0, 0.0};
  if (t < 1.0) {  // Horner, from the 12th term
    for (int n = 12; n >= 1; --n) {
      d.D = d.D * t + c[n - 1];
      if (n >= 2) d.D1 = d.D1 * t + (n - 1) * c[n - 1];
      if (n >= 3) d.D2 = d.D2 * t + (n - 1) * (n - 2) * c[n - 1];
    }
    return d;
  }
  // D and 2 D' as so3::dexp_inverse and the Jacobians have them; D'' from de/dtheta:
  // D'' = (de/dt) / 2 = (de/dtheta) / (4 theta).
  const so3::detail::ExpInverseCoefficients k = so3::detail::exp_inverse_coefficients(t);
  d.D = k.d;
  d.D1 = 0.5 * k.e;
  const double theta = std::sqrt(t), half = 0.5 * theta;
  const double s = std::sin(half), co = std::cos(half), cot = co / s;
  const double de = 8.0 / (t * t * theta) - 0.75 / (t * theta * s * s) -
                    0.25 * co / (t * s * s * s) - 1.5 * cot / (t * t);
  d.D2 = de / (4.0 * theta);
  return d;
}

MapTerm map_term(Exponential, const Matrix3& I, const Vector3& Omega, const Vector3& lambda,
                 double h) {
  const Vector3 IOmega = I * Omega, Ilambda = I * lambda;
  const double w2 = Omega.squaredNorm(), E2 = Omega.dot(IOmega), lO = lambda.dot(Omega);
  const double lIO = lambda.dot(IOmega);
  const double c = E2 * lO - w2 * lIO;
  const Vector3 c_grad = 2.0 * lO * IOmega + E2 * lambda - w2 * Ilambda - 2.0 * lIO * Omega;
  const Matrix3 c_hess = 2.0 * lO * I - 2.0 * lIO * Matrix3::Identity() +
                         2.0 * IOmega * lambda.transpose() + 2.0 * lambda * IOmega.transpose() -
                         2.0 * Ilambda * Omega.transpose() - 2.0 * Omega * Ilambda.transpose();
  const double h2 = h * h, t = h2 * w2;
  const SeriesD d = exp_inverse_d(t);
  MapTerm m;
  m.d_Omega_Omega =
      4.0 * h2 * h2 * h2 * d.D2 * c * Omega * Omega.transpose() +
      2.0 * h2 * h2 * d.D1 * c * Matrix3::Identity() +
      2.0 * h2 * h2 * d.D1 * (Omega * c_grad.transpose() + c_grad * Omega.transpose()) +
      h2 * d.D * c_hess;
  m.d_Omega_h = (8.0 * h2 * h * d.D1 * c + 4.0 * h2 * h2 * h * w2 * d.D2 * c) * Omega +
                (2.0 * h * d.D + 2.0 * h2 * h * w2 * d.D1) * c_grad;
  m.d_h_h = 10.0 * h2 * w2 * d.D1 * c + 4.0 * h2 * h2 * w2 * w2 * d.D2 * c + 2.0 * d.D * c;
  return m;
}

MapTerm map_term_of(Cayley map, const Matrix3&, const Vector3&, const Vector3&,
                    const MomentumTerms& m, double h) {
  return map_term(map, m, h);
}
MapTerm map_term_of(Exponential map, const Matrix3& I, const Vector3& Omega, const Vector3& lambda,
                    const MomentumTerms&, double h) {
  return map_term(map, I, Omega, lambda, h);
}

}  // namespace

template <class Map>
void rotation_hessian(const HelicopterParameters& parameters,
                      const std::array<const Knot*, 3>& knots, const Vector3& Omega_previous,
                      const Vector3& Omega, double h, const Vector3& lambda, RotationHessian& H) {
  const Matrix3& I = parameters.inertia;
  const MomentumTerms current = momentum_terms(I, Omega, lambda);
  const MomentumTerms previous = momentum_terms(I, Omega_previous, lambda);
  const MapTerm now = map_term_of(Map{}, I, Omega, lambda, current, h);
  const MapTerm before = map_term_of(Map{}, I, Omega_previous, lambda, previous, h);
  // + lambda . A(Omega_k) with s = +1, - lambda . B(Omega_{k-1}) with s = -1: the a terms
  // are odd in s, the map's terms even.
  H.d_Omega_Omega = 0.5 * h * current.a_hess + now.d_Omega_Omega;
  H.d_Omega_h = 0.5 * current.a_grad + now.d_Omega_h;
  H.d_Omega_previous_Omega_previous = 0.5 * h * previous.a_hess - before.d_Omega_Omega;
  H.d_Omega_previous_h = 0.5 * previous.a_grad - before.d_Omega_h;
  H.d_h_h = now.d_h_h - before.d_h_h;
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

template void rotation_hessian<Cayley>(const HelicopterParameters&,
                                       const std::array<const Knot*, 3>&, const Vector3&,
                                       const Vector3&, double, const Vector3&, RotationHessian&);
template void rotation_hessian<Exponential>(const HelicopterParameters&,
                                            const std::array<const Knot*, 3>&, const Vector3&,
                                            const Vector3&, double, const Vector3&,
                                            RotationHessian&);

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
