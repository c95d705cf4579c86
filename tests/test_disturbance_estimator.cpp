// The disturbance estimator on its own: a constant force is found from velocities and
// applied forces, an outlier is forgotten, the estimate is bounded, and the goal integral
// waits for a slow vehicle and stays within its limit.
#include <gtest/gtest.h>

#include "dmoc/planner/horizon/disturbance_estimator.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

// A vehicle of mass m pushed by the rotors' hover force plus `wind`, measured every dt.
struct Drift {
  HelicopterParameters vehicle;
  Vector3 wind;
  ContinuousState state;
  Vector3 hover() const { return Vector3(0.0, 0.0, vehicle.m * vehicle.g); }
  void step(double dt) { state.v += dt * wind / vehicle.m; }
};

TEST(DisturbanceEstimator, FindsAConstantForceAndForgetsAnOutlier) {
  Drift drift{HelicopterParameters{}, Vector3(0.4, -0.2, 0.1), ContinuousState{}};
  DisturbanceEstimator estimator;
  double t = 0.0;
  for (int i = 0; i < 200; ++i, t += 0.01) {  // 2 s, four time constants
    estimator.observe(drift.vehicle, drift.state, t, drift.hover(), nullptr);
    drift.step(0.01);
  }
  EXPECT_LT((estimator.disturbance() - drift.wind).norm(), 0.02 * drift.wind.norm());
  const Vector3 before = estimator.disturbance();
  ContinuousState absurd = drift.state;
  absurd.v.x() += 1e6;  // 10^8 m/s^2 of unexplained force
  estimator.observe(drift.vehicle, absurd, t, drift.hover(), nullptr);
  EXPECT_EQ(estimator.disturbance(), before);
  estimator.observe(drift.vehicle, drift.state, t + 0.01, drift.hover(), nullptr);
  EXPECT_LT((estimator.disturbance() - before).norm(), 0.01);  // the outlier was not kept
}

TEST(DisturbanceEstimator, IsBoundedByItsFractionOfWeight) {
  Drift drift{HelicopterParameters{}, Vector3(5.0, 0.0, 0.0), ContinuousState{}};  // 0.5 m g
  DisturbanceEstimatorOptions options;
  options.max_fraction = 0.3;
  DisturbanceEstimator estimator(options);
  for (int i = 0; i < 300; ++i) {
    estimator.observe(drift.vehicle, drift.state, 0.01 * i, drift.hover(), nullptr);
    drift.step(0.01);
  }
  EXPECT_NEAR(estimator.disturbance().norm(), 0.3 * drift.vehicle.m * drift.vehicle.g, 1e-9);
}

TEST(DisturbanceEstimator, TheGoalIntegralWaitsForASlowVehicleAndIsLimited) {
  const HelicopterParameters vehicle;
  const Vector3 goal(0.0, 0.0, 3.0);
  const Vector3 hover(0.0, 0.0, vehicle.m * vehicle.g);
  DisturbanceEstimator estimator;
  ContinuousState state;
  state.p = Vector3(0.0, 0.0, 2.0);  // 1 m below the goal
  state.v = Vector3(0.5, 0.0, 0.0);  // too fast: no integral
  for (int i = 0; i < 50; ++i)
    estimator.observe(vehicle, state, 0.01 * i, hover, &goal);
  EXPECT_EQ(estimator.goal_correction(), Vector3::Zero());
  state.v.setZero();
  estimator.observe(vehicle, state, 0.5, hover, nullptr);  // no goal given: none either
  EXPECT_EQ(estimator.goal_correction(), Vector3::Zero());
  estimator.observe(vehicle, state, 0.51, hover, &goal);
  EXPECT_NEAR(estimator.goal_correction().z(), 0.3 * 0.01 * 1.0, 1e-12);  // gain dt error
  for (int i = 0; i < 1000; ++i)
    estimator.observe(vehicle, state, 0.52 + 0.01 * i, hover, &goal);
  EXPECT_NEAR(estimator.goal_correction().norm(), 0.5, 1e-12);  // at its limit
  estimator.reset_goal_correction();
  EXPECT_EQ(estimator.goal_correction(), Vector3::Zero());
}

}  // namespace
