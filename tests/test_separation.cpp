// Separation from other vehicles in the optimization (Separation, the `separation` rows):
// the neighbours' interpolated plans and the rows' derivatives against finite
// differences, and solved plans that keep their distance.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/problem/neighbours.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/planner/verify/separation_check.hpp"
#include "nlp_checks.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

// A neighbour flying p(t) = a + b t + c t^2 + d t^3 (sampled every dt from t = 0 with its
// velocities), hull a 0.5 m cube.
NeighbourPlan parabola(int id, const Vector3& a, const Vector3& b, const Vector3& c, int n,
                       double dt, const Vector3& d = Vector3::Zero()) {
  NeighbourPlan plan;
  plan.vehicle_id = id;
  plan.n = n;
  plan.dt = dt;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    plan.p[k] = a + b * t + c * t * t + d * t * t * t;
    plan.v[k] = b + 2.0 * c * t + 3.0 * d * t * t;
    plan.R[k] = Matrix3::Identity();
  }
  for (int i = 0; i < 8; ++i)
    plan.hull[i] = 0.25 * Vector3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  plan.hull_count = 8;
  return plan;
}

// Minimum over the knots of |S (p_k - q(t_k))| - (distance + r): >= 0 when separated.
double separation_margin(const Trajectory& x, const Separation& s) {
  double margin = 1e9;
  const Vector3 scale(1.0, 1.0, 1.0 / s.vertical_scale);
  for (int i = 0; i < s.neighbours->size(); ++i) {
    const NeighbourPlan& q = (*s.neighbours)[i];
    for (int k = 0; k <= x.N; ++k) {
      const Vector3 d = x.knots[k].p - q.position(s.start_time + k * x.h);
      margin = std::min(margin, scale.cwiseProduct(d).norm() - (s.distance + q.radius()));
    }
  }
  return margin;
}

