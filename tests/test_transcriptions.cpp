// Transcriptions of problem (18) on the same SQP (problem.hpp, Transcription): trapezoidal
// and Hermite-Simpson collocation and exponential DMOC against IPOPT on the same NLP,
// against Cayley DMOC at fine N, the collocations' orders on a flown path, and the
// consumers of their knot velocities (defect check, state_at, resampling, coarse-to-fine).
// Its derivatives are checked with the others in test_planner (PlannerNlp, PlannerHessian).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/core/so3.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/solver/reference/reference_solvers.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/planner/verify/defect_check.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

ProblemDefinition trapezoidal(ProblemDefinition P) {
  P.transcription = Transcription::trapezoidal;
  return P;
}

struct Transcribed {
  Trajectory x;
  SolveSummary summary;
};

Transcribed solve(const ProblemDefinition& P) {
  InteriorPointSolver solver(P);
  Transcribed s{Trajectory(P.N), {}};
  solver.nlp().initial_guess(s.x);
  s.summary = solver.solve(s.x);
  return s;
}

ProblemDefinition exponential(ProblemDefinition P) {
  P.transcription = Transcription::exponential_dmoc;
  return P;
}

ProblemDefinition hermite_simpson(ProblemDefinition P) {
  P.transcription = Transcription::hermite_simpson;
  return P;
}

