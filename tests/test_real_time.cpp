// The real-time iteration: exact re-integration of a plan, prepare/feedback steps that
// contract to the converged window solution, elastic terrain rows, no allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/planner/problem/reintegrate.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

// A receding-horizon window of scenario A: measured velocities at t_0 (Legendre), held
// initial controls and duration, yaw-only end, rate damping.
ProblemDefinition window_problem(int N) {
  ProblemDefinition P = dmoc::testing::scenario_a(N);
  P.boundary.exact_initial_velocity = true;
  P.boundary.terminal_rotation = TerminalRotation::yaw_only;
  P.boundary.Omega_initial = Vector3(0.05, -0.02, 0.1);
  P.boundary.velocity_initial = Vector3(0.5, 0.2, 0.1);
  P.boundary.fix_initial_controls = true;
  P.boundary.u_initial = Vector2(P.vehicle.m * P.vehicle.g, 0.0);
  P.weights.w_Omega = 1.0;
  P.duration = 4.0;
  P.hold_duration = true;
  return P;
}

double max_dynamics_residual(const TrajectoryNlp& nlp, const Trajectory& x) {
  std::vector<double> c(nlp.equality_count()), g(nlp.inequality_count());
  EXPECT_EQ(nlp.evaluate_constraints(x, c, g), Status::ok);
  // Every row but the final ones (p_N, Omega_{N-1}, velocity, yaw).
  double worst = 0.0;
  for (int i = 0; i < nlp.rows().dynamics_end(); ++i)
    worst = std::max(worst, std::abs(c[i]));
  return worst;
}

struct Converged {
  Trajectory x;
  SolveSummary summary;
};

Converged solve_converged(const ProblemDefinition& P) {
  SolverOptions options;
  InteriorPointSolver solver(P, options);
  Converged out{Trajectory(P.N), {}};
  solver.nlp().initial_guess(out.x);
  out.summary = solver.solve(out.x);
  return out;
}

TEST(Reintegration, ReproducesAConvergedPlanAndHoldsEveryDynamicsRow) {
  const ProblemDefinition P = window_problem(24);
  const Converged solved = solve_converged(P);
  ASSERT_EQ(solved.summary.status, SolveStatus::converged);
  Trajectory x(P.N);
  x.assign(solved.x);
  SimulationReport report;
  ASSERT_EQ(reintegrate(P, x, &report), Status::ok);
  TrajectoryNlp nlp(P);
  EXPECT_LE(max_dynamics_residual(nlp, x), 1e-9);
  // The solution held the same equations to 1e-8: the states agree to that order.
  double worst = 0.0;
  for (int k = 0; k <= P.N; ++k)
    worst = std::max(worst, (x.knots[k].p - solved.x.knots[k].p).norm());
  EXPECT_LE(worst, 1e-5);
}

TEST(RealTimeIteration, RepeatedAtAFixedStateContractsToTheConvergedSolution) {
  const ProblemDefinition P = window_problem(24);
  const Converged reference = solve_converged(P);
  ASSERT_EQ(reference.summary.status, SolveStatus::converged);
  // Start from the converged solution of a nearby problem (the goal 0.3 m away), as a
  // shifted previous window is.
  ProblemDefinition nearby = P;
  nearby.boundary.p_final += Vector3(0.0, 0.3, 0.0);
  InteriorPointSolver solver(nearby);
  Trajectory x(P.N);
  solver.nlp().initial_guess(x);
  ASSERT_EQ(solver.solve(x).status, SolveStatus::converged);
  ASSERT_EQ(solver.update_problem(P), Status::ok);
  std::vector<double> relative;
  for (int cycle = 0; cycle < 8; ++cycle) {
    ASSERT_EQ(solver.prepare(x, 1e-5).status, SolveStatus::real_time_step);
    const SolveSummary step = solver.feedback(P.boundary, x);
    ASSERT_EQ(step.status, SolveStatus::real_time_step);
    relative.push_back(std::abs(step.cost - reference.summary.cost) /
                       std::abs(reference.summary.cost));
  }
  // Measured: 3.4e-5 after one step, 1.1e-9 after two, then round-off (quadratic).
  EXPECT_LE(relative[2], 1e-6);
  EXPECT_LE(relative.back(), 1e-9);
  EXPECT_LT(relative[1], relative[0]);
}

// Ground at z = 0 under scenario A's region (0.25 m voxels), for terrain rows.
const SignedDistanceField& flat_ground() {
  static const SignedDistanceField field = [] {
    GridGeometry g;
    g.resolution = 0.25;
    g.origin = Vector3(-3.0, -3.0, -2.0);
    g.nx = 64;
    g.ny = 44;
    g.nz = 32;
    std::vector<std::uint8_t> occupied(g.size());
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          occupied[g.index(i, j, k)] = g.origin.z() + g.resolution * k < 0.0 ? 1 : 0;
    return SignedDistanceField::from_occupancy(g, occupied);
  }();
  return field;
}