TEST(Neighbours, TheInterpolantIsExactOnAParabolaAndItsDerivativesMatchDifferences) {
  const NeighbourPlan q =
      parabola(1, Vector3(1, 2, 3), Vector3(2, -1, 0.5), Vector3(0.3, 0.2, -0.4), 9, 0.25);
  const double e = 1e-6;
  for (double t : {0.1, 0.37, 1.0, 1.61, 1.99}) {
    const Vector3 exact =
        Vector3(1, 2, 3) + Vector3(2, -1, 0.5) * t + Vector3(0.3, 0.2, -0.4) * t * t;
    EXPECT_LT((q.position(t) - exact).norm(), 1e-12) << t;  // cubic Hermite holds quadratics
    EXPECT_LT((q.velocity(t) - (q.position(t + e) - q.position(t - e)) / (2 * e)).norm(), 1e-6);
    EXPECT_LT((q.acceleration(t) - (q.velocity(t + e) - q.velocity(t - e)) / (2 * e)).norm(), 1e-5);
  }
  // A cubic's jerk, 6 d (cubic Hermite holds cubics too), and one bent between samples
  // against differences (constant between them).
  const Vector3 d(0.2, -0.1, 0.3);
  const NeighbourPlan cubic =
      parabola(1, Vector3(1, 2, 3), Vector3(2, -1, 0.5), Vector3::Zero(), 9, 0.25, d);
  NeighbourPlan bent = q;
  bent.p[3] += Vector3(0.1, -0.2, 0.05);
  for (double t : {0.6, 0.8, 0.9}) {
    EXPECT_LT((cubic.jerk(t) - 6.0 * d).norm(), 1e-9) << t;
    const Vector3 jerk = (bent.acceleration(t + e) - bent.acceleration(t - e)) / (2 * e);
    EXPECT_GT(bent.jerk(t).norm(), 1.0);
    EXPECT_LT((bent.jerk(t) - jerk).norm(), 1e-4 * bent.jerk(t).norm()) << t;
  }
  EXPECT_EQ(bent.jerk(5.0), Vector3::Zero());
  // Beyond the ends: straight on at the end samples' velocities.
  EXPECT_LT((q.position(-1.0) - (q.p[0] - q.v[0])).norm(), 1e-12);
  EXPECT_LT((q.position(5.0) - (q.p[8] + 3.0 * q.v[8])).norm(), 1e-12);
  EXPECT_EQ(q.velocity(5.0), q.v[8]);
  EXPECT_EQ(q.acceleration(5.0), Vector3::Zero());
  // The allowance: within the plan, what a change of plan since it was sent may hide,
  // 1/2 a age^2 (to stale_after); past the end 1/2 a tau^2 more; silent neighbours grow
  // at stale_speed from stale_after on. (Not kept by Neighbours: no speed_bound, no skew.)
  const NeighbourAllowance policy;
  auto hidden = [](double age) { return 0.5 * 7.0 * std::min(age, 0.5) * std::min(age, 0.5); };
  EXPECT_NEAR(q.allowance(1.0, 0.2, policy), hidden(0.2), 1e-12);
  double rate = 0.0, curvature = 0.0;
  EXPECT_NEAR(q.allowance(3.0, 0.2, policy, &rate, &curvature), 0.5 * 7.0 + hidden(0.2), 1e-12);
  EXPECT_NEAR(rate, 7.0, 1e-12);
  EXPECT_NEAR(curvature, 7.0, 1e-12);
  EXPECT_NEAR(q.allowance(1.0, 2.5, policy), 15.0 * 2.0 + hidden(2.5), 1e-12);
  // Lost (silent past lost_after, 4.5 s): at rest where it has grown to, no farther.
  EXPECT_FALSE(q.silent(0.5, policy));
  EXPECT_TRUE(q.silent(0.51, policy));
  EXPECT_FALSE(q.lost(4.5, policy));
  EXPECT_TRUE(q.lost(4.51, policy));
  EXPECT_NEAR(q.allowance(1.0, 4.5, policy), 15.0 * 4.0 + hidden(4.5), 1e-12);
  EXPECT_NEAR(q.allowance(1.0, 100.0, policy), 15.0 * 4.0 + hidden(100.0), 1e-12);
  // One that holds stays past its plan's end: only its silence grows it.
  NeighbourPlan holding = q;
  holding.state = NeighbourState::holding;
  EXPECT_NEAR(holding.allowance(3.0, 0.2, policy, &rate, &curvature), hidden(0.2), 1e-12);
  EXPECT_EQ(rate, 0.0);
  EXPECT_NEAR(holding.allowance(3.0, 2.5, policy), 15.0 * 2.0 + hidden(2.5), 1e-12);
  // So does one whose plan ends at rest (a plan to a goal, or a hold); one just faster
  // than rest_speed at its end flies on, growing.
  NeighbourPlan at_rest = q;
  at_rest.v[8] = Vector3(0.0, 0.0, 0.99 * policy.rest_speed);
  EXPECT_NEAR(at_rest.allowance(3.0, 0.2, policy, &rate, &curvature), hidden(0.2), 1e-12);
  EXPECT_EQ(curvature, 0.0);
  at_rest.v[8] = Vector3(0.0, 0.0, 1.01 * policy.rest_speed);
  EXPECT_NEAR(at_rest.allowance(3.0, 0.2, policy), 0.5 * 7.0 + hidden(0.2), 1e-12);
}