TEST(Transcriptions, EachTranscriptionIsTheSameNlpForIpoptAndTheSqp) {
  for (const ProblemDefinition& P :
       {trapezoidal(dmoc::testing::scenario_a(24)), exponential(dmoc::testing::scenario_a(24)),
        hermite_simpson(dmoc::testing::scenario_a(24))}) {
    SCOPED_TRACE(to_string(P.transcription));
    const Transcribed sqp = solve(P);
    ASSERT_EQ(sqp.summary.status, SolveStatus::converged);
    EXPECT_EQ(sqp.x.transcription, P.transcription);
    EXPECT_LT(sqp.summary.max_violation, 1e-8);
    Trajectory x(P.N);
    TrajectoryNlp(P).initial_guess(x);
    const SolveSummary ipopt = solve_with(Backend::ipopt, P, x, SolverOptions{});
    ASSERT_EQ(ipopt.status, SolveStatus::converged);
    EXPECT_NEAR(ipopt.cost, sqp.summary.cost, 1e-6 * sqp.summary.cost);
    EXPECT_NEAR(x.h, sqp.x.h, 1e-6);
    const bool velocities = has_knot_velocities(P.transcription);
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
  const Transcribed s = solve(P);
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
    const Transcribed dmoc = solve(dmoc::testing::scenario_b(N));
    const Transcribed collocation = solve(trapezoidal(dmoc::testing::scenario_b(N)));
    const Transcribed exp_dmoc = solve(exponential(dmoc::testing::scenario_b(N)));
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
  const Transcribed s = solve(P);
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
  for (const ProblemDefinition& P : {trapezoidal(dmoc::testing::scenario_b(64)),
                                     hermite_simpson(dmoc::testing::scenario_b(64))}) {
    SCOPED_TRACE(to_string(P.transcription));
    const Transcribed cold = solve(P);
    ASSERT_EQ(cold.summary.status, SolveStatus::converged);
    CoarseToFineSolver solver(P, SolverOptions{}, 16);
    Trajectory x(P.N);
    const CoarseToFineSummary& result = solver.solve(x);
    ASSERT_EQ(result.final.status, SolveStatus::converged);
    EXPECT_EQ(result.levels, 3);
    EXPECT_EQ(x.transcription, P.transcription);
    EXPECT_NEAR(result.final.cost, cold.summary.cost, 1e-6 * cold.summary.cost);
    // The finest level starts from the resampled coarse plan and multipliers: fewer
    // iterations than the cold solve (trapezoidal: 15 against 68 measured).
    EXPECT_LT(result.level_iterations[2], cold.summary.iterations / 2);
  }
}

TEST(Transcriptions, HermiteSimpsonLevelsAreEven) {
  // 40, 20, 10 and not 5: a level of odd N has no Hermite-Simpson pairing.
  CoarseToFineSolver solver(hermite_simpson(dmoc::testing::scenario_a(40)), SolverOptions{}, 4);
  ASSERT_EQ(solver.level_count(), 3);
  for (int i = 0; i < solver.level_count(); ++i)
    EXPECT_EQ(solver.level(i).nlp().problem().N % 2, 0) << i;
  EXPECT_EQ(solver.level(0).nlp().problem().N, 10);
  // The other transcriptions go on to 5.
  EXPECT_EQ(CoarseToFineSolver(dmoc::testing::scenario_a(40), SolverOptions{}, 4).level_count(), 4);
}

// The largest dynamics row of each kind (k % kinds) on knots sampled from a path flown by
// RK4 at 1 kHz under smooth controls: the local truncation error of the transcription.
std::array<double, 2> largest_rows_on_a_flown_path(Transcription transcription, int N) {
  ProblemDefinition P = dmoc::testing::scenario_a(N);
  P.transcription = transcription;
  const double T = 2.0, dt = 1e-3;
  auto controls = [](double t) {
    ControlInput c;
    c.u = Vector2(10.0 + 2.0 * std::sin(2.0 * t), 0.3 * std::cos(3.0 * t));
    c.alpha = Vector2(0.1 * std::sin(1.5 * t), -0.08 * std::cos(2.5 * t));
    return c;
  };
  ContinuousState state;
  state.v = Vector3(1.0, -0.5, 0.2);
  state.Omega = Vector3(0.2, -0.1, 0.4);
  TrajectoryNlp nlp(P);
  Trajectory x(N);
  x.N = N;
  x.h = T / N;
  x.transcription = transcription;
  const int steps = static_cast<int>(std::lround(x.h / dt));
  for (int k = 0; k <= N; ++k) {
    const ControlInput c = controls(k * x.h);
    x.knots[k].R = state.R;
    x.knots[k].p = state.p;
    x.knots[k].u = c.u;
    x.knots[k].alpha = c.alpha;
    x.v[k] = state.v;
    x.Omega[k] = state.Omega;
    for (int i = 0; i < steps && k < N; ++i) {
      const double t = k * x.h + i * dt;
      EXPECT_EQ(rk4_step(P.vehicle, state, controls(t), controls(t + 0.5 * dt), controls(t + dt),
                         dt, true, state),
                Status::ok);
    }
  }
  std::vector<double> c(nlp.equality_count()), g(nlp.inequality_count());
  EXPECT_EQ(nlp.evaluate_constraints(x, c, g), Status::ok);
  const int kinds = transcription == Transcription::hermite_simpson ? 2 : 1;
  std::array<double, 2> largest = {0.0, 0.0};
  for (int k = 0; k < N; ++k) {
    const int row = nlp.rows().row(RowFamily::dynamics, k);
    for (int i = 0; i < 12; ++i)
      largest[k % kinds] = std::max(largest[k % kinds], std::abs(c[row + i]));
  }
  return largest;
}

TEST(Transcriptions, HermiteSimpsonRowsAreFourthOrderOnAFlownPath) {
  // Halving h: Simpson's rows (local error h^5) fall about 32x, the Hermite midpoint's
  // (h^4) 16x, the trapezoid's (h^3) 8x. A wrong chart rate or weight stops this.
  const auto simpson_coarse = largest_rows_on_a_flown_path(Transcription::hermite_simpson, 10);
  const auto simpson_fine = largest_rows_on_a_flown_path(Transcription::hermite_simpson, 20);
  const auto trapezoid_coarse = largest_rows_on_a_flown_path(Transcription::trapezoidal, 10);
  const auto trapezoid_fine = largest_rows_on_a_flown_path(Transcription::trapezoidal, 20);
  const double simpson = simpson_coarse[0] / simpson_fine[0];
  const double midpoint = simpson_coarse[1] / simpson_fine[1];
  const double trapezoid = trapezoid_coarse[0] / trapezoid_fine[0];
  std::printf("row ratios: Simpson %.1f, midpoint %.1f, trapezoid %.1f\n", simpson, midpoint,
              trapezoid);
  EXPECT_GT(simpson, 24.0);
  EXPECT_GT(midpoint, 12.0);
  EXPECT_LT(midpoint, 24.0);
  EXPECT_GT(trapezoid, 6.0);
  EXPECT_LT(trapezoid, 12.0);
  EXPECT_LT(simpson_fine[0], trapezoid_fine[0] / 20.0);
}

}  // namespace
