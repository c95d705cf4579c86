// The continuous-time defect check: a discrete trajectory's segments flown by the
// continuous equations. Its defect shrinks at the discretization's local order, it finds
// a knot moved off the dynamics, and hover has none.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/planner/problem/plan_shape.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/planner/verify/defect_check.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

// A discrete trajectory of the Cayley DMOC equations over T = 2 s with smooth controls,
// started with continuous velocities through the Legendre transform.
Trajectory simulated(const HelicopterParameters& vehicle, double h) {
  const int N = static_cast<int>(std::lround(2.0 / h));
  Trajectory x(N);
  x.N = N;
  x.h = h;
  for (int k = 0; k <= N; ++k) {
    const double t = k * h;
    x.knots[k].u =
        Vector2(vehicle.m * vehicle.g * (1.0 + 0.2 * std::sin(1.3 * t)), 0.3 * std::cos(0.7 * t));
    x.knots[k].alpha = Vector2(0.1 * std::sin(0.9 * t), -0.08 * std::cos(1.1 * t + 0.3));
  }
  StepResult first;
  EXPECT_EQ(initial_step<Cayley>(vehicle, x.knots[0], x.knots[1].u, x.knots[1].alpha,
                                 Vector3(0.3, -0.2, 0.5), Vector3(1.0, 0.0, 0.5), h, {}, first),
            Status::ok);
  x.knots[1].p = first.p_next;
  x.Omega[0] = first.Omega;
  EXPECT_EQ(simulate<Cayley>(vehicle, std::span<Knot>(x.knots.data(), N + 1),
                             std::span<Vector3>(x.Omega.data(), N), h),
            Status::ok);
  return x;
}

TEST(DefectCheck, ShrinksAtThirdOrderPerSegmentOnTheDiscreteDynamics) {
  HelicopterParameters vehicle;
  vehicle.inertia = Vector3(0.05, 0.07, 0.09).asDiagonal();
  vehicle.external_force = Vector3(0.2, -0.1, 0.05);
  double position[3], attitude[3];
  const double h[3] = {0.08, 0.04, 0.02};
  for (int i = 0; i < 3; ++i) {
    const DefectCheckResult r = check_defects(vehicle, simulated(vehicle, h[i]));
    ASSERT_EQ(r.status, Status::ok);
    EXPECT_TRUE(r.ok);
    EXPECT_GE(r.steps, static_cast<int>(std::lround(2.0 / 1e-3)));
    position[i] = r.max_position;
    attitude[i] = r.max_attitude;
  }
  RecordProperty("max_position_m", std::to_string(position[0]) + " " + std::to_string(position[1]) +
                                       " " + std::to_string(position[2]));
  // One segment of a second-order method: O(h^3).
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(position[i] / position[i + 1], 6.0);
    EXPECT_LT(position[i] / position[i + 1], 10.0);
    EXPECT_GT(attitude[i] / attitude[i + 1], 6.0);
    EXPECT_LT(attitude[i] / attitude[i + 1], 10.0);
  }
}

TEST(DefectCheck, FindsAKnotMovedOffTheDynamics) {
  HelicopterParameters vehicle;
  Trajectory x = simulated(vehicle, 0.05);
  const double clean = check_defects(vehicle, x).max_position;
  x.knots[12].p.z() += 0.1;
  const DefectCheckResult r = check_defects(vehicle, x);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_FALSE(r.ok);
  // Segment 11 arrives 0.1 m off the moved knot; segment 12 leaves it with the velocity
  // the move implies, (p_12 - p_11)/h, and misses knot 13 by twice that.
  EXPECT_EQ(r.worst_segment, 12);
  EXPECT_NEAR(r.max_position, 0.2, 2.0 * clean + 1e-3);
}

TEST(DefectCheck, HoverHasNoneAndBadInputIsAStatus) {
  HelicopterParameters vehicle;
  Trajectory x(8);
  x.N = 8;
  x.h = 0.25;
  for (int k = 0; k <= 8; ++k) {
    x.knots[k].p = Vector3(1.0, 2.0, 3.0);
    x.knots[k].u = Vector2(vehicle.m * vehicle.g, 0.0);
  }
  for (int k = 0; k < 8; ++k)
    x.Omega[k].setZero();
  const DefectCheckResult r = check_defects(vehicle, x);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_TRUE(r.ok);
  EXPECT_LT(r.max_position, 1e-12);
  EXPECT_LT(r.max_rate, 1e-12);
  x.knots[3].u.x() = std::nan("");
  EXPECT_NE(check_defects(vehicle, x).status, Status::ok);
  x.N = 0;
  EXPECT_EQ(check_defects(vehicle, x).status, Status::invalid_size);
}

// Scenario A solved: the optimum's defect falls with N (measured in the resolution study).
TEST(DefectCheck, ASolvedPlansDefectFallsWithN) {
  double position[2];
  const int N[2] = {16, 64};
  for (int i = 0; i < 2; ++i) {
    const ProblemDefinition P = dmoc::testing::scenario_a(N[i]);
    InteriorPointSolver solver(P);
    Trajectory x(N[i]);
    solver.nlp().initial_guess(x);
    ASSERT_EQ(solver.solve(x).status, SolveStatus::converged);
    const DefectCheckResult r = check_defects(P.vehicle, x);
    ASSERT_EQ(r.status, Status::ok);
    position[i] = r.max_position;
  }
  RecordProperty("max_position_m_N16_N64",
                 std::to_string(position[0]) + " " + std::to_string(position[1]));
  EXPECT_GT(position[0] / position[1], 8.0);  // per segment O(h^3): ~64 for 4x the knots
}

