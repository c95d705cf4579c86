// The global guide (guide/global_guide.hpp): routes that keep the clearance, through
// the one gap of a wall; deterministic with its seed; direct when the line is clear; a
// start on the ground lifted; blocked and routeless problems said; and the guide's value
// measured: the wall's full plan converges from its route and not from the straight line.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <string>

#include "config_text.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "straight_line.hpp"

namespace {

using dmoc::testing::kScenarios;

using namespace dmoc;
using planner::GuideOptions;
using planner::GuideResult;
using planner::GuideStatus;

config::Scenario load(const std::string& name) {
  config::Scenario scenario;
  const config::LoadResult loaded =
      config::load_scenario(kScenarios + name, scenario, config::LoadOptions{DMOC_TEST_MAP_CACHE});
  EXPECT_TRUE(loaded.ok) << loaded.error;
  return scenario;
}

// The guess's polyline start -> waypoints -> goal.
std::vector<Vector3> polyline(const planner::ProblemDefinition& P) {
  std::vector<Vector3> points{P.boundary.p_initial};
  for (int i = 0; i < P.guess.waypoint_count; ++i)
    points.push_back(P.guess.waypoints[i]);
  points.push_back(P.boundary.p_final);
  return points;
}

// The least guide clearance along a polyline, sampled every 5 cm, from its `from`-th point.
double least_clearance(const planner::ProblemDefinition& P, const std::vector<Vector3>& points,
                       std::size_t from = 0) {
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t i = from + 1; i < points.size(); ++i) {
    const double length = (points[i] - points[i - 1]).norm();
    const int steps = std::max(1, static_cast<int>(length / 0.05));
    for (int s = 0; s <= steps; ++s) {
      const Vector3 p =
          points[i - 1] + (static_cast<double>(s) / steps) * (points[i] - points[i - 1]);
      least = std::min(least, planner::guide_clearance(P, p));
    }
  }
  return least;
}

TEST(Guide, RoutesThroughTheWallsOneGapKeepingItsMargin) {
  config::Scenario scenario = load("wall_gap.yaml");
  planner::ProblemDefinition P = scenario.problem;
  ASSERT_EQ(P.guess.waypoint_count, 0);
  // The straight line meets the wall.
  EXPECT_LT(least_clearance(P, polyline(P)), -1.0);
  const GuideResult guide = planner::plan_guide(P, scenario.guide);
  ASSERT_EQ(guide.status, GuideStatus::routed);
  EXPECT_GT(guide.samples, 0);
  EXPECT_GE(P.guess.waypoint_count, 1);
  EXPECT_EQ(P.guess.waypoint_count, guide.waypoints);
  const std::vector<Vector3> route = polyline(P);
  // Clear by the margin along the whole route (sphere tracing steps at 0.9 of the slack,
  // so the 5 cm samples may see a little less than the margin, never less than 0.9 of it).
  EXPECT_GE(least_clearance(P, route), 0.9 * scenario.guide.margin);
  EXPECT_GE(guide.clearance, scenario.guide.margin);
  // Through the gap (centre y = 25, 8 m wide at the bottom) where it crosses the wall.
  bool crossed = false;
  for (std::size_t i = 1; i < route.size(); ++i) {
    const Vector3 a = route[i - 1], b = route[i];
    if ((a.x() - 50.0) * (b.x() - 50.0) > 0.0) continue;
    const double t = (50.0 - a.x()) / (b.x() - a.x());
    EXPECT_NEAR(a.y() + t * (b.y() - a.y()), 25.0, 4.0);
    crossed = true;
  }
  EXPECT_TRUE(crossed);
  // The length and the timing: rest to rest at the default cruise (5 m/s: no speed bound)
  // and acceleration (g tan(35 deg) / 4).
  double length = 0.0;
  for (std::size_t i = 1; i < route.size(); ++i)
    length += (route[i] - route[i - 1]).norm();
  EXPECT_NEAR(guide.length, length, 1e-9);
  const double a = 0.25 * P.vehicle.g * std::tan(P.tilt_max);
  EXPECT_NEAR(P.guess.acceleration, a, 1e-12);
  EXPECT_NEAR(guide.duration, length / 5.0 + 5.0 / a, 1e-9);
  EXPECT_EQ(P.guess.duration, guide.duration);
}

