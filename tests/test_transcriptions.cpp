// Transcriptions of problem (18) on the same SQP (problem.hpp, Transcription): trapezoidal
// collocation against IPOPT on the same NLP, against Cayley DMOC at fine N, and the
// consumers of its knot velocities (defect check, state_at, resampling, coarse-to-fine).
// Its derivatives are checked with the others in test_planner (PlannerNlp, PlannerHessian).
#include <gtest/gtest.h>

#include <cmath>

#include "dmoc/core/so3.hpp"
#include "dmoc/planner/coarse_to_fine.hpp"
#include "dmoc/planner/defect_check.hpp"
#include "dmoc/planner/reference_solvers.hpp"
#include "dmoc/planner/resolution.hpp"
#include "dmoc/planner/solver.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

ProblemDefinition trapezoidal(ProblemDefinition P) {
  P.transcription = Transcription::trapezoidal;
  return P;
}

struct Solved {
  Trajectory x;
  SolveSummary summary;
};

Solved solve(const ProblemDefinition& P) {
  InteriorPointSolver solver(P);
  Solved s{Trajectory(P.N), {}};
  solver.nlp().initial_guess(s.x);
  s.summary = solver.solve(s.x);
  return s;
}

ProblemDefinition exponential(ProblemDefinition P) {
  P.transcription = Transcription::exponential_dmoc;
  return P;
}

TEST(Transcriptions, EachTranscriptionIsTheSameNlpForIpoptAndTheSqp) {
  for (const ProblemDefinition& P :
       {trapezoidal(dmoc::testing::scenario_a(24)), exponential(dmoc::testing::scenario_a(24))}) {
    SCOPED_TRACE(to_string(P.transcription));
    const Solved sqp = solve(P);
    ASSERT_EQ(sqp.summary.status, SolveStatus::converged);
    EXPECT_EQ(sqp.x.transcription, P.transcription);
    EXPECT_LT(sqp.summary.max_violation, 1e-8);
    Trajectory x(P.N);
    TrajectoryNlp(P).initial_guess(x);
    const SolveSummary ipopt = solve_with(Backend::ipopt, P, x, SolverOptions{});
    ASSERT_EQ(ipopt.status, SolveStatus::converged);
    EXPECT_NEAR(ipopt.cost, sqp.summary.cost, 1e-6 * sqp.summary.cost);
    EXPECT_NEAR(x.h, sqp.x.h, 1e-6);
    const bool velocities = P.transcription == Transcription::trapezoidal;
    for (int k = 0; k < (velocities ? P.N + 1 : P.N); ++k) {
      if (velocities) {
        EXPECT_LT((x.v[k] - sqp.x.v[k]).norm(), 1e-4) << k;
      }
      EXPECT_LT((x.Omega[k] - sqp.x.Omega[k]).norm(), 1e-4) << k;
    }
  }
}

TEST(Transcriptions, ExponentialDmocIsCheckedWithItsOwnLegendreTransform) {
  // The defect check and state_at read an exponential-map plan's velocities through
  // dexp^-1: read as a Cayley plan, the same knots fly further off themselves.
  const ProblemDefinition P = exponential(dmoc::testing::scenario_a(32));
  const Solved s = solve(P);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  const DefectCheckResult own = check_defects(P.vehicle, s.x);
  Trajectory misread = s.x;
  misread.transcription = Transcription::cayley_dmoc;
  const DefectCheckResult wrong = check_defects(P.vehicle, misread);
  ASSERT_EQ(own.status, Status::ok);
  EXPECT_LT(own.max_rate, wrong.max_rate);
  // Resampling keeps (10) of the exponential map exactly.
  Trajectory fine(48);
  resample(s.x, 0.0, s.x.duration(), 48, fine);
  EXPECT_EQ(fine.transcription, Transcription::exponential_dmoc);
  for (int j = 0; j < 48; ++j) {
    const Vector3 residual =
        so3::log(fine.knots[j].R.transpose() * fine.knots[j + 1].R) - fine.h * fine.Omega[j];
    EXPECT_LT(residual.norm(), 1e-12) << j;
  }
}

