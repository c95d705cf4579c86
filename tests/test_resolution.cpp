// Resampling on the group, receding-horizon shifts and coarse-to-fine solves.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/refine/multiplier_resampling.hpp"
#include "dmoc/planner/verify/defect_check.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

Trajectory solved(InteriorPointSolver& solver) {
  Trajectory x(solver.nlp().problem().N);
  solver.nlp().initial_guess(x);
  EXPECT_EQ(solver.solve(x).status, SolveStatus::converged);
  return x;
}

TEST(Resolution, ResampleKeepsReconstructionExactAndEndpoints) {
  InteriorPointSolver solver(dmoc::testing::scenario_a(16));
  const Trajectory x = solved(solver);
  Trajectory fine(45);
  resample(x, 0.0, x.duration(), 45, fine);
  EXPECT_NEAR(fine.duration(), x.duration(), 1e-12);
  for (int j = 0; j < fine.N; ++j) {
    Vector3 residual;
    ASSERT_EQ(reconstruction_residual<Cayley>(fine.knots[j].R, fine.knots[j + 1].R, fine.Omega[j],
                                              fine.h, residual),
              Status::ok);
    EXPECT_LT(residual.norm(), 1e-12);  // eq. (10) holds exactly on the new grid
  }
  EXPECT_LT((fine.knots[0].p - x.knots[0].p).norm(), 1e-12);
  EXPECT_LT((fine.knots[45].p - x.knots[16].p).norm(), 1e-12);
  EXPECT_LT(so3::angle_between(fine.knots[45].R, x.knots[16].R), 1e-12);
  // Rotations interpolate on the group: orthogonal to round-off.
  for (int j = 0; j <= fine.N; ++j) {
    EXPECT_LT((fine.knots[j].R.transpose() * fine.knots[j].R - Matrix3::Identity()).norm(), 1e-14);
  }
}

// state_at: at a knot, the knot's R and p and the exact (Legendre-transform) velocities,
// the same from either side; between knots, a velocity that agrees with the derivative of
// the sampled position (central differences), and body rates whose mean over a segment is
// the segment's rate of (10) (the attitude is sampled at that constant rate).
TEST(Resolution, StateAtGivesTheKnotsExactVelocitiesAndTheirDerivatives) {
  const ProblemDefinition problem = dmoc::testing::scenario_a(64);
  InteriorPointSolver solver(problem);
  const Trajectory x = solved(solver);
  const HelicopterParameters& vehicle = problem.vehicle;
  for (const int k : {1, 20, 40, 63}) {
    const ContinuousState at = state_at(vehicle, x, k * x.h);
    const SegmentVelocities before =
        segment_velocities<Cayley>(vehicle, x.knots[k - 1], x.knots[k], x.Omega[k - 1], x.h);
    EXPECT_LT((at.p - x.knots[k].p).norm(), 1e-12) << k;
    EXPECT_LT(so3::angle_between(at.R, x.knots[k].R), 1e-12) << k;
    EXPECT_LT((at.v - before.v_end).norm(), 1e-8) << k;  // (17): both sides agree
    EXPECT_LT((at.Omega - before.Omega_end).norm(), 1e-8) << k;
  }
  double worst_v = 0.0, worst_Omega = 0.0, speed = 0.0;
  constexpr double delta = 1e-5;
  for (double t = 0.3 * x.h; t < x.duration() - x.h; t += 0.77 * x.h) {
    const ContinuousState at = state_at(vehicle, x, t);
    const Vector3 v = (sample(x, t + delta).p - sample(x, t - delta).p) / (2 * delta);
    worst_v = std::max(worst_v, (at.v - v).norm());
    speed = std::max(speed, v.norm());
  }
  for (int k = 0; k < x.N; ++k) {
    // The mean of a linear rate, its midpoint value, is Omega_k + O(h^2): by the Cayley
    // form of the transform, I mean = (I3 + h^2 Omega Omega^T / 4) I Omega_k exactly.
    const Vector3 mean = state_at(vehicle, x, (k + 0.5) * x.h).Omega;
    const Vector3& Omega = x.Omega[k];
    const Vector3 I_Omega = vehicle.inertia * Omega;
    const Vector3 expected =
        vehicle.inertia.inverse() * (I_Omega + 0.25 * x.h * x.h * Omega * Omega.dot(I_Omega));
    worst_Omega = std::max(worst_Omega, (mean - expected).norm());
  }
  RecordProperty("worst_velocity_difference", std::to_string(worst_v));
  RecordProperty("worst_rate_difference", std::to_string(worst_Omega));
  EXPECT_GT(speed, 1.0);
  EXPECT_LT(worst_v, 0.05 * speed);
  EXPECT_LT(worst_Omega, 1e-9);
}