TEST(Guide, TheSameSeedGivesTheSameRouteAndAnotherSeedAnotherClearRoute) {
  config::Scenario scenario = load("wall_gap.yaml");
  planner::ProblemDefinition first = scenario.problem, second = scenario.problem,
                             other = scenario.problem;
  const GuideResult a = planner::plan_guide(first, scenario.guide);
  const GuideResult b = planner::plan_guide(second, scenario.guide);
  ASSERT_EQ(a.status, GuideStatus::routed);
  ASSERT_EQ(b.status, GuideStatus::routed);
  EXPECT_EQ(a.samples, b.samples);
  ASSERT_EQ(first.guess.waypoint_count, second.guess.waypoint_count);
  for (int i = 0; i < first.guess.waypoint_count; ++i)
    EXPECT_EQ(first.guess.waypoints[i], second.guess.waypoints[i]) << i;  // bit for bit
  GuideOptions seeded = scenario.guide;
  seeded.seed = 12345;
  const GuideResult c = planner::plan_guide(other, seeded);
  ASSERT_EQ(c.status, GuideStatus::routed);
  EXPECT_NE(c.samples, a.samples);  // another search
  EXPECT_GE(least_clearance(other, polyline(other)), 0.9 * seeded.margin);
}

TEST(Guide, AClearLineIsTheRouteAndIsTimedRestToRest) {
  config::Scenario scenario = load("a_reach.yaml");
  planner::ProblemDefinition P = scenario.problem;
  GuideOptions options;
  options.cruise_speed = 2.0;
  options.acceleration = 1.0;
  const GuideResult guide = planner::plan_guide(P, options);
  ASSERT_EQ(guide.status, GuideStatus::direct);
  EXPECT_EQ(guide.samples, 0);
  EXPECT_EQ(P.guess.waypoint_count, 0);
  const double d = (P.boundary.p_final - P.boundary.p_initial).norm();
  EXPECT_NEAR(guide.length, d, 1e-12);
  // Cruise reached (d >= v^2 / a): T = d / v + v / a, within the N h range.
  ASSERT_GE(d, 4.0);
  const double T = std::clamp(d / 2.0 + 2.0, P.N * P.h_min, P.N * P.h_max);
  EXPECT_NEAR(guide.duration, T, 1e-12);
  EXPECT_EQ(P.guess.acceleration, 1.0);
}

TEST(Guide, ATakeOffFromTheGroundIsLiftedClearFirst) {
  config::Scenario scenario = load("wall_gap.yaml");
  planner::ProblemDefinition P = scenario.problem;
  P.boundary.p_initial = Vector3(5.0, 0.0, 0.8);  // within the guide's clearance of the ground
  ASSERT_LT(planner::guide_clearance(P, P.boundary.p_initial), scenario.guide.margin);
  const GuideResult guide = planner::plan_guide(P, scenario.guide);
  ASSERT_EQ(guide.status, GuideStatus::routed);
  EXPECT_GT(guide.lift, 0.0);
  EXPECT_LE(guide.lift, scenario.guide.lift_max);
  // The first waypoint is straight above the start, where the clearance is first kept.
  const Vector3 lifted = P.guess.waypoints[0];
  EXPECT_EQ(lifted.x(), 5.0);
  EXPECT_EQ(lifted.y(), 0.0);
  EXPECT_NEAR(lifted.z() - 0.8, guide.lift, 1e-12);
  EXPECT_GE(planner::guide_clearance(P, lifted), scenario.guide.margin);
  EXPECT_GE(least_clearance(P, polyline(P), 1), 0.9 * scenario.guide.margin);
  // A hold there (the goal where the vehicle is) is its own route: no climb and back.
  P = scenario.problem;
  P.boundary.p_initial = P.boundary.p_final = Vector3(5.0, 0.0, 0.8);
  const GuideResult hold = planner::plan_guide(P, scenario.guide);
  EXPECT_EQ(hold.status, GuideStatus::direct);
  EXPECT_EQ(hold.lift, 0.0);
  EXPECT_EQ(P.guess.waypoint_count, 0);
}

