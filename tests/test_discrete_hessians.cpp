// The hand-derived Hessians of lambda . r against central differences of the analytic
// gradients J^T lambda, with rotations perturbed on the group. For a rotation paired with
// itself the difference of trivialized gradients carries an antisymmetric term, so the
// comparison is on the symmetric part.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "dmoc/core/discrete_hessians.hpp"
#include "stage_fixture.hpp"

namespace {

using namespace dmoc::testing;
using Eigen::MatrixXd;
using Eigen::VectorXd;

int offset(int v) {
  int total = 0;
  for (int w = 0; w < v; ++w)
    total += dimension(w);
  return total;
}
const int kSize = offset(kVariables);  // 37

// Gradient of lambda_c . r_reconstruction + lambda_r . r_rotation + lambda_t . r_translation
// over the stage variables, from the analytic Jacobians.
template <class Map>
VectorXd gradient(const Stage& s, const Vector3& lc, const Vector3& lr, const Vector3& lt) {
  dmoc::StageResiduals r;
  dmoc::StageJacobians J;
  EXPECT_EQ(dmoc::evaluate_stage<Map>(s.vehicle, s.knots[0], s.knots[1], s.knots[2],
                                      s.Omega_previous, s.Omega, s.h, r, &J),
            dmoc::Status::ok);
  VectorXd g = VectorXd::Zero(kSize);
  auto add = [&](int v, const MatrixXd& block, const Vector3& lambda) {
    g.segment(offset(v), dimension(v)) += block.transpose() * lambda;
  };
  add(R1, J.reconstruction.d_R_k, lc);
  add(R2, J.reconstruction.d_R_next, lc);
  add(Omega, J.reconstruction.d_Omega * Matrix3::Identity(), lc);
  add(h, J.reconstruction.d_h, lc);
  add(Omega_previous, J.rotation.d_Omega_previous, lr);
  add(Omega, J.rotation.d_Omega, lr);
  add(h, J.rotation.d_h, lr);
  add(h, J.translation.d_h, lt);
  for (int j = 0; j < 3; ++j) {
    add(u0 + j, J.rotation.d_u[j], lr);
    add(a0 + j, J.rotation.d_alpha[j], lr);
    add(p0 + j, J.translation.d_p[j] * Matrix3::Identity(), lt);
    add(R0 + j, J.translation.d_R[j], lt);
    add(u0 + j, J.translation.d_u[j], lt);
    add(a0 + j, J.translation.d_alpha[j], lt);
  }
  return g;
}

template <class Map>
MatrixXd analytic_hessian(const Stage& s, const Vector3& lc, const Vector3& lr, const Vector3& lt) {
  MatrixXd H = MatrixXd::Zero(kSize, kSize);
  auto add = [&](int v, int w, const MatrixXd& block) {
    H.block(offset(v), offset(w), block.rows(), block.cols()) += block;
    if (v != w) H.block(offset(w), offset(v), block.cols(), block.rows()) += block.transpose();
  };
  const std::array<const Knot*, 3> knots = {&s.knots[0], &s.knots[1], &s.knots[2]};
  // Reconstruction of segment k: a = delta_k, b = delta_{k+1}; -h Omega . lambda.
  const dmoc::ReconstructionHessian c =
      dmoc::reconstruction_hessian<Map>(s.knots[1].R.transpose() * s.knots[2].R, lc);
  add(R1, R1, c.d_aa);
  add(R1, R2, c.d_ab);
  add(R2, R2, c.d_bb);
  add(Omega, h, -lc);
  dmoc::RotationHessian r;
  dmoc::rotation_hessian<Map>(s.vehicle, knots, s.Omega_previous, s.Omega, s.h, lr, r);
  add(Omega_previous, Omega_previous, r.d_Omega_previous_Omega_previous);
  add(Omega, Omega, r.d_Omega_Omega);
  add(Omega_previous, h, r.d_Omega_previous_h);
  add(Omega, h, r.d_Omega_h);
  add(h, h, MatrixXd::Constant(1, 1, r.d_h_h));
  dmoc::TranslationHessian t;
  dmoc::translation_hessian(s.vehicle, knots, s.h, lt, t);
  add(h, h, MatrixXd::Constant(1, 1, t.d_h_h));
  for (int j = 0; j < 3; ++j) {
    add(u0 + j, u0 + j, r.d_control_control[j].topLeftCorner<2, 2>());
    add(u0 + j, a0 + j, r.d_control_control[j].topRightCorner<2, 2>());
    add(a0 + j, a0 + j, r.d_control_control[j].bottomRightCorner<2, 2>());
    add(u0 + j, h, r.d_control_h[j].head<2>());
    add(a0 + j, h, r.d_control_h[j].tail<2>());
    const dmoc::Matrix7& K = t.d_knot_knot[j];
    add(R0 + j, R0 + j, K.topLeftCorner<3, 3>());
    add(R0 + j, u0 + j, K.block<3, 2>(0, 3));
    add(R0 + j, a0 + j, K.block<3, 2>(0, 5));
    add(u0 + j, u0 + j, K.block<2, 2>(3, 3));
    add(u0 + j, a0 + j, K.block<2, 2>(3, 5));
    add(a0 + j, a0 + j, K.block<2, 2>(5, 5));
    add(R0 + j, h, t.d_knot_h[j].head<3>());
    add(u0 + j, h, t.d_knot_h[j].segment<2>(3));
    add(a0 + j, h, t.d_knot_h[j].tail<2>());
    add(p0 + j, h, t.d_p_h[j] * lt);
  }
  return H;
}

template <class Map>
class DiscreteHessians : public ::testing::Test {};
using Maps = ::testing::Types<dmoc::Cayley, dmoc::Exponential>;
TYPED_TEST_SUITE(DiscreteHessians, Maps);

// tau = cay, and tau = exp (whose momentum term needs D'' of dexp^-1's coefficient: the
// stages' h |Omega| reach ~1, across the switch from series to closed form at 1).
TYPED_TEST(DiscreteHessians, LagrangianHessianMatchesDifferencesOfAnalyticGradients) {
  using Map = TypeParam;
  std::mt19937 random(77);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const double e = 1e-5;
  for (int point = 0; point < 100; ++point) {
    const Stage s = random_stage(random);
    const Vector3 lc(uniform(random), uniform(random), uniform(random));
    const Vector3 lr(uniform(random), uniform(random), uniform(random));
    const Vector3 lt(uniform(random), uniform(random), uniform(random));
    MatrixXd numeric(kSize, kSize);
    for (int v = 0; v < kVariables; ++v) {
      for (int i = 0; i < dimension(v); ++i) {
        numeric.col(offset(v) + i) = (gradient<Map>(perturbed(s, v, i, e), lc, lr, lt) -
                                      gradient<Map>(perturbed(s, v, i, -e), lc, lr, lt)) /
                                     (2 * e);
      }
    }
    const MatrixXd symmetric = 0.5 * (numeric + numeric.transpose());
    const MatrixXd analytic = analytic_hessian<Map>(s, lc, lr, lt);
    for (int v = 0; v < kVariables; ++v) {
      for (int w = v; w < kVariables; ++w) {
        const MatrixXd a = analytic.block(offset(v), offset(w), dimension(v), dimension(w));
        const MatrixXd n = symmetric.block(offset(v), offset(w), dimension(v), dimension(w));
        ASSERT_LE((a - n).norm(), 1e-6 * std::max(a.norm(), 1.0))
            << "block " << names[v] << " x " << names[w] << " at point " << point << "\nanalytic\n"
            << a << "\nnumeric\n"
            << n;
      }
    }
  }
}

}  // namespace
