// The planner's NLP and interior-point SQP on scenarios A and B.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/planner/problem/plan_shape.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "nlp_checks.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

using dmoc::testing::all_constraints;
using dmoc::testing::dense_jacobian;
using dmoc::testing::disturbed_guess;
using dmoc::testing::scenario_a;
using dmoc::testing::scenario_b;

// Terrain over scenario A's region: a wavy ground at z ~ -1.5 and a hill across the
// straight route, sampled at 0.2 m.
const SignedDistanceField& test_terrain() {
  static const SignedDistanceField field = [] {
    GridGeometry g;
    g.resolution = 0.2;
    g.origin = Vector3(-3.0, -4.0, -3.0);
    g.nx = 85;
    g.ny = 65;
    g.nz = 40;
    std::vector<std::uint8_t> occupied(g.size());
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const Vector3 c = g.origin + g.resolution * Vector3(i, j, k);
          const double ground = -1.5 + 0.3 * std::sin(0.7 * c.x()) * std::cos(0.5 * c.y());
          const bool hill = (c - Vector3(5.0, 2.5, -1.0)).norm() < 2.5;
          occupied[g.index(i, j, k)] = c.z() < ground || hill;
        }
    return SignedDistanceField::from_occupancy(g, occupied);
  }();
  return field;
}

ProblemDefinition with_terrain(ProblemDefinition P) {
  P.vehicle.body.sphere_count = 2;
  P.vehicle.body.spheres[0] = {Vector3(0.15, 0.0, 0.0), 0.35};
  P.vehicle.body.spheres[1] = {Vector3(-0.35, 0.0, 0.0), 0.2};
  P.terrain.field = &test_terrain();
  P.terrain.safety_distance = 0.3;
  P.ceiling = 4.0;
  P.corridor = {true, -1.0, 11.0, -2.0, 7.0};
  return P;
}

TEST(PlannerNlp, JacobianMatchesFiniteDifferences) {
  std::mt19937 random(1);
  for (ProblemDefinition P : {scenario_a(6), scenario_b(6), with_terrain(scenario_a(6))}) {
    // The paper's end conditions (average velocities of the end segments) ...
    P.boundary.exact_initial_velocity = false;
    P.boundary.exact_final_velocity = false;
    ProblemDefinition Q = P;
    Q.tilt_max = 0.6;
    Q.Omega_max = 3.0;
    Q.speed_max = 6.0;
    Q.boundary.terminal_rotation = TerminalRotation::yaw_only;
    Q.boundary.yaw_final = 0.3;
    // ... and exact end velocities (the discrete Legendre transform at t_0 and t_N).
    Q.boundary.exact_initial_velocity = true;
    Q.boundary.exact_final_velocity = true;
    Q.boundary.Omega_initial = Vector3(0.3, -0.2, 0.5);
    Q.boundary.velocity_initial = Vector3(1.0, -0.5, 0.3);
    Q.boundary.Omega_final = Vector3(-0.1, 0.4, 0.2);
    Q.boundary.velocity_final = Vector3(0.6, 0.2, -0.4);
    // Held initial controls and duration (receding-horizon windows): equality rows.
    Q.boundary.fix_initial_controls = true;
    Q.boundary.u_initial = Vector2(9.0, 0.2);
    Q.boundary.alpha_initial = Vector2(0.05, -0.02);
    Q.duration = 3.0;
    Q.hold_duration = true;
    ProblemDefinition P_collocation = P, Q_collocation = Q, P_exponential = P, Q_exponential = Q;
    ProblemDefinition P_simpson = P, Q_simpson = Q;
    P_collocation.transcription = Transcription::trapezoidal;
    Q_collocation.transcription = Transcription::trapezoidal;
    P_exponential.transcription = Transcription::exponential_dmoc;
    Q_exponential.transcription = Transcription::exponential_dmoc;
    P_simpson.transcription = Transcription::hermite_simpson;
    Q_simpson.transcription = Transcription::hermite_simpson;
    for (const ProblemDefinition& problem :
         {P, Q, P_collocation, Q_collocation, P_exponential, Q_exponential, P_simpson, Q_simpson}) {
      SCOPED_TRACE(to_string(problem.transcription));
      TrajectoryNlp nlp(problem);
      const Trajectory x = disturbed_guess(nlp, random);
      const Eigen::MatrixXd J = dense_jacobian(nlp, x);
      const Eigen::MatrixXd numeric = dmoc::testing::numeric_jacobian(nlp, x);
      EXPECT_LT((numeric - J).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, J.cwiseAbs().maxCoeff()));
    }
  }
}