TEST(Guide, ABuriedStartAndAWallWithoutAGapAreSaidAndLeaveTheGuess) {
  config::Scenario scenario = load("wall_gap.yaml");
  planner::ProblemDefinition P = scenario.problem;
  P.boundary.p_initial = Vector3(50.0, 0.0, 5.0);  // inside the wall, 15 m under its top
  GuideResult guide = planner::plan_guide(P, scenario.guide);
  EXPECT_EQ(guide.status, GuideStatus::start_blocked);
  EXPECT_EQ(P.guess.waypoint_count, 0);
  EXPECT_EQ(P.guess.acceleration, 0.0);
  // The corridor shut to the gap's side: no way through within the sample cap.
  P = scenario.problem;
  P.corridor.y_max = 15.0;
  GuideOptions options = scenario.guide;
  options.max_samples = 20000;
  options.time_limit = 60.0;  // the sample cap, not the clock, ends it (sanitizers are slow)
  guide = planner::plan_guide(P, options);
  EXPECT_EQ(guide.status, GuideStatus::no_route);
  EXPECT_GE(guide.samples, options.max_samples);  // stopped by the cap, not the clock
  EXPECT_EQ(P.guess.waypoint_count, 0);
  EXPECT_FALSE(guide.ok());
  // A goal a billion metres off (no corridor): bounded work (sphere tracing caps its steps,
  // the search its samples), no route, the guess left.
  P = scenario.problem;
  P.corridor.enabled = false;
  P.boundary.p_final = Vector3(1e9, 0.0, 3.0);
  options.time_limit = 0.5;
  guide = planner::plan_guide(P, options);
  EXPECT_FALSE(guide.ok()) << planner::to_string(guide.status);
  EXPECT_EQ(P.guess.waypoint_count, 0);
  // Bad options are refused.
  options.margin = std::nan("");
  EXPECT_EQ(planner::plan_guide(P, options).status, GuideStatus::invalid_input);
}

TEST(Guide, TheWallsFullPlanConvergesFromTheRouteAndNotFromTheStraightLine) {
  config::Scenario scenario = load("wall_gap.yaml");
  ASSERT_TRUE(scenario.map);
  planner::ProblemDefinition guided = scenario.problem;
  ASSERT_EQ(planner::plan_guide(guided, scenario.guide).status, GuideStatus::routed);
  planner::CoarseToFineSolver solver(guided);
  planner::Trajectory x(guided.N);
  const planner::CoarseToFineSummary& summary = solver.solve(x);
  ASSERT_EQ(summary.final.status, planner::SolveStatus::converged);
  EXPECT_LE(summary.final.max_violation, 1e-8);
  EXPECT_NEAR(x.knots[guided.N].p.x(), 95.0, 1e-6);
  const planner::ExactCheckResult exact =
      planner::check_plan(x, guided.vehicle.body, *scenario.map, guided.terrain.safety_distance);
  EXPECT_TRUE(exact.ok) << exact.min_clearance;  // measured 0.6 m
  // It flies through the gap.
  for (int k = 0; k < guided.N; ++k) {
    const Vector3 a = x.knots[k].p, b = x.knots[k + 1].p;
    if ((a.x() - 50.0) * (b.x() - 50.0) <= 0.0) {
      EXPECT_NEAR(0.5 * (a.y() + b.y()), 25.0, 4.0) << k;
    }
  }
#ifdef NDEBUG  // ~500 iterations at N = 64: slow under the sanitizers
  // From the straight line: neither cold nor coarse-to-fine gets round the wall
  // (locally infeasible / numerical failure, through it).
  EXPECT_FALSE(dmoc::testing::converges_from_the_straight_line(scenario.problem, true));
  EXPECT_FALSE(dmoc::testing::converges_from_the_straight_line(scenario.problem, false));
#endif
}

}  // namespace