TEST(Separation, RowsJacobianAndHessianMatchFiniteDifferences) {
  std::mt19937 random(5);
  Neighbours neighbours;
  // One crossing the straight route, one climbing along it whose plan ends at 1.5 s (later
  // knots see it flying on, with its allowance), both accelerating; a third slot vacant.
  // h is free, so the rows' dependence on t_k = start + k h is tested. The first flies a
  // cubic (its jerk is not zero: the segment sweep's d2e/dh2 sees it).
  neighbours.update(parabola(2, Vector3(5, -3, 1), Vector3(0, 2, 0.2), Vector3(0.1, 0.3, 0), 20,
                             0.3, Vector3(0.05, -0.04, 0.03)));
  neighbours.update(
      parabola(3, Vector3(1, 1, 0), Vector3(2, 1, 0.4), Vector3(-0.2, 0, 0.1), 6, 0.3));
  for (const bool segment_sweep : {false, true})
    for (Transcription transcription :
         {Transcription::cayley_dmoc, Transcription::hermite_simpson}) {
      SCOPED_TRACE(segment_sweep ? "segment sweep" : "constant sweep");
      ProblemDefinition P = dmoc::testing::scenario_a(6);
      P.transcription = transcription;
      P.separation = {3, &neighbours, 0.4, 1.2, 2.0};
      P.separation.segment_sweep = segment_sweep;
      // The passing rule's offset and the sweep on the first, the rows scaled.
      P.separation.offset[0] = Vector3(0.2, -0.4, 0.1);
      P.separation.sweep[0] = 0.3;
      P.separation.scale = 7.0;
      TrajectoryNlp nlp(P);
      EXPECT_EQ(nlp.elastic_rows().size(), 3u * 7u);
      const Trajectory x = dmoc::testing::disturbed_guess(nlp, random);
      ASSERT_GT(0.4 + x.N * x.h, (*P.separation.neighbours)[1].end() + x.h);  // knots past it
      const Eigen::MatrixXd J = dmoc::testing::dense_jacobian(nlp, x);
      const Eigen::MatrixXd numeric = dmoc::testing::numeric_jacobian(nlp, x);
      EXPECT_LT((numeric - J).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, J.cwiseAbs().maxCoeff()));
      // The h column of the separation rows is not zero: the test sees the time dependence.
      const int first = nlp.equality_count() + nlp.rows().row(RowFamily::separation, 3);
      EXPECT_GT(std::abs(J(first, nlp.variables().h())), 1e-3);
      std::vector<double> y(nlp.equality_count() + nlp.inequality_count());
      std::uniform_real_distribution<double> uniform(-1.0, 1.0);
      for (double& value : y)
        value = uniform(random);
      const Eigen::MatrixXd H = dmoc::testing::dense_hessian(nlp, x, 0.8, y);
      const Eigen::MatrixXd H_numeric = dmoc::testing::numeric_hessian(nlp, x, 0.8, y);
      EXPECT_LT((H_numeric - H).cwiseAbs().maxCoeff(),
                1e-5 * std::max(1.0, H.cwiseAbs().maxCoeff()));
      // The values: scale (|S (p - q - b)| - (distance + r + |S b| + sweep)); an ignored
      // neighbour's rows are vacant (constant scale), like the third slot.
      const Vector3 s(1.0, 1.0, 0.5);
      const NeighbourPlan& q = neighbours[0];
      const double t2 = 0.4 + 2 * x.h;
      // With the segment sweep, less half the relative motion over knots 2 to 3 (smoothed).
      const Vector3 e = s.cwiseProduct(x.knots[3].p - x.knots[2].p - x.h * q.velocity(t2));
      const double segment = segment_sweep ? 0.5 * std::sqrt(e.squaredNorm() + 0.05 * 0.05) : 0.0;
      const double expected =
          7.0 * (s.cwiseProduct(x.knots[2].p - q.position(t2) - P.separation.offset[0]).norm() -
                 (1.2 + q.radius() + q.allowance(t2, 0.0, NeighbourAllowance{}) +
                  s.cwiseProduct(P.separation.offset[0]).norm() + 0.3 + segment));
      std::vector<double> c(nlp.equality_count()), g(nlp.inequality_count());
      ASSERT_EQ(nlp.evaluate_constraints(x, c, g), Status::ok);
      const int row = nlp.rows().row(RowFamily::separation, 2);
      EXPECT_NEAR(g[row], expected, 1e-9);
      EXPECT_EQ(g[row + 2], 7.0);
      ProblemDefinition ignoring = P;
      ignoring.separation.ignored[0] = true;
      TrajectoryNlp nlp_ignoring(ignoring);
      ASSERT_EQ(nlp_ignoring.evaluate_constraints(x, c, g), Status::ok);
      EXPECT_EQ(g[row], 7.0);
    }
}