// The end conditions of Cayley DMOC (the paper's average velocities or exact ones),
// exponential-map DMOC (exact ends), trapezoidal and Hermite-Simpson collocation.
class PlannerHessian : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannerHessian, CostGradientAndHessianMatchFiniteDifferences) {
  std::mt19937 random(2);
  ProblemDefinition P = with_terrain(scenario_b(6));
  P.weights = {0.7, 1.3, 0.4, 0.6, 0.5, 0.8};
  P.tilt_max = 0.6;
  P.Omega_max = 3.0;
  P.speed_max = 6.0;
  P.boundary.exact_initial_velocity = GetParam() != "average";
  P.boundary.exact_final_velocity = GetParam() != "average";
  if (GetParam() == "trapezoidal") P.transcription = Transcription::trapezoidal;
  if (GetParam() == "exponential") P.transcription = Transcription::exponential_dmoc;
  if (GetParam() == "hermite_simpson") P.transcription = Transcription::hermite_simpson;
  P.boundary.Omega_initial = Vector3(0.3, -0.2, 0.5);
  P.boundary.velocity_initial = Vector3(1.0, -0.5, 0.3);
  P.boundary.Omega_final = Vector3(-0.1, 0.4, 0.2);
  P.boundary.velocity_final = Vector3(0.6, 0.2, -0.4);
  // A path reference off the guess: positions and headings (PathReference).
  std::vector<Vector3> reference_p(P.N + 1);
  std::vector<double> reference_yaw(P.N + 1);
  std::uniform_real_distribution<double> spread(-1.0, 1.0);
  for (int k = 0; k <= P.N; ++k) {
    reference_p[k] =
        Vector3(10.0 * k / P.N, 5.0 * k / P.N, 2.0) + Vector3::Constant(spread(random));
    reference_yaw[k] = 2.0 * spread(random);
  }
  P.reference = {reference_p.data(), reference_yaw.data(), 0.9, 1.7};
  TrajectoryNlp nlp(P);
  const Trajectory x = disturbed_guess(nlp, random);
  const int n = nlp.variable_count(), m = nlp.equality_count() + nlp.inequality_count();
  std::vector<double> y(m);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (double& value : y)
    value = uniform(random);
  const double sigma = 0.8;
  const Eigen::MatrixXd H = dmoc::testing::dense_hessian(nlp, x, sigma, y);
  const Eigen::MatrixXd symmetric = dmoc::testing::numeric_hessian(nlp, x, sigma, y);
  // The cost gradient itself against differences of the cost.
  Trajectory plus(P.N), minus(P.N);
  std::vector<double> direction(n, 0.0), gradient(n);
  const double e = 1e-5;
  nlp.cost_gradient(x, gradient);
  for (int i = 0; i < n; ++i) {
    direction[i] = 1.0;
    nlp.retract(x, direction, e, plus);
    nlp.retract(x, direction, -e, minus);
    direction[i] = 0.0;
    EXPECT_NEAR((nlp.cost(plus) - nlp.cost(minus)) / (2 * e), gradient[i],
                1e-6 * std::max(1.0, std::abs(gradient[i])));
  }
  EXPECT_LT((symmetric - H).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, H.cwiseAbs().maxCoeff()));
}

