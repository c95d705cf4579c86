// The SQP, IPOPT and NLopt backends on the same NLP: agreement on scenario A.
#include <gtest/gtest.h>

#include "dmoc/planner/solver/reference/reference_solvers.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

struct Result {
  SolveSummary summary;
  Trajectory x;
};

Result run(Backend backend, const ProblemDefinition& P) {
  Result r{{}, Trajectory(P.N)};
  TrajectoryNlp(P).initial_guess(r.x);
  r.summary = solve_with(backend, P, r.x, SolverOptions{});
  return r;
}

double knot_distance(const Trajectory& a, const Trajectory& b) {
  double worst = std::abs(a.h - b.h);
  for (int k = 0; k <= a.N; ++k) {
    worst = std::max(worst, (a.knots[k].p - b.knots[k].p).cwiseAbs().maxCoeff());
    worst = std::max(worst, so3::angle_between(a.knots[k].R, b.knots[k].R));
    worst = std::max(worst, (a.knots[k].u - b.knots[k].u).cwiseAbs().maxCoeff());
    worst = std::max(worst, (a.knots[k].alpha - b.knots[k].alpha).cwiseAbs().maxCoeff());
    if (k < a.N) worst = std::max(worst, (a.Omega[k] - b.Omega[k]).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(Backends, AllThreeAgreeOnScenarioA) {
  const ProblemDefinition P = dmoc::testing::scenario_a(16);
  const Result sqp = run(Backend::sqp, P);
  const Result ipopt = run(Backend::ipopt, P);
  const Result nlopt = run(Backend::nlopt, P);
  ASSERT_EQ(sqp.summary.status, SolveStatus::converged);
  ASSERT_EQ(ipopt.summary.status, SolveStatus::converged);
  ASSERT_EQ(nlopt.summary.status, SolveStatus::converged);
  for (const Result* other : {&ipopt, &nlopt}) {
    EXPECT_NEAR(other->summary.cost / sqp.summary.cost, 1.0, 1e-5);
    EXPECT_LE(knot_distance(sqp.x, other->x), 1e-4);
    EXPECT_LE(other->summary.max_violation, 1e-8);
  }
}

TEST(Backends, IpoptAgreesOnScenarioBAtTheSameLocalOptimum) {
  // B has several local optima; from the same guess both should take the same route.
  const ProblemDefinition P = dmoc::testing::scenario_b(16);
  const Result sqp = run(Backend::sqp, P);
  const Result ipopt = run(Backend::ipopt, P);
  ASSERT_EQ(sqp.summary.status, SolveStatus::converged);
  ASSERT_EQ(ipopt.summary.status, SolveStatus::converged);
  EXPECT_NEAR(ipopt.summary.cost / sqp.summary.cost, 1.0, 1e-5);
  EXPECT_LE(knot_distance(sqp.x, ipopt.x), 1e-4);
}

}  // namespace