// Section IV's remark on boundary velocities, measured: scenario A (rest to rest) solved
// with exact end conditions (the Legendre transform at both ends) and with the paper's
// average velocities of the end segments, its optimal controls flown open loop from rest
// by the continuous equations. With the average conditions the first and last segments
// are pinned while their controls are free, so a vehicle at rest starts the plan with
// the wrong velocities and the replay error falls at first order in N; with exact ones it
// falls at second order.
TEST(OpenLoopReplay, FallsAtSecondOrderWithExactEndsAndFirstOrderWithTheAverageOnes) {
  const int N[3] = {32, 64, 128};
  double error[2][3];
  for (int exact = 0; exact < 2; ++exact) {
    for (int i = 0; i < 3; ++i) {
      ProblemDefinition P = dmoc::testing::scenario_a(N[i]);
      P.boundary.exact_initial_velocity = P.boundary.exact_final_velocity = exact == 1;
      InteriorPointSolver solver(P);
      Trajectory x(N[i]);
      solver.nlp().initial_guess(x);
      ASSERT_EQ(solver.solve(x).status, SolveStatus::converged);
      ContinuousState rest;
      rest.R = P.boundary.R_initial;
      rest.p = P.boundary.p_initial;
      const ReplayResult r = replay_open_loop(P.vehicle, x, rest);
      ASSERT_EQ(r.status, Status::ok);
      EXPECT_EQ(r.max_position, std::max(r.max_position, r.end_position));
      error[exact][i] = r.end_position;
    }
  }
  RecordProperty("average_end_error_m", std::to_string(error[0][0]) + " " +
                                            std::to_string(error[0][1]) + " " +
                                            std::to_string(error[0][2]));
  RecordProperty("exact_end_error_m", std::to_string(error[1][0]) + " " +
                                          std::to_string(error[1][1]) + " " +
                                          std::to_string(error[1][2]));
  for (int i = 0; i < 2; ++i) {
    // Doubling N: ~4x smaller with exact ends (3.9, 4.0 measured), ~2x with average ones
    // (2.2, 2.2).
    EXPECT_GT(error[1][i] / error[1][i + 1], 3.3) << N[i];
    EXPECT_LT(error[0][i] / error[0][i + 1], 2.7) << N[i];
    EXPECT_GT(error[0][i] / error[0][i + 1], 1.6) << N[i];
  }
  EXPECT_LT(error[1][2], 0.05 * error[0][2]);  // 0.25 against 6.3 m at N = 128
}

// What a pilot sees, on trajectories built to have it: level flight has no tilt, no
// sideslip, no zig-zag; a rolled knot, a knot yawed across the path, alternating controls
// and controls at their bound each show in their own measure.
TEST(PlanShape, MeasuresTiltSideslipAndZigZags) {
  const HelicopterParameters vehicle;
  const int N = 10;
  Trajectory x(N);
  x.N = N;
  x.h = 0.1;
  for (int k = 0; k <= N; ++k) {
    x.knots[k].p = Vector3(0.1 * k, 0.0, 2.0);  // 1 m/s along x
    x.knots[k].u = Vector2(vehicle.m * vehicle.g, 0.0);
    x.knots[k].alpha = Vector2(0.0, 0.1 * std::sin(0.3 * k));  // smooth
    if (k < N) x.Omega[k].setZero();
  }
  PlanShape level = plan_shape(vehicle, x);
  EXPECT_EQ(level.max_tilt, 0.0);
  EXPECT_EQ(level.max_sideslip, 0.0);
  EXPECT_EQ(level.u_psi_alternation, 0.0);
  EXPECT_EQ(level.alpha_r_alternation, 0.0);  // a smooth control's extremum is no zig-zag
  EXPECT_EQ(level.u_psi_at_bound, 0.0);

  x.knots[4].R = so3::exp(Vector3(0.3, 0.0, 0.0));       // rolled 0.3 rad
  x.knots[2].R = so3::exp(Vector3(0.0, 0.0, M_PI / 2));  // nose across the path
  for (int k = 0; k <= N; ++k)
    x.knots[k].u.y() = (k % 2 == 0 ? 1.0 : -1.0) * vehicle.bounds.u_psi_max;
  const PlanShape shaped = plan_shape(vehicle, x);
  EXPECT_NEAR(shaped.max_tilt, 0.3, 1e-12);
  EXPECT_NEAR(shaped.max_sideslip, 1.0, 1e-12);  // all of segment 2's 1 m/s is lateral
  EXPECT_EQ(shaped.u_psi_alternation, 1.0);      // alternating every knot
  EXPECT_EQ(shaped.u_psi_at_bound, 1.0);
  EXPECT_EQ(shaped.alpha_r_alternation, 0.0);
  // One knot off a smooth control is a zig-zag of 3 differences: 1 of the N - 2 counted.
  for (int k = 0; k <= N; ++k)
    x.knots[k].u.y() = 0.1 * k;
  x.knots[5].u.y() += 0.5;
  EXPECT_NEAR(plan_shape(vehicle, x).u_psi_alternation, 1.0 / (N - 2), 1e-12);
}

}  // namespace
