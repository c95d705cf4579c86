// Resampling on the group, receding-horizon shifts and coarse-to-fine solves.
#include <gtest/gtest.h>

#include "dmoc/planner/coarse_to_fine.hpp"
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
  start_from(x, elapsed, P.boundary);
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

}  // namespace