INSTANTIATE_TEST_SUITE_P(Transcriptions, PlannerHessian,
                         ::testing::Values("average", "exact", "exponential", "trapezoidal",
                                           "hermite_simpson"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// The flight envelope's penalty: exactly zero, with a zero gradient, inside the limits;
// outside them its gradient and Hessian match central differences of the cost.
TEST(PlannerEnvelope, IsZeroInsideAndItsDerivativesMatchFiniteDifferencesOutside) {
  std::mt19937 random(5);
  ProblemDefinition P = scenario_b(8);
  P.weights = {0.7, 1.3, 0.4, 0.6, 0.5, 0.8};
  const TrajectoryNlp plain(P);
  const Trajectory x = disturbed_guess(plain, random);
  const int n = plain.variable_count();
  std::vector<double> plain_gradient(n), gradient(n);
  plain.cost_gradient(x, plain_gradient);

  ProblemDefinition inside = P;
  inside.envelope = {1e3, 1e3, 1.5, 1e4};
  const TrajectoryNlp roomy(inside);
  EXPECT_EQ(roomy.cost(x), plain.cost(x));
  roomy.cost_gradient(x, gradient);
  EXPECT_EQ(gradient, plain_gradient);

  // Limits the disturbed guess breaks at some knots and keeps at others.
  ProblemDefinition outside = P;
  outside.envelope = {0.9, 3.0, 0.25, 2.0};
  const TrajectoryNlp nlp(outside);
  ASSERT_EQ(nlp.hessian_pattern().size(), roomy.hessian_pattern().size());
  const PlanShape shape = plan_shape(P.vehicle, x);
  ASSERT_GT(shape.max_rate, 0.9);
  ASSERT_GT(shape.max_speed, 3.0);
  ASSERT_GT(shape.max_tilt, 0.25);
  EXPECT_GT(nlp.cost(x) - plain.cost(x), 1.0);
  nlp.cost_gradient(x, gradient);
  const double sigma = 0.8;
  std::vector<double> values(nlp.hessian_pattern().size());
  const std::vector<double> y(nlp.equality_count() + nlp.inequality_count(), 0.0);
  ASSERT_EQ(nlp.evaluate_hessian(x, sigma, y, values), Status::ok);
  std::vector<double> plain_values(values.size());
  ASSERT_EQ(plain.evaluate_hessian(x, sigma, y, plain_values), Status::ok);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);  // sigma * Hessian of the envelope term
  for (std::size_t e = 0; e < values.size(); ++e) {
    const Entry entry = nlp.hessian_pattern()[e];
    const double value = values[e] - plain_values[e];
    H(entry.row, entry.col) += value;
    if (entry.row != entry.col) H(entry.col, entry.row) += value;
  }
  Trajectory plus(P.N), minus(P.N);
  std::vector<double> direction(n, 0.0), g_plus(n), g_minus(n), p_plus(n), p_minus(n);
  Eigen::MatrixXd numeric(n, n);
  const double e = 1e-6;
  for (int i = 0; i < n; ++i) {
    direction[i] = 1.0;
    nlp.retract(x, direction, e, plus);
    nlp.retract(x, direction, -e, minus);
    direction[i] = 0.0;
    const double difference =
        (nlp.cost(plus) - plain.cost(plus) - nlp.cost(minus) + plain.cost(minus)) / (2 * e);
    EXPECT_NEAR(difference, gradient[i] - plain_gradient[i],
                1e-6 * std::max(1.0, std::abs(gradient[i])))
        << i;
    nlp.cost_gradient(plus, g_plus);
    nlp.cost_gradient(minus, g_minus);
    plain.cost_gradient(plus, p_plus);
    plain.cost_gradient(minus, p_minus);
    for (int j = 0; j < n; ++j)
      numeric(j, i) = sigma * (g_plus[j] - p_plus[j] - g_minus[j] + p_minus[j]) / (2 * e);
  }
  ASSERT_GT(H.cwiseAbs().maxCoeff(), 1.0);
  const Eigen::MatrixXd symmetric = 0.5 * (numeric + numeric.transpose());
  EXPECT_LT((symmetric - H).cwiseAbs().maxCoeff(), 1e-5 * H.cwiseAbs().maxCoeff());
}

TEST(PlannerNlp, ARestToRestGuessAcceleratesCruisesAndBrakesAlongItsPath) {
  // InitialGuess::acceleration > 0: arc length a t^2 / 2, then cruise, then the mirror,
  // over T = N h, on the polyline start -> waypoint -> goal.
  ProblemDefinition P = scenario_a(40);
  P.guess.waypoint_count = 1;
  P.guess.waypoints[0] = 0.5 * (P.boundary.p_initial + P.boundary.p_final) + Vector3(0, 0, 2);
  P.guess.duration = 8.0;
  P.guess.acceleration = 1.0;
  const Vector3 corner = P.guess.waypoints[0];
  const double L = (corner - P.boundary.p_initial).norm() + (P.boundary.p_final - corner).norm();
  TrajectoryNlp nlp(P);
  Trajectory x(P.N);
  nlp.initial_guess(x);
  const double T = x.duration();
  ASSERT_NEAR(T, 8.0, 1e-12);
  ASSERT_GT(T * T, 4.0 * L);  // long enough to cruise at a = 1
  const double cruise = 0.5 * (T - std::sqrt(T * T - 4.0 * L));
  const double first = (corner - P.boundary.p_initial).norm();
  auto at = [&](double s) {  // the point s along the polyline
    return s <= first
               ? Vector3(P.boundary.p_initial + (s / first) * (corner - P.boundary.p_initial))
               : Vector3(corner + ((s - first) / (L - first)) * (P.boundary.p_final - corner));
  };
  for (int k = 0; k <= P.N; ++k) {
    const double t = k * x.h;
    const double s = t <= cruise       ? 0.5 * t * t
                     : t >= T - cruise ? L - 0.5 * (T - t) * (T - t)
                                       : 0.5 * cruise * cruise + cruise * (t - cruise);
    EXPECT_NEAR((x.knots[k].p - at(s)).norm(), 0.0, 1e-9) << k;
  }
  // At rest at both ends: the first segment is a h^2 / 2 long.
  EXPECT_NEAR((x.knots[1].p - x.knots[0].p).norm(), 0.5 * x.h * x.h, 1e-12);
  // Too short for a = 1: triangular, at the acceleration that gets there (4 L / T^2):
  // half way at T / 2, an eighth of the way at T / 4.
  P.guess.duration = 2.0;
  TrajectoryNlp(P).initial_guess(x);
  ASSERT_NEAR(x.duration(), 2.0, 1e-12);
  ASSERT_LT(4.0, 4.0 * L);
  EXPECT_NEAR((x.knots[P.N / 2].p - at(0.5 * L)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((x.knots[P.N / 4].p - at(0.125 * L)).norm(), 0.0, 1e-9);
}

TEST(PlannerNlp, TrapezoidEffortPenalizesTheAlternatingMode) {
  // u_k = u + (-1)^k b: invisible to the forces h/4 (u_{k-1} + 2 u_k + u_{k+1}) and to the
  // midpoint average, but not to the trapezoid effort.
  const ProblemDefinition P = scenario_a(8);
  TrajectoryNlp nlp(P);
  Trajectory x(P.N);
  nlp.initial_guess(x);
  const double smooth = nlp.cost(x);
  const Vector2 b(1.5, 0.4);
  double midpoint_smooth = 0.0, midpoint_alternating = 0.0;
  for (int k = 0; k < P.N; ++k)
    midpoint_smooth += (0.5 * (x.knots[k].u + x.knots[k + 1].u)).squaredNorm();
  for (int k = 0; k <= P.N; ++k)
    x.knots[k].u += (k % 2 == 0 ? 1.0 : -1.0) * b;
  for (int k = 0; k < P.N; ++k) {
    midpoint_alternating += (0.5 * (x.knots[k].u + x.knots[k + 1].u)).squaredNorm();
  }
  EXPECT_NEAR(midpoint_alternating, midpoint_smooth, 1e-9);  // the midpoint rule is blind
  // Trapezoid: the mode adds h w_u |b|^2 sum c_k = h w_u |b|^2 N (cross terms cancel up to
  // the end weights).
  const double added = nlp.cost(x) - smooth;
  EXPECT_GT(added, 0.5 * x.h * P.weights.w_u * b.squaredNorm() * P.N);
  for (int k = 1; k < P.N; ++k) {
    const Vector2 forcing = x.knots[k - 1].u + 2.0 * x.knots[k].u + x.knots[k + 1].u;
    EXPECT_NEAR((forcing - 4.0 * Vector2(P.vehicle.m * P.vehicle.g, 0.0)).norm(), 0.0, 1e-12);
  }
}

struct Solved {
  SolveSummary summary;
  Trajectory x;
};

Solved solve(InteriorPointSolver& solver) {
  Solved out{{}, Trajectory(solver.nlp().problem().N)};
  solver.nlp().initial_guess(out.x);
  out.summary = solver.solve(out.x);
  return out;
}

class PlannerConvergence : public ::testing::TestWithParam<int> {};

TEST_P(PlannerConvergence, ScenarioAConverges) {
  InteriorPointSolver solver(scenario_a(GetParam()));
  const Solved s = solve(solver);
  EXPECT_EQ(s.summary.status, SolveStatus::converged);
  EXPECT_LE(s.summary.max_violation, 1e-8);
  EXPECT_LE(s.summary.iterations, 60);
  EXPECT_GT(s.x.duration(), 2.0);
  EXPECT_LT(s.x.duration(), 4.0);
}

TEST_P(PlannerConvergence, ScenarioBConvergesAndClearsTheSpheres) {
  const ProblemDefinition P = scenario_b(GetParam());
  InteriorPointSolver solver(P);
  const Solved s = solve(solver);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  EXPECT_LE(s.summary.max_violation, 1e-8);
  double closest = 1e9;
  for (int k = 0; k <= P.N; ++k) {
    for (int j = 0; j < 3; ++j) {
      closest = std::min(closest, (s.x.knots[k].p - P.spheres[j].center).norm() - 2.0);
    }
  }
  EXPECT_GE(closest, -1e-8);
  EXPECT_LE(closest, 1e-6);  // some sphere constraint is active: the route bends around it
}

INSTANTIATE_TEST_SUITE_P(Resolutions, PlannerConvergence, ::testing::Values(16, 32, 64, 128));

TEST(PlannerSolution, ResimulatedControlsReproduceThePlan) {
  const ProblemDefinition P = scenario_a(32);
  InteriorPointSolver solver(P);
  const Solved s = solve(solver);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  std::vector<Knot> knots(P.N + 1);
  std::vector<Vector3> Omega(P.N);
  for (int k = 0; k <= P.N; ++k) {
    knots[k].u = s.x.knots[k].u;
    knots[k].alpha = s.x.knots[k].alpha;
  }
  knots[0].R = s.x.knots[0].R;
  knots[0].p = s.x.knots[0].p;
  knots[1].p = s.x.knots[1].p;
  Omega[0] = s.x.Omega[0];
  ASSERT_EQ(simulate<Cayley>(P.vehicle, knots, Omega, s.x.h), Status::ok);
  double worst = 0.0;
  for (int k = 0; k <= P.N; ++k) {
    worst = std::max(worst, (knots[k].p - s.x.knots[k].p).norm());
    worst = std::max(worst, so3::angle_between(knots[k].R, s.x.knots[k].R));
  }
  EXPECT_LE(worst, 1e-8);
}

TEST(PlannerSolution, WarmResolveAfterMovingTheGoalIsFastAndAllocationFree) {
  for (int N : {16, 32, 64}) {
    ProblemDefinition P = scenario_a(N);
    InteriorPointSolver solver(P);
    Solved s = solve(solver);
    ASSERT_EQ(s.summary.status, SolveStatus::converged);
    P.boundary.p_final.y() += 0.5;
    ASSERT_EQ(solver.update_problem(P), Status::ok);
    const long before = dmoc::diagnostics::allocation_count();
    const SolveSummary warm = solver.solve(s.x, true);
    const long allocations = dmoc::diagnostics::allocation_count() - before;
    EXPECT_EQ(warm.status, SolveStatus::converged) << N;
    // A third of a cold solve's iterations at most (6 against 20 measured).
    EXPECT_LE(3 * warm.iterations, s.summary.iterations) << N;
    EXPECT_EQ(allocations, 0) << N;
    EXPECT_NEAR(s.x.knots[N].p.y(), 5.5, 1e-8);
  }
}

// A bound multiplier stored at a gap that reached 0 in round-off is +inf; a warm start
// from it must not put inf into the KKT matrix (the real-time windows' preparations failed
// with numerical_failure, cycle after cycle, when a plan held alpha_p at its bound).
TEST(PlannerSolution, AWarmStartReplacesNonFiniteMultipliers) {
  const ProblemDefinition P = scenario_b(16);  // with inequality rows
  InteriorPointSolver solver(P);
  Solved s = solve(solver);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  const VariableLayout& v = solver.nlp().variables();
  solver.multipliers().z_upper[v.alpha(8)] = std::numeric_limits<double>::infinity();
  solver.multipliers().z_lower[v.u(3)] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_GT(solver.nlp().inequality_count(), 0);
  solver.multipliers().v[0] = std::numeric_limits<double>::infinity();
  const SolveSummary warm = solver.solve(s.x, true);
  EXPECT_EQ(warm.status, SolveStatus::converged);
  EXPECT_TRUE(std::isfinite(solver.multipliers().z_upper[v.alpha(8)]));
  const SolveSummary prepared = solver.prepare(s.x, 1e-5);
  EXPECT_EQ(prepared.status, SolveStatus::real_time_step);
}

TEST(PlannerSolution, UpdatedBoundsTakeEffect) {
  ProblemDefinition P = scenario_a(16);
  InteriorPointSolver solver(P);
  Solved s = solve(solver);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  ASSERT_GT(s.x.h, 0.15);
  P.h_max = 0.15;  // a shorter step bound on the same structure
  ASSERT_EQ(solver.update_problem(P), Status::ok);
  EXPECT_EQ(solver.nlp().upper_bounds()[solver.nlp().variables().h()], 0.15);
  solver.nlp().initial_guess(s.x);
  const SolveSummary again = solver.solve(s.x);
  EXPECT_EQ(again.status, SolveStatus::converged);
  EXPECT_LE(s.x.h, 0.15 + 1e-12);
}

TEST(PlannerSolution, IterationAndDeadlineLimitsReturnTheBestIterate) {
  const ProblemDefinition P = scenario_a(32);
  SolverOptions options;
  options.max_iterations = 3;
  InteriorPointSolver solver(P, options);
  Solved s = solve(solver);
  EXPECT_EQ(s.summary.status, SolveStatus::iteration_limit);
  EXPECT_EQ(s.summary.iterations, 3);
  EXPECT_TRUE(std::isfinite(s.summary.cost));
  options.max_iterations = 200;
  options.deadline_seconds = 0.0;
  InteriorPointSolver late(P, options);
  s = solve(late);
  EXPECT_EQ(s.summary.status, SolveStatus::deadline);
}

TEST(PlannerSolution, TiltAndAngularRateBoundsAreRespectedAndActive) {
  ProblemDefinition P = scenario_a(32);
  P.tilt_max = 0.15;
  P.Omega_max = 0.8;
  InteriorPointSolver solver(P);
  const Solved s = solve(solver);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  double max_tilt = 0.0, max_rate = 0.0;
  for (int k = 0; k <= P.N; ++k) {
    max_tilt = std::max(max_tilt, std::acos(std::clamp(s.x.knots[k].R(2, 2), -1.0, 1.0)));
    if (k < P.N) max_rate = std::max(max_rate, s.x.Omega[k].norm());
  }
  EXPECT_LE(max_tilt, 0.15 + 1e-6);
  EXPECT_LE(max_rate, 0.8 + 1e-6);
  EXPECT_GE(std::max(max_tilt / 0.15, max_rate / 0.8), 1.0 - 1e-4);  // at least one active
}

TEST(PlannerSolution, TerrainHillIsFlownAroundWithTheClearanceActive) {
  const ProblemDefinition P = with_terrain(scenario_a(32));
  InteriorPointSolver solver(P);
  const Solved s = solve(solver);
  ASSERT_EQ(s.summary.status, SolveStatus::converged);
  EXPECT_LE(s.summary.max_violation, 1e-8);
  // The smallest terrain clearance over knots and midpoints is zero: the hill shapes the
  // route.
  std::vector<double> c(solver.nlp().equality_count()), g(solver.nlp().inequality_count());
  ASSERT_EQ(solver.nlp().evaluate_constraints(s.x, c, g), Status::ok);
  double smallest = 1e9;
  for (double value : g)
    smallest = std::min(smallest, value);
  EXPECT_GE(smallest, -1e-8);
  EXPECT_LE(smallest, 1e-6);
  double closest_to_hill = 1e9;
  for (int k = 0; k <= P.N; ++k) {
    closest_to_hill = std::min(closest_to_hill, (s.x.knots[k].p - Vector3(5.0, 2.5, -1.0)).norm());
  }
  EXPECT_GT(closest_to_hill, 2.5 + 0.3);
  EXPECT_LT(closest_to_hill, 2.5 + 0.3 + 0.6);
}

// SolverOptions::profile times the solve by category without changing it: the same
// iterates, no allocation, every category of the rows there, none negative, and together
// no more than the solve's time.
TEST(PlannerSolution, AProfiledSolveTakesTheSameIteratesAndItsCategoriesFitItsTime) {
  ProblemDefinition P = with_terrain(scenario_a(32));
  InteriorPointSolver plain(P);
  SolverOptions options;
  options.profile = true;
  InteriorPointSolver profiled(P, options);
  const Solved a = solve(plain), b = solve(profiled);
  ASSERT_EQ(a.summary.status, SolveStatus::converged);
  EXPECT_EQ(a.summary.iterations, b.summary.iterations);
  EXPECT_EQ(a.summary.cost, b.summary.cost);
  for (int k = 0; k <= P.N; ++k)
    EXPECT_EQ(a.x.knots[k].p, b.x.knots[k].p) << k;
  EXPECT_EQ(a.summary.profile.sum(), 0.0);
  const SolveProfile& profile = b.summary.profile;
  for (int c = 0; c < kProfileCategories; ++c)
    EXPECT_GE(profile.seconds[c], -1e-12) << to_string(static_cast<ProfileCategory>(c));
  for (ProfileCategory c :
       {ProfileCategory::dynamics_values, ProfileCategory::dynamics_jacobian,
        ProfileCategory::dynamics_hessian, ProfileCategory::terrain_rows, ProfileCategory::cost,
        ProfileCategory::assembly, ProfileCategory::factorization, ProfileCategory::solves,
        ProfileCategory::line_search}) {
    EXPECT_GT(profile[c], 0.0) << to_string(c);
  }
  EXPECT_LE(profile.sum(), 1e-3 * b.summary.solve_ms + 1e-9);
  // Warm, after moving the goal: profiled and allocation-free.
  P.boundary.p_final.y() += 0.5;
  ASSERT_EQ(profiled.update_problem(P), Status::ok);
  Trajectory x = b.x;
  const long before = dmoc::diagnostics::allocation_count();
  const SolveSummary warm = profiled.solve(x, true);
  EXPECT_EQ(dmoc::diagnostics::allocation_count() - before, 0);
  EXPECT_EQ(warm.status, SolveStatus::converged);
  EXPECT_GT(warm.profile[ProfileCategory::factorization], 0.0);
}

TEST(PlannerSolution, NonFiniteInitialStateIsRejected) {
  const ProblemDefinition P = scenario_a(16);
  InteriorPointSolver solver(P);
  Trajectory x(P.N);
  solver.nlp().initial_guess(x);
  x.knots[3].p.x() = NAN;
  EXPECT_EQ(solver.solve(x).status, SolveStatus::invalid_input);
  // NaN in the initial state of the problem itself.
  ProblemDefinition bad = P;
  bad.boundary.Omega_initial.y() = NAN;
  ASSERT_EQ(solver.update_problem(bad), Status::ok);
  solver.nlp().initial_guess(x);
  EXPECT_EQ(solver.solve(x).status, SolveStatus::invalid_input);
  bad.boundary.Omega_initial.y() = 0.0;
  bad.boundary.R_initial(0, 1) = INFINITY;
  ASSERT_EQ(solver.update_problem(bad), Status::ok);
  EXPECT_EQ(solver.solve(x).status, SolveStatus::invalid_input);
}

}  // namespace
