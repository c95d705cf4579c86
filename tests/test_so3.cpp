// One property suite run on both maps (Cayley and exponential), plus map-specific checks.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>
#include <vector>

#include "dmoc/core/group_map.hpp"

namespace {

using dmoc::Matrix3;
using dmoc::Vector3;
namespace so3 = dmoc::so3;

// Edge magnitudes (zero, tiny, near pi), each along a few directions, and random vectors.
std::vector<Vector3> sample_points() {
  std::vector<Vector3> points;
  const double magnitudes[] = {0.0, 1e-12, 1e-6, 1.0, M_PI - 1e-8};
  const Vector3 directions[] = {Vector3(1, 0, 0), Vector3(0, 0, -1), Vector3(1, -2, 3).normalized(),
                                Vector3(-0.3, 0.4, 0.2).normalized()};
  for (double magnitude : magnitudes)
    for (const Vector3& direction : directions)
      points.push_back(magnitude * direction);
  std::mt19937 random(42);
  std::uniform_real_distribution<double> uniform(-1.7, 1.7);
  for (int i = 0; i < 200; ++i)
    points.emplace_back(uniform(random), uniform(random), uniform(random));
  return points;
}

double max_abs(const Matrix3& m) {
  return m.cwiseAbs().maxCoeff();
}

template <class Map>
class GroupMapProperties : public ::testing::Test {};

using Maps = ::testing::Types<dmoc::Cayley, dmoc::Exponential>;
TYPED_TEST_SUITE(GroupMapProperties, Maps);

TYPED_TEST(GroupMapProperties, MapIsARotation) {
  for (const Vector3& x : sample_points()) {
    const Matrix3 Q = TypeParam::tau(x);
    EXPECT_LT(max_abs(Q.transpose() * Q - Matrix3::Identity()), 1e-15 * 8) << x.transpose();
    EXPECT_NEAR(Q.determinant(), 1.0, 1e-14);
    EXPECT_LT(max_abs(TypeParam::tau(-x) * Q - Matrix3::Identity()), 1e-14);  // tau(x) tau(-x) = e
  }
}

TYPED_TEST(GroupMapProperties, InverseRoundTrip) {
  for (const Vector3& x : sample_points()) {
    const Vector3 y = TypeParam::tau_inverse(TypeParam::tau(x));
    EXPECT_LE((y - x).norm(), 1e-14 * std::max(1.0, x.norm()) * 4) << x.transpose();
  }
}

TYPED_TEST(GroupMapProperties, TangentTimesInverseIsIdentity) {
  for (const Vector3& x : sample_points()) {
    EXPECT_LT(max_abs(TypeParam::dtau(x) * TypeParam::dtau_inverse(x) - Matrix3::Identity()), 1e-14)
        << x.transpose();
    EXPECT_LT(max_abs(TypeParam::dtau_inverse(x) * TypeParam::dtau(x) - Matrix3::Identity()),
              1e-14);
  }
}

// dtau(x) y = vee(D tau(x).y tau(x)^T): central differences on the group,
// log(tau(x + e y) tau(x)^T) / e.
TYPED_TEST(GroupMapProperties, TangentMatchesFiniteDifferences) {
  const double e = 1e-6;
  for (const Vector3& x : sample_points()) {
    const Matrix3 Q_inverse = TypeParam::tau(x).transpose();
    Matrix3 numeric;
    for (int i = 0; i < 3; ++i) {
      const Vector3 y = Vector3::Unit(i);
      numeric.col(i) = (so3::log(TypeParam::tau(x + e * y) * Q_inverse) -
                        so3::log(TypeParam::tau(x - e * y) * Q_inverse)) /
                       (2 * e);
    }
    EXPECT_LT(max_abs(numeric - TypeParam::dtau(x)), 1e-8) << x.transpose();
  }
}

// dtau^-1(tau^-1(Q)) d = d/de tau^-1(tau(e d) Q): the derivative of the inverse map.
TYPED_TEST(GroupMapProperties, InverseTangentMatchesFiniteDifferences) {
  for (const Vector3& x : sample_points()) {
    // Near a half turn the exponential chart ends; step well inside it.
    const double e = x.norm() > 3.0 ? 1e-9 : 1e-6;
    const double tolerance = x.norm() > 3.0 ? 1e-5 : 1e-8;
    const Matrix3 Q = TypeParam::tau(x);
    Matrix3 numeric;
    for (int i = 0; i < 3; ++i) {
      const Vector3 d = Vector3::Unit(i);
      numeric.col(i) = (TypeParam::tau_inverse(so3::exp(e * d) * Q) -
                        TypeParam::tau_inverse(so3::exp(-e * d) * Q)) /
                       (2 * e);
    }
    const Matrix3 analytic = TypeParam::dtau_inverse(TypeParam::tau_inverse(Q));
    EXPECT_LT(max_abs(numeric - analytic), tolerance * std::max(1.0, max_abs(analytic)))
        << x.transpose();
  }
}

// Left-right relation used by the reconstruction Jacobian: dtau(-x) = tau(-x) dtau(x).
TYPED_TEST(GroupMapProperties, TangentAdjointRelation) {
  for (const Vector3& x : sample_points()) {
    EXPECT_LT(max_abs(TypeParam::dtau(-x) - TypeParam::tau(-x) * TypeParam::dtau(x)), 1e-14);
  }
}

// d/dx [dtau^-1(x)^T y] against central differences.
TYPED_TEST(GroupMapProperties, MomentumMapDerivative) {
  const double e = 1e-6;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (const Vector3& x : sample_points()) {
    const Vector3 y(uniform(random), uniform(random), uniform(random));
    Matrix3 analytic;
    const Vector3 value = TypeParam::dtau_inverse_transpose_times(x, y, &analytic);
    EXPECT_LT((value - TypeParam::dtau_inverse(x).transpose() * y).norm(), 1e-14);
    Matrix3 numeric;
    for (int i = 0; i < 3; ++i) {
      const Vector3 d = e * Vector3::Unit(i);
      numeric.col(i) = (TypeParam::dtau_inverse_transpose_times(x + d, y) -
                        TypeParam::dtau_inverse_transpose_times(x - d, y)) /
                       (2 * e);
    }
    EXPECT_LT(max_abs(numeric - analytic), 1e-8) << x.transpose();
  }
}

TEST(So3, HatVee) {
  const Vector3 v(0.3, -1.2, 2.5), w(-0.7, 0.1, 0.4);
  EXPECT_EQ(so3::vee(so3::hat(v)), v);
  EXPECT_LT((so3::hat(v) * w - v.cross(w)).norm(), 1e-15);
  EXPECT_EQ(so3::hat(v).transpose(), -so3::hat(v));
}

TEST(So3, CayleyClosedFormMatchesDefinition) {
  // cay(x) = (I - x^/2)^-1 (I + x^/2), and the closed forms of dcay, dcay^-1 of eq. (14).
  for (const Vector3& x : sample_points()) {
    const Matrix3 X = so3::hat(x);
    const Matrix3 definition =
        (Matrix3::Identity() - 0.5 * X).inverse() * (Matrix3::Identity() + 0.5 * X);
    EXPECT_LT(max_abs(so3::cay(x) - definition), 1e-14);
    const Matrix3 y = so3::hat(Vector3(0.2, -0.5, 0.9));
    const Matrix3 dcay_y =
        (Matrix3::Identity() - 0.5 * X).inverse() * y * (Matrix3::Identity() + 0.5 * X).inverse();
    EXPECT_LT((so3::vee(dcay_y) - so3::dcay(x) * so3::vee(y)).norm(), 1e-14);
    const Matrix3 dcay_inverse_y =
        (Matrix3::Identity() - 0.5 * X) * y * (Matrix3::Identity() + 0.5 * X);
    EXPECT_LT((so3::vee(dcay_inverse_y) - so3::dcay_inverse(x) * so3::vee(y)).norm(), 1e-14);
  }
}

TEST(So3, ExpSeriesMatchesEq13) {
  // dexp and dexp^-1 against their series (13) truncated far out, at moderate angles.
  const Vector3 x(0.4, -0.3, 0.5);
  const Matrix3 ad = so3::hat(x);
  Matrix3 dexp_series = Matrix3::Zero(), dexp_inverse_series = Matrix3::Zero();
  Matrix3 power = Matrix3::Identity();
  double factorial = 1.0;
  // Bernoulli numbers B_0..B_20 (B_1 = -1/2, odd ones beyond are zero).
  const double bernoulli[] = {1.0,           -0.5, 1.0 / 6,       0, -1.0 / 30,      0, 1.0 / 42, 0,
                              -1.0 / 30,     0,    5.0 / 66,      0, -691.0 / 2730,  0, 7.0 / 6,  0,
                              -3617.0 / 510, 0,    43867.0 / 798, 0, -174611.0 / 330};
  for (int j = 0; j <= 20; ++j) {
    dexp_series += power / (factorial * (j + 1));
    dexp_inverse_series += bernoulli[j] / factorial * power;
    power = power * ad;
    factorial *= (j + 1);
  }
  EXPECT_LT(max_abs(dexp_series - so3::dexp(x)), 1e-15);
  EXPECT_LT(max_abs(dexp_inverse_series - so3::dexp_inverse(x)), 1e-15);
}

TEST(So3, LogNearHalfTurnKeepsAxisAndSign) {
  const Vector3 axis = Vector3(0.3, -0.8, 0.52).normalized();
  for (double gap : {1e-3, 1e-6, 1e-8, 1e-10}) {
    const Vector3 x = (M_PI - gap) * axis;
    const Vector3 y = so3::log(so3::exp(x));
    EXPECT_LT((y - x).norm(), 1e-13) << gap;
  }
  // Exactly a half turn: either sign of the axis is a valid answer.
  const Vector3 y = so3::log(so3::exp(M_PI * axis));
  EXPECT_NEAR(y.norm(), M_PI, 1e-14);
  EXPECT_NEAR(std::abs(y.normalized().dot(axis)), 1.0, 1e-14);
}

TEST(So3, OptionalJacobianOutputsMatch) {
  const Vector3 x(0.4, 1.1, -0.6);
  Matrix3 J;
  so3::cay(x, &J);
  EXPECT_EQ(J, so3::dcay(x));
  so3::cay_inverse(so3::cay(x), &J);
  EXPECT_LT(max_abs(J - so3::dcay_inverse(x)), 1e-15);
  so3::exp(x, &J);
  EXPECT_LT(max_abs(J - so3::dexp(x)), 1e-15);
  so3::log(so3::exp(x), &J);
  EXPECT_LT(max_abs(J - so3::dexp_inverse(x)), 1e-14);
}

TEST(So3, InterpolateFollowsTheGeodesic) {
  const Matrix3 R_a = so3::exp(Vector3(0.2, -0.4, 0.9));
  const Matrix3 R_b = so3::exp(Vector3(-1.1, 0.3, 0.5));
  const Vector3 relative = so3::log(R_a.transpose() * R_b);
  EXPECT_LT(max_abs(so3::interpolate(R_a, R_b, 0.0) - R_a), 1e-15);
  EXPECT_LT(max_abs(so3::interpolate(R_a, R_b, 1.0) - R_b), 1e-14);
  Vector3 rotation;
  for (double s : {0.1, 0.37, 0.5, 0.9}) {
    const Matrix3 R = so3::interpolate(R_a, R_b, s, &rotation);
    EXPECT_LT((rotation - relative).norm(), 1e-15);
    // On the geodesic: the angle from R_a is s times the whole angle, to R_b the rest.
    EXPECT_NEAR(so3::angle_between(R_a, R), s * relative.norm(), 1e-13) << s;
    EXPECT_NEAR(so3::angle_between(R, R_b), (1.0 - s) * relative.norm(), 1e-13) << s;
    EXPECT_LT(max_abs(R.transpose() * R - Matrix3::Identity()), 1e-14);
  }
}

TEST(So3, HeadingIsTheYawOfTheBodyXAxis) {
  for (double yaw : {-3.0, -1.2, 0.0, 0.4, 2.9}) {
    const Matrix3 R_z = so3::exp(Vector3(0.0, 0.0, yaw));
    EXPECT_NEAR(so3::heading(R_z), yaw, 1e-14) << yaw;
    // A pitch and roll after the yaw (z-y-x order) leave it unchanged.
    const Matrix3 R = R_z * so3::exp(Vector3(0.0, 0.3, 0.0)) * so3::exp(Vector3(-0.2, 0.0, 0.0));
    EXPECT_NEAR(so3::heading(R), yaw, 1e-14) << yaw;
  }
}

}  // namespace