// Scenario A (rest to rest over ~11 m) with a neighbour hovering where the vehicle's
// plan alone passes halfway, then one crossing that point when the vehicle is there:
// solved plans keep the distance, and the plan alone does not.
TEST(Separation, APlanKeepsItsDistanceFromAHoveringAndACrossingNeighbour) {
  ProblemDefinition alone = dmoc::testing::scenario_a(24);
  InteriorPointSolver solver_alone(alone);
  Trajectory x_alone(alone.N);
  solver_alone.nlp().initial_guess(x_alone);
  ASSERT_EQ(solver_alone.solve(x_alone).status, SolveStatus::converged);
  const Vector3 middle = x_alone.knots[12].p;
  const double when = 12 * x_alone.h;
  for (const bool crossing : {false, true}) {
    SCOPED_TRACE(crossing ? "crossing" : "hovering");
    Neighbours neighbours;
    const Vector3 across(-2.0, 2.0, 0.0);  // m/s, across the route
    neighbours.update(crossing
                          ? parabola(7, middle - when * across, across, Vector3::Zero(), 41, 0.25)
                          : parabola(7, middle, Vector3::Zero(), Vector3::Zero(), 2, 1.0));
    ProblemDefinition P = alone;
    P.separation = {2, &neighbours, 0.0, 1.0, 2.0};
    EXPECT_LT(separation_margin(x_alone, P.separation), -1.0);  // alone it flies through
    InteriorPointSolver solver(P);
    Trajectory x(P.N);
    solver.nlp().initial_guess(x);
    const SolveSummary summary = solver.solve(x);
    ASSERT_EQ(summary.status, SolveStatus::converged)
        << to_string(summary.status) << " after " << summary.iterations;
    EXPECT_GT(separation_margin(x, P.separation), -1e-6);
    EXPECT_LT(summary.max_violation, 1e-6);
    // Hull to hull, swept between samples: the rows' bounding spheres leave the hulls
    // farther apart than d_v.
    BodyGeometry body;
    body.hull_vertex_count = 8;
    for (int i = 0; i < 8; ++i)
      body.hull_vertices[i] = Vector3(i & 1 ? 0.4 : -0.6, i & 2 ? 0.2 : -0.2, i & 4 ? 0.15 : -0.15);
    Separation rows = P.separation;
    const SeparationCheckResult exact = check_separation(x, body, neighbours, rows, 0.3);
    EXPECT_TRUE(exact.ok) << exact.min_separation << " at " << exact.min_separation_time;
    EXPECT_EQ(check_separation(x_alone, body, neighbours, rows, 0.3).ok, false);
  }
}

// A neighbour flying the same plan alongside, 1.6 m to its left: with the segment sweep
// (full plans) it costs nothing, the plan is the solo one; a constant sweep from both
// speeds rules the solo plan out. Then one flying the plan backwards, head on: the
// plan keeps the distance between knots too, at every segment's midpoint.
TEST(Separation, TheSegmentSweepLetsANeighbourFlyAlongsideAndHoldsBetweenKnots) {
  const Trajectory x_alone = dmoc::testing::solved_a(24);
  const ProblemDefinition alone = dmoc::testing::scenario_a(24);
  const Vector3 route = alone.boundary.p_final - alone.boundary.p_initial;
  const Vector3 left = Vector3(-route.y(), route.x(), 0.0).normalized();
  auto follow = [&](int id, const Vector3& offset, bool backwards) {
    NeighbourPlan plan = parabola(id, Vector3::Zero(), Vector3::Zero(), Vector3::Zero(), 25, 0.0);
    plan.dt = x_alone.h;
    const double T = x_alone.duration(), e = 1e-5;
    for (int k = 0; k < plan.n; ++k) {
      const double t = backwards ? T - k * plan.dt : k * plan.dt;
      plan.p[k] = sample(x_alone, t).p + offset;
      const double sign = backwards ? -1.0 : 1.0;
      plan.v[k] =
          sign * (sample(x_alone, std::min(t + e, T)).p - sample(x_alone, std::max(t - e, 0.0)).p) /
          (std::min(t + e, T) - std::max(t - e, 0.0));
    }
    return plan;
  };
  for (const bool segment_sweep : {true, false}) {
    SCOPED_TRACE(segment_sweep ? "segment sweep" : "constant sweep");
    Neighbours neighbours;
    neighbours.update(follow(3, 1.6 * left, false));
    ProblemDefinition P = alone;
    P.separation = {1, &neighbours, 0.0, 1.0, 2.0};
    P.separation.segment_sweep = segment_sweep;
    P.separation.allowance.clock_skew = 0.0;  // the sweep alone
    if (!segment_sweep) {  // half a segment at both speeds (the mean speed, each)
      const double speed = route.norm() / x_alone.duration();
      P.separation.sweep[0] = 0.5 * x_alone.h * 2.0 * speed;
    }
    // The solo plan against the rows: clear with the segment sweep, not with the constant.
    InteriorPointSolver solver(P);
    std::vector<double> c(solver.nlp().equality_count()), g(solver.nlp().inequality_count());
    ASSERT_EQ(solver.nlp().evaluate_constraints(x_alone, c, g), Status::ok);
    double least = 1e9;
    for (int k = 0; k <= x_alone.N; ++k)
      least = std::min(least, g[solver.nlp().rows().row(RowFamily::separation, k)]);
    if (!segment_sweep) {
      EXPECT_LT(least, 0.0);
      continue;
    }
    EXPECT_GT(least, 0.1);
    Trajectory x(P.N);
    solver.nlp().initial_guess(x);
    ASSERT_EQ(solver.solve(x).status, SolveStatus::converged);
    double moved = 0.0;
    for (int k = 0; k <= x.N; ++k)
      moved = std::max(moved, (x.knots[k].p - x_alone.knots[k].p).norm());
    EXPECT_LT(moved, 1e-3);
  }
  Neighbours neighbours;
  neighbours.update(follow(4, Vector3::Zero(), true));
  ProblemDefinition P = alone;
  P.separation = {1, &neighbours, 0.0, 1.0, 2.0};
  P.separation.segment_sweep = true;
  InteriorPointSolver solver(P);
  Trajectory x(P.N);
  solver.nlp().initial_guess(x);
  ASSERT_EQ(solver.solve(x).status, SolveStatus::converged);
  const NeighbourPlan& q = neighbours[0];
  const Vector3 s(1.0, 1.0, 0.5);
  double midpoint_margin = 1e9;
  for (int k = 0; k < x.N; ++k) {
    const double t = (k + 0.5) * x.h;
    const Vector3 d = 0.5 * (x.knots[k].p + x.knots[k + 1].p) - q.position(t);
    midpoint_margin = std::min(midpoint_margin, s.cwiseProduct(d).norm() - (1.0 + q.radius()));
  }
  EXPECT_GT(midpoint_margin, -0.02);
  EXPECT_GT(separation_margin(x, P.separation), 0.0);
}