TEST(Resolution, ShiftByWholeKnotsReproducesThePlan) {
  InteriorPointSolver solver(dmoc::testing::scenario_a(16));
  const Trajectory x = solved(solver);
  Trajectory shifted(16);
  resample(x, 3 * x.h, 13 * x.h, 13, shifted);
  for (int j = 0; j <= 13; ++j) {
    EXPECT_LT((shifted.knots[j].p - x.knots[j + 3].p).norm(), 1e-12);
    EXPECT_LT(so3::angle_between(shifted.knots[j].R, x.knots[j + 3].R), 1e-12);
    EXPECT_LT((shifted.knots[j].u - x.knots[j + 3].u).norm(), 1e-12);
  }
}

TEST(Resolution, WarmReplanFromAShiftedPlanConvergesQuickly) {
  // Receding horizon: fly 0.4 s of the plan, replan from the state there to the same goal
  // with the same N (h free), warm-started from the shifted plan and multipliers.
  ProblemDefinition P = dmoc::testing::scenario_a(24);
  InteriorPointSolver solver(P);
  const Trajectory x = solved(solver);
  const double elapsed = 0.4;
  Trajectory shifted(P.N);
  resample(x, elapsed, x.duration() - elapsed, P.N, shifted);
  const ContinuousState there = state_at(P.vehicle, x, elapsed);  // exact end conditions
  P.boundary.R_initial = there.R;
  P.boundary.p_initial = there.p;
  P.boundary.Omega_initial = there.Omega;
  P.boundary.velocity_initial = there.v;
  InteriorPointSolver replanner(P);
  resample_multipliers(solver.nlp(), solver.multipliers(), x, elapsed, x.duration() - elapsed,
                       replanner.nlp(), replanner.multipliers());
  const SolveSummary summary = replanner.solve(shifted, true);
  EXPECT_EQ(summary.status, SolveStatus::converged);
  EXPECT_LE(summary.iterations, 12);
  // The replanned arrival time stays close to the remaining time of the first plan.
  EXPECT_NEAR(shifted.duration(), x.duration() - elapsed, 0.1);
}

TEST(Resolution, CoarseToFineFindsTheColdOptimum) {
  for (const ProblemDefinition& P :
       {dmoc::testing::scenario_a(64), dmoc::testing::scenario_b(32)}) {
    InteriorPointSolver cold(P);
    const Trajectory reference = solved(cold);
    CoarseToFineSolver solver(P, SolverOptions{}, 8);
    Trajectory x(P.N);
    const CoarseToFineSummary& summary = solver.solve(x);
    ASSERT_EQ(summary.final.status, SolveStatus::converged);
    EXPECT_GE(summary.levels, 3);
    EXPECT_EQ(summary.level_N.back(), P.N);
    EXPECT_NEAR(summary.final.cost / cold.nlp().cost(reference), 1.0, 1e-6);
    EXPECT_LE(summary.final.max_violation, 1e-8);
  }
}

// Profiled, a coarse-to-fine solve reports its levels' time by category, summed as their
// iterations are: none counted twice (within the whole solve's time).
TEST(Resolution, AProfiledCoarseToFineSolveReportsItsLevelsTime) {
  const ProblemDefinition P = dmoc::testing::scenario_b(32);
  SolverOptions options;
  options.profile = true;
  CoarseToFineSolver solver(P, options, 8);
  Trajectory x(P.N);
  const CoarseToFineSummary& summary = solver.solve(x);
  ASSERT_EQ(summary.final.status, SolveStatus::converged);
  ASSERT_GE(summary.levels, 3);
  const SolveProfile& profile = summary.final.profile;
  EXPECT_GT(profile[ProfileCategory::factorization], 0.0);
  EXPECT_GT(profile[ProfileCategory::other_rows], 0.0);  // the spheres and the floor
  EXPECT_LE(profile.sum(), 1e-3 * summary.final.solve_ms + 1e-9);
}