// A window that must end 0.4 m above the ground with a 0.3 m body sphere and d_s = 0.5:
// its terminal knots cannot meet the clearance rows.
ProblemDefinition infeasible_near_ground(int N) {
  ProblemDefinition P = window_problem(N);
  P.boundary.p_initial = Vector3(0.0, 0.0, 2.0);
  P.boundary.p_final = Vector3(8.0, 4.0, 0.4);
  P.vehicle.body.sphere_count = 1;
  P.vehicle.body.spheres[0] = {Vector3::Zero(), 0.3};
  P.terrain.field = &flat_ground();
  P.terrain.safety_distance = 0.5;
  return P;
}

TEST(ElasticTerrainRows, KeepASubproblemSolvableThatPlainRowsMakeInfeasible) {
  const ProblemDefinition P = infeasible_near_ground(24);
  InteriorPointSolver plain(P);
  Trajectory x(P.N);
  plain.nlp().initial_guess(x);
  const SolveSummary without = plain.solve(x);
  EXPECT_NE(without.status, SolveStatus::converged);
  EXPECT_NE(without.status, SolveStatus::acceptable);

  SolverOptions options;
  options.elastic_penalty = 1e3;
  InteriorPointSolver elastic(P, options);
  elastic.nlp().initial_guess(x);
  const SolveSummary with = elastic.solve(x);
  ASSERT_EQ(with.status, SolveStatus::converged);
  // The violation paid is the geometric shortfall at the end: the voxel surface is at
  // z = -0.125 (top occupied centre -0.25), so 0.3 + 0.5 - (0.4 + 0.125) = 0.275 m.
  EXPECT_NEAR(with.elastic_max, 0.275, 0.01);
  EXPECT_NEAR(with.max_violation, with.elastic_max, 1e-6);
  EXPECT_LE((x.knots[P.N].p - P.boundary.p_final).norm(), 1e-7);  // equalities still hold
}

TEST(ElasticTerrainRows, RealTimeIterationContractsToTheElasticSolutionAllocatingNothing) {
  const ProblemDefinition P = infeasible_near_ground(24);
  SolverOptions options;
  options.elastic_penalty = 1e3;
  InteriorPointSolver reference(P, options);
  Trajectory converged(P.N);
  reference.nlp().initial_guess(converged);
  const SolveSummary solved = reference.solve(converged);
  ASSERT_EQ(solved.status, SolveStatus::converged);

  ProblemDefinition nearby = P;
  nearby.boundary.p_final += Vector3(0.0, 0.3, 0.0);
  InteriorPointSolver solver(nearby, options);
  Trajectory x(P.N);
  solver.nlp().initial_guess(x);
  ASSERT_EQ(solver.solve(x).status, SolveStatus::converged);
  ASSERT_EQ(solver.update_problem(P), Status::ok);
  double relative = 1.0;
  long allocations = 0;
  for (int cycle = 0; cycle < 8; ++cycle) {
    const long before = dmoc::diagnostics::allocation_count();
    const SolveSummary prepared = solver.prepare(x, 1e-5);
    const SolveSummary step = solver.feedback(P.boundary, x);
    allocations += dmoc::diagnostics::allocation_count() - before;
    ASSERT_EQ(prepared.status, SolveStatus::real_time_step);
    ASSERT_EQ(step.status, SolveStatus::real_time_step);
    relative = std::abs(step.cost - solved.cost) / std::abs(solved.cost);
  }
  EXPECT_LE(relative, 1e-6);
  EXPECT_EQ(allocations, 0);
}

TEST(RealTimeIteration, FeedbackWithoutPreparationIsRefused) {
  const ProblemDefinition P = window_problem(12);
  InteriorPointSolver solver(P);
  Trajectory x(P.N);
  solver.nlp().initial_guess(x);
  EXPECT_EQ(solver.feedback(P.boundary, x).status, SolveStatus::invalid_input);
  ASSERT_EQ(solver.prepare(x, 1e-5).status, SolveStatus::real_time_step);
  EXPECT_EQ(solver.feedback(P.boundary, x).status, SolveStatus::real_time_step);
  // One step per preparation: a second feedback on the same factor is refused.
  EXPECT_EQ(solver.feedback(P.boundary, x).status, SolveStatus::invalid_input);
  Trajectory bad(P.N);
  bad.assign(x);
  bad.knots[3].p.x() = NAN;
  EXPECT_EQ(solver.prepare(bad, 1e-5).status, SolveStatus::invalid_input);
  EXPECT_EQ(solver.feedback(P.boundary, x).status, SolveStatus::invalid_input);
}

}  // namespace