TEST(Transcriptions, CollocationAndDmocApproachTheSameOptimumAsNGrows) {
  // Both discretize the same continuous problem: their optima differ by their errors,
  // which fall with N.
  double gap[2], exponential_gap[2];
  int i = 0;
  for (int N : {16, 64}) {
    const Solved dmoc = solve(dmoc::testing::scenario_b(N));
    const Solved collocation = solve(trapezoidal(dmoc::testing::scenario_b(N)));
    const Solved exp_dmoc = solve(exponential(dmoc::testing::scenario_b(N)));
    ASSERT_EQ(dmoc.summary.status, SolveStatus::converged);
    ASSERT_EQ(collocation.summary.status, SolveStatus::converged);
    ASSERT_EQ(exp_dmoc.summary.status, SolveStatus::converged);
    gap[i] = std::abs(dmoc.summary.cost - collocation.summary.cost) / dmoc.summary.cost;
    exponential_gap[i++] = std::abs(dmoc.summary.cost - exp_dmoc.summary.cost) / dmoc.summary.cost;
  }
  EXPECT_LT(gap[1], 1e-3);        // 374.82 and 374.69 at N = 64
  EXPECT_LT(gap[1], gap[0] / 4);  // 377.3 and 380.0 at N = 16
  EXPECT_LT(exponential_gap[1], 1e-3);
  EXPECT_LT(exponential_gap[1], exponential_gap[0]);
}

TEST(Transcriptions, CollocationKnotVelocitiesAreWhatTheConsumersRead) {
  const ProblemDefinition P = trapezoidal(dmoc::testing::scenario_a(64));
  const Solved s = solve(P);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  // The defect check flies each segment from the knot's own velocities: a converged
  // plan at N = 64 is within tolerance (0.3 mm, 0.28 deg measured).
  const DefectCheckResult defect = check_defects(P.vehicle, s.x);
  ASSERT_EQ(defect.status, Status::ok);
  EXPECT_TRUE(defect.ok);
  EXPECT_LT(defect.max_position, 0.005);
  // state_at at a knot is the knot; resampling carries the velocities.
  for (int k : {0, 17, 40, 64}) {
    const ContinuousState state = state_at(P.vehicle, s.x, k * s.x.h);
    EXPECT_LT((state.v - s.x.v[k]).norm(), 1e-9) << k;
    EXPECT_LT((state.Omega - s.x.Omega[k]).norm(), 1e-9) << k;
  }
  Trajectory half(32);
  resample(s.x, 0.0, s.x.duration(), 32, half);
  EXPECT_TRUE(half.knot_velocities());
  for (int j = 0; j <= 32; ++j)
    EXPECT_LT((half.v[j] - s.x.v[2 * j]).norm(), 1e-9) << j;
  // The end conditions hold on the knots' velocities: at rest at both ends.
  EXPECT_LT(s.x.v[0].norm() + s.x.v[P.N].norm(), 1e-8);
  EXPECT_LT(s.x.Omega[0].norm() + s.x.Omega[P.N].norm(), 1e-8);
}

TEST(Transcriptions, CollocationCoarseToFineFindsTheColdOptimum) {
  const ProblemDefinition P = trapezoidal(dmoc::testing::scenario_b(64));
  const Solved cold = solve(P);
  ASSERT_EQ(cold.summary.status, SolveStatus::converged);
  CoarseToFineSolver solver(P, SolverOptions{}, 16);
  Trajectory x(P.N);
  const CoarseToFineSummary& result = solver.solve(x);
  ASSERT_EQ(result.final.status, SolveStatus::converged);
  EXPECT_EQ(result.levels, 3);
  EXPECT_NEAR(result.final.cost, cold.summary.cost, 1e-6 * cold.summary.cost);
  // The finest level starts from the resampled coarse plan and multipliers: fewer
  // iterations than the cold solve (15 against 68 measured).
  EXPECT_LT(result.level_iterations[2], cold.summary.iterations / 2);
}

}  // namespace
