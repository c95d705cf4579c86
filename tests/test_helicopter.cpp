#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dmoc/core/helicopter.hpp"

namespace {

using dmoc::HelicopterParameters;
using dmoc::KnotForces;
using dmoc::Matrix32;
using dmoc::Vector2;
using dmoc::Vector3;

TEST(Helicopter, ForcesAreTheBasisTimesControls) {
  HelicopterParameters vehicle;
  const Vector2 u(12.0, -0.7), alpha(0.3, -0.2);
  KnotForces forces;
  dmoc::evaluate_knot_forces(vehicle, u, alpha, true, forces);
  EXPECT_LT((forces.torque - dmoc::F_Omega(vehicle, alpha) * u).norm(), 1e-15);
  EXPECT_LT((forces.force - dmoc::F_V(alpha) * u).norm(), 1e-15);
  EXPECT_EQ(forces.torque_d_u, dmoc::F_Omega(vehicle, alpha));
  EXPECT_EQ(forces.force_d_u, dmoc::F_V(alpha));
  // Section III-A entries at a known point.
  EXPECT_DOUBLE_EQ(forces.torque.x(), 0.2 * std::sin(-0.2) * 12.0);
  EXPECT_DOUBLE_EQ(forces.torque.y(), 0.2 * std::sin(0.3) * std::cos(-0.2) * 12.0);
  EXPECT_DOUBLE_EQ(forces.torque.z(), 0.4 * -0.7);
  EXPECT_DOUBLE_EQ(forces.force.y(), -std::sin(-0.2) * 12.0 + 0.7);
}

TEST(Helicopter, HoverBalancesGravity) {
  HelicopterParameters vehicle;
  KnotForces forces;
  dmoc::evaluate_knot_forces(vehicle, Vector2(vehicle.m * vehicle.g, 0.0), Vector2::Zero(), false,
                             forces);
  EXPECT_LT((forces.force + dmoc::gravity_force(vehicle)).norm(), 1e-15);
  EXPECT_LT(forces.torque.norm(), 1e-15);
}

TEST(Helicopter, AlphaDerivativesMatchFiniteDifferences) {
  HelicopterParameters vehicle;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const double e = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const Vector2 u(10.0 + 5.0 * uniform(random), uniform(random));
    const Vector2 alpha(uniform(random), uniform(random));
    KnotForces forces;
    dmoc::evaluate_knot_forces(vehicle, u, alpha, true, forces);
    Matrix32 torque_numeric, force_numeric;
    for (int i = 0; i < 2; ++i) {
      KnotForces plus, minus;
      dmoc::evaluate_knot_forces(vehicle, u, alpha + e * Vector2::Unit(i), false, plus);
      dmoc::evaluate_knot_forces(vehicle, u, alpha - e * Vector2::Unit(i), false, minus);
      torque_numeric.col(i) = (plus.torque - minus.torque) / (2 * e);
      force_numeric.col(i) = (plus.force - minus.force) / (2 * e);
    }
    EXPECT_LT((torque_numeric - forces.torque_d_alpha).norm(),
              1e-6 * forces.torque_d_alpha.norm() + 1e-9);
    EXPECT_LT((force_numeric - forces.force_d_alpha).norm(),
              1e-6 * forces.force_d_alpha.norm() + 1e-9);
  }
}

TEST(Helicopter, ValidateRejectsUnphysicalParameters) {
  EXPECT_EQ(dmoc::validate(HelicopterParameters{}), dmoc::Status::ok);
  auto broken = [](auto change) {
    HelicopterParameters vehicle;
    change(vehicle);
    return dmoc::validate(vehicle);
  };
  const dmoc::Status bad = dmoc::Status::invalid_parameters;
  EXPECT_EQ(broken([](auto& v) { v.m = 0.0; }), bad);
  EXPECT_EQ(broken([](auto& v) { v.m = NAN; }), bad);
  EXPECT_EQ(broken([](auto& v) { v.inertia(0, 0) = -1.0; }), bad);
  EXPECT_EQ(broken([](auto& v) { v.inertia(0, 1) = 0.01; }), bad);  // not symmetric
  EXPECT_EQ(broken([](auto& v) { v.d_t = INFINITY; }), bad);
  EXPECT_EQ(broken([](auto& v) { v.bounds.u_c_min = 50.0; }), bad);
  EXPECT_EQ(broken([](auto& v) { v.body.sphere_count = 99; }), bad);
}

}  // namespace