TEST(Resolution, ACoarseToFineDeadlineIsTheBudgetOfAllLevels) {
  // Scenario A over three levels: with no budget the first level stops at its deadline and
  // no finer level runs (the coarsest level's iterate is returned); with an ample one it
  // solves as without a deadline.
  const ProblemDefinition P = dmoc::testing::scenario_a(64);
  CoarseToFineSolver solver(P, SolverOptions{}, 8);
  Trajectory x(P.N);
  const CoarseToFineSummary& none = solver.solve(x, 0.0);
  EXPECT_EQ(none.final.status, SolveStatus::deadline);
  EXPECT_LE(none.level_iterations[0], 1);
  for (std::size_t l = 1; l < none.level_iterations.size(); ++l)
    EXPECT_EQ(none.level_iterations[l], 0) << l;
  EXPECT_EQ(x.N, none.level_N[0]);
  const CoarseToFineSummary& ample = solver.solve(x, 60.0);
  ASSERT_EQ(ample.final.status, SolveStatus::converged);
  EXPECT_EQ(x.N, P.N);
  const int iterations = ample.final.iterations;
  EXPECT_EQ(solver.solve(x).final.iterations, iterations);
}

TEST(Resolution, CoarseToFineLevelsShareTheDurationRangeNotTheStep) {
  // A 67 m flight whose optimum lasts longer than 16 h_max: a 16-knot level with the
  // target's h range could not reach the goal in time.
  ProblemDefinition P = dmoc::testing::scenario_a(64);
  P.boundary.p_final = Vector3(60, 30, 2);
  P.h_max = 0.2;
  InteriorPointSolver cold(P);
  const Trajectory reference = solved(cold);
  ASSERT_GT(reference.duration(), 16 * P.h_max);
  CoarseToFineSolver solver(P, SolverOptions{}, 16);
  ASSERT_EQ(solver.level_count(), 3);
  for (int i = 0; i < solver.level_count(); ++i) {
    const ProblemDefinition& level = solver.level(i).nlp().problem();
    EXPECT_DOUBLE_EQ(level.N * level.h_min, P.N * P.h_min) << i;
    EXPECT_DOUBLE_EQ(level.N * level.h_max, P.N * P.h_max) << i;
  }
  Trajectory x(P.N);
  const CoarseToFineSummary& summary = solver.solve(x);
  ASSERT_EQ(summary.final.status, SolveStatus::converged);
  EXPECT_LE(summary.final.max_violation, 1e-8);
  // A local optimum of the same problem: these flights have several (here 786.2 against
  // the cold solve's 776.8, 6.56 s against 6.64).
  EXPECT_NEAR(summary.final.cost / cold.nlp().cost(reference), 1.0, 0.02);
  EXPECT_GT(x.duration(), 16 * P.h_max);
}

TEST(Resolution, RefinementSolvesAPlanAboveTheDefectToleranceAgainAtTwiceN) {
  // Scenario A at N = 16 flies 26 deg off its knots in its worst segment (check_defects);
  // the refinement level (N = 32, half the h range) from it resampled lands on the cold
  // N = 32 optimum of the same durations, and flies closer to its knots.
  const ProblemDefinition P = dmoc::testing::scenario_a(16);
  CoarseToFineSolver solver(P, SolverOptions{}, 8, 1e-2, true);
  EXPECT_EQ(solver.refinement_N(), 32);
  Trajectory x(32);
  EXPECT_EQ(solver.refine(x).status, SolveStatus::invalid_input);  // nothing solved yet
  ASSERT_EQ(solver.solve(x).final.status, SolveStatus::converged);
  EXPECT_EQ(&solver.plan_solver(), &solver.finest());
  const DefectCheckResult coarse = check_defects(P.vehicle, x);
  ASSERT_FALSE(coarse.ok);
  const SolveSummary refined = solver.refine(x);
  ASSERT_EQ(refined.status, SolveStatus::converged);
  EXPECT_EQ(x.N, 32);
  EXPECT_NE(&solver.plan_solver(), &solver.finest());
  const DefectCheckResult fine = check_defects(P.vehicle, x);
  EXPECT_LT(fine.max_attitude, coarse.max_attitude / 4);  // 26 -> 4.8 deg measured
  ProblemDefinition cold_problem = P;
  cold_problem.N = 32;
  cold_problem.h_min *= 0.5;
  cold_problem.h_max *= 0.5;
  InteriorPointSolver cold(cold_problem);
  Trajectory reference(32);
  cold.nlp().initial_guess(reference);
  const SolveSummary cold_summary = cold.solve(reference);
  ASSERT_EQ(cold_summary.status, SolveStatus::converged);
  EXPECT_NEAR(refined.cost, cold_summary.cost, 1e-6 * cold_summary.cost);
  EXPECT_NEAR(x.duration(), reference.duration(), 1e-6);
  // Warm from the resampled plan and multipliers: fewer iterations than the cold solve.
  EXPECT_LT(refined.iterations, cold_summary.iterations);
  // A capacity too small is refused, and leaves x alone.
  Trajectory small(16);
  EXPECT_EQ(solver.refine(small).status, SolveStatus::invalid_input);
}

}  // namespace
