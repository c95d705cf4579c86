// Every Jacobian block of the stage residuals against central finite differences, with
// rotations perturbed on the group (R cay(delta)); both maps; bad input statuses.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>

#include "dmoc/core/discrete_dynamics.hpp"
#include "stage_fixture.hpp"

namespace {

using dmoc::Knot;
using dmoc::Matrix3;
using dmoc::StageJacobians;
using dmoc::StageResiduals;
using dmoc::Vector2;
using dmoc::Vector3;
using Eigen::MatrixXd;

using namespace dmoc::testing;

template <class Map>
StageResiduals evaluate(const Stage& s, StageJacobians* jacobians = nullptr) {
  StageResiduals r;
  const dmoc::Status status = dmoc::evaluate_stage<Map>(
      s.vehicle, s.knots[0], s.knots[1], s.knots[2], s.Omega_previous, s.Omega, s.h, r, jacobians);
  EXPECT_EQ(status, dmoc::Status::ok);
  return r;
}

// Analytic blocks laid out per (equation, variable); zero where the residual does not depend.
MatrixXd analytic_block(const StageJacobians& J, int equation, int v) {
  MatrixXd block = MatrixXd::Zero(3, dimension(v));
  const auto identity = Matrix3::Identity();
  if (equation == 0) {
    const auto& c = J.reconstruction;
    if (v == R1) block = c.d_R_k;
    if (v == R2) block = c.d_R_next;
    if (v == Omega) block = c.d_Omega * identity;
    if (v == h) block = c.d_h;
  } else if (equation == 1) {
    const auto& c = J.rotation;
    if (v == Omega_previous) block = c.d_Omega_previous;
    if (v == Omega) block = c.d_Omega;
    if (v >= u0 && v <= u2) block = c.d_u[v - u0];
    if (v >= a0 && v <= a2) block = c.d_alpha[v - a0];
    if (v == h) block = c.d_h;
  } else {
    const auto& c = J.translation;
    if (v >= p0 && v <= p2) block = c.d_p[v - p0] * identity;
    if (v <= R2) block = c.d_R[v - R0];
    if (v >= u0 && v <= u2) block = c.d_u[v - u0];
    if (v >= a0 && v <= a2) block = c.d_alpha[v - a0];
    if (v == h) block = c.d_h;
  }
  return block;
}

Vector3 pick(const StageResiduals& r, int equation) {
  return equation == 0 ? r.reconstruction : equation == 1 ? r.rotation : r.translation;
}

template <class Map>
class StageJacobianTest : public ::testing::Test {};
using Maps = ::testing::Types<dmoc::Cayley, dmoc::Exponential>;
TYPED_TEST_SUITE(StageJacobianTest, Maps);

TYPED_TEST(StageJacobianTest, EveryBlockMatchesCentralDifferences) {
  std::mt19937 random(2024);
  const double e = 1e-5;
  double worst = 0.0;
  for (int point = 0; point < 200; ++point) {
    const Stage s = random_stage(random);
    StageJacobians J;
    evaluate<TypeParam>(s, &J);
    for (int equation = 0; equation < 3; ++equation) {
      for (int v = 0; v < kVariables; ++v) {
        MatrixXd numeric(3, dimension(v));
        for (int i = 0; i < dimension(v); ++i) {
          numeric.col(i) = (pick(evaluate<TypeParam>(perturbed(s, v, i, e)), equation) -
                            pick(evaluate<TypeParam>(perturbed(s, v, i, -e)), equation)) /
                           (2 * e);
        }
        const MatrixXd analytic = analytic_block(J, equation, v);
        const double error = (numeric - analytic).norm();
        const double scale = analytic.norm();
        worst = std::max(worst, error / std::max(scale, 1e-3));
        ASSERT_LE(error, 1e-6 * scale + 1e-9)
            << TypeParam::name << " equation " << equation << " block " << names[v] << " at point "
            << point << "\nanalytic\n"
            << analytic << "\nnumeric\n"
            << numeric;
      }
    }
  }
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
}

TYPED_TEST(StageJacobianTest, ResidualsOnlyMatchWithJacobians) {
  std::mt19937 random(5);
  const Stage s = random_stage(random);
  StageJacobians J;
  const StageResiduals with = evaluate<TypeParam>(s, &J);
  const StageResiduals without = evaluate<TypeParam>(s);
  EXPECT_EQ(with.reconstruction, without.reconstruction);
  EXPECT_EQ(with.rotation, without.rotation);
  EXPECT_EQ(with.translation, without.translation);
}

TEST(DiscreteDynamics, CayleyRotationResidualIsEq16) {
  // The rotational residual written out as in the paper's eq. (16).
  std::mt19937 random(8);
  const Stage s = random_stage(random);
  const StageResiduals r = evaluate<dmoc::Cayley>(s);
  const Matrix3& I = s.vehicle.inertia;
  const Vector3 Pi = I * s.Omega, Pi_previous = I * s.Omega_previous;
  Vector3 forcing = Vector3::Zero();
  const double w[] = {1, 2, 1};
  for (int j = 0; j < 3; ++j) {
    forcing += w[j] * dmoc::F_Omega(s.vehicle, s.knots[j].alpha) * s.knots[j].u;
  }
  const double hh = s.h;
  const Vector3 eq16 =
      Pi - Pi_previous - hh / 2 * (Pi_previous.cross(s.Omega_previous) + Pi.cross(s.Omega)) -
      hh * hh / 4 *
          (s.Omega_previous.dot(Pi_previous) * s.Omega_previous - s.Omega.dot(Pi) * s.Omega) -
      hh / 4 * forcing;
  EXPECT_LT((r.rotation - eq16).norm(), 1e-14);
}

TEST(DiscreteDynamics, TranslationResidualIsHTimesEq17) {
  std::mt19937 random(9);
  const Stage s = random_stage(random);
  const StageResiduals r = evaluate<dmoc::Cayley>(s);
  Vector3 forcing = Vector3::Zero();
  const double w[] = {1, 2, 1};
  for (int j = 0; j < 3; ++j)
    forcing += w[j] * s.knots[j].R * dmoc::F_V(s.knots[j].alpha) * s.knots[j].u;
  const Vector3 eq17 =
      s.vehicle.m * (s.knots[2].p - 2 * s.knots[1].p + s.knots[0].p) / (s.h * s.h) - forcing / 4 -
      dmoc::gravity_force(s.vehicle);
  EXPECT_LT((r.translation - s.h * eq17).norm(), 1e-12);
}

TEST(DiscreteDynamics, NonFiniteInputGivesStatusNotNaN) {
  std::mt19937 random(10);
  const Stage good = random_stage(random);
  for (int v = 0; v < kVariables; ++v) {
    for (double bad : {NAN, INFINITY}) {
      Stage s = good;
      if (v <= R2)
        s.knots[v - R0].R(1, 2) = bad;
      else
        s = perturbed(good, v, 0, bad);
      StageResiduals r;
      StageJacobians J;
      const dmoc::Status status = dmoc::evaluate_stage<dmoc::Cayley>(
          s.vehicle, s.knots[0], s.knots[1], s.knots[2], s.Omega_previous, s.Omega, s.h, r, &J);
      EXPECT_EQ(status, dmoc::Status::non_finite_input) << names[v];
    }
  }
}

TEST(DiscreteDynamics, BadTimeStepAndHalfTurnAreReported) {
  std::mt19937 random(12);
  Stage s = random_stage(random);
  StageResiduals r;
  EXPECT_EQ(dmoc::evaluate_stage<dmoc::Cayley>(s.vehicle, s.knots[0], s.knots[1], s.knots[2],
                                               s.Omega_previous, s.Omega, 0.0, r),
            dmoc::Status::invalid_time_step);
  EXPECT_EQ(dmoc::evaluate_stage<dmoc::Cayley>(s.vehicle, s.knots[0], s.knots[1], s.knots[2],
                                               s.Omega_previous, s.Omega, -0.1, r),
            dmoc::Status::invalid_time_step);
  s.knots[2].R = s.knots[1].R * dmoc::so3::exp(Vector3(0, 0, M_PI));
  EXPECT_EQ(dmoc::evaluate_stage<dmoc::Cayley>(s.vehicle, s.knots[0], s.knots[1], s.knots[2],
                                               s.Omega_previous, s.Omega, s.h, r),
            dmoc::Status::singular_rotation);
}

}  // namespace