// A hull that is the box [low, high] (body frame).
BodyGeometry box_body(const Vector3& low, const Vector3& high) {
  BodyGeometry body;
  body.hull_vertex_count = 8;
  for (int i = 0; i < 8; ++i)
    body.hull_vertices[i] =
        Vector3(i & 1 ? high.x() : low.x(), i & 2 ? high.y() : low.y(), i & 4 ? high.z() : low.z());
  return body;
}

// Four segments of 0.25 s at rest at the origin.
Trajectory still_at_origin() {
  Trajectory x(4);
  x.N = 4;
  x.h = 0.25;
  for (int k = 0; k <= 4; ++k)
    x.knots[k].p = Vector3::Zero();
  return x;
}

// Two still vehicles: the exact distances between their boxes, across and above (where
// the downwash metric halves vertical lengths), and a silent neighbour's growth.
TEST(SeparationCheck, HullsAtRestAreAsFarApartAsTheirBoxesAndASilentOneGrows) {
  const BodyGeometry body = box_body(Vector3(-0.6, -0.2, -0.15), Vector3(0.4, 0.2, 0.15));
  const Trajectory x = still_at_origin();
  Separation separation;
  separation.now = 0.0;
  for (const bool above : {false, true}) {
    Neighbours neighbours;
    neighbours.update(parabola(4, above ? Vector3(0, 0, 3) : Vector3(3, 0, 0), Vector3::Zero(),
                               Vector3::Zero(), 5, 0.25));
    const SeparationCheckResult r = check_separation(x, body, neighbours, separation, 1.0);
    // Across: 3 - 0.25 - 0.4; above: (3 - 0.25 - 0.15) / 2.
    EXPECT_NEAR(r.min_separation, above ? 1.3 : 2.35, 2e-3);
    EXPECT_TRUE(r.ok);
    EXPECT_EQ(r.closest_vehicle, 4);
    EXPECT_EQ(r.samples, 17);
    // Silent for 1 s past stale_after: it may be 15 m nearer.
    Separation later = separation;
    later.now = 1.5;
    EXPECT_FALSE(check_separation(x, body, neighbours, later, 1.0).ok);
    // One ignored (no right of way over this vehicle) is not checked.
    later.ignored[0] = true;
    EXPECT_TRUE(check_separation(x, body, neighbours, later, 1.0).ok);
    // The monitors' distance, the same body both ways: across 3 - 0.6 - 0.4, above
    // (3 - 0.15 - 0.15) / 2; rotated half a turn across, 3 - 0.4 - 0.4; capped far away.
    const Vector3 other = above ? Vector3(0, 0, 3) : Vector3(3, 0, 0);
    const Matrix3 I = Matrix3::Identity();
    EXPECT_NEAR(hull_separation(body, I, Vector3::Zero(), body, I, other, 2.0), above ? 1.35 : 2.0,
                2e-3);
    if (!above) {
      const Matrix3 turned = Eigen::AngleAxisd(M_PI, Vector3::UnitZ()).toRotationMatrix();
      EXPECT_NEAR(hull_separation(body, I, Vector3::Zero(), body, turned, other, 2.0), 2.2, 2e-3);
    }
    EXPECT_EQ(hull_separation(body, I, Vector3::Zero(), body, I, 10.0 * other, 2.0, 4.0), 4.0);
    EXPECT_EQ(hull_separation(body, I, Vector3::Zero(), body, I, 0.1 * other, 2.0), 0.0);
  }
}

// A clock skew of clock_skew reads a neighbour's plan that much early or late: it grows by
// its top speed times the skew (a vehicle at rest not at all), and by nothing with none.
// A message tau old may hide a change of plan: 1/2 a tau^2 more, to stale_after, then the
// silent growth.
TEST(SeparationCheck, ANeighbourGrowsByWhatTheClockSkewAndItsMessagesAgeMayHide) {
  const BodyGeometry body = box_body(Vector3::Constant(-0.25), Vector3::Constant(0.25));
  const Trajectory x = still_at_origin();
  Separation separation;
  // Passing 3 m away along y at 10 m/s, 4 m/s at its start (v = 4 + 12 t, t <= 0.5).
  Neighbours neighbours;
  ASSERT_TRUE(neighbours.update(
      parabola(2, Vector3(3, -2.5, 0), Vector3(0, 4, 0), Vector3(0, 6, 0), 3, 0.25)));
  EXPECT_NEAR(neighbours[0].speed_bound, 10.0, 1e-12);
  auto closest = [&](double skew) {
    separation.allowance.clock_skew = skew;
    return check_separation(x, body, neighbours, separation, 1.0).min_separation;
  };
  const double none = closest(0.0);
  EXPECT_NEAR(closest(0.01) - none, -0.1, 2e-3);
  EXPECT_NEAR(closest(0.05) - none, -0.5, 2e-3);
  EXPECT_NEAR(neighbours[0].allowance(0.25, 0.0, NeighbourAllowance{}), 0.1, 1e-12);
  EXPECT_NEAR(neighbours[0].allowance(0.25, 0.2, NeighbourAllowance{}), 0.1 + 0.5 * 7.0 * 0.04,
              1e-12);
  EXPECT_NEAR(neighbours[0].allowance(0.25, 0.6, NeighbourAllowance{}),
              0.1 + 0.5 * 7.0 * 0.25 + 15.0 * 0.1, 1e-12);
}

// The priority rule: lower ids have the right of way, and so do vehicles that hold over
// one that does not; among vehicles that hold the ids decide (two holding where each
// other's goals are would otherwise wait for each other).
TEST(Separation, HoldersHaveTheRightOfWayOverVehiclesThatDoNotHold) {
  RecedingHorizonOptions options;
  options.vehicle_id = 3;
  options.max_neighbours = 2;
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
  NeighbourPlan lower = parabola(1, Vector3::Zero(), Vector3::Zero(), Vector3::Zero(), 2, 1.0);
  NeighbourPlan higher = parabola(5, Vector3::Zero(), Vector3::Zero(), Vector3::Zero(), 2, 1.0);
  EXPECT_TRUE(planner.has_right_of_way(lower, false));
  EXPECT_FALSE(planner.has_right_of_way(higher, false));
  higher.state = NeighbourState::holding;
  EXPECT_TRUE(planner.has_right_of_way(higher, false));
  EXPECT_FALSE(planner.has_right_of_way(higher, true));  // both hold: the ids decide
  lower.state = NeighbourState::holding;
  EXPECT_TRUE(planner.has_right_of_way(lower, true));
}

}  // namespace
