// A long flight over rough country (config/scenarios/ridges_1km.yaml): 1.27 km over
// procedural ridges under a ceiling, ~35 s, longer than 16 knots at the target's h_max can
// last. Coarse-to-fine from the global guide's route, with levels that share the duration
// range, converges and is exactly clear; from the straight line through the ridges, neither
// coarse-to-fine nor a cold solve does.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "straight_line.hpp"

namespace {

using namespace dmoc;

TEST(Ridges, ALongFlightConvergesCoarseToFineFromTheGuidesRouteAndIsExactlyClear) {
  config::Scenario scenario;
  const config::LoadResult loaded =
      config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/ridges_1km.yaml",
                            scenario, config::LoadOptions{DMOC_TEST_MAP_CACHE});
  ASSERT_TRUE(loaded.ok) << loaded.error;
  ASSERT_TRUE(scenario.map && scenario.field);
  EXPECT_TRUE(scenario.warnings.empty());
  ASSERT_EQ(scenario.problem.guess.waypoint_count, 0);
  planner::ProblemDefinition P = scenario.problem;
  const planner::GuideResult guide = planner::plan_guide(P, scenario.guide);
  ASSERT_EQ(guide.status, planner::GuideStatus::routed);
  planner::CoarseToFineSolver solver(P);
  planner::Trajectory x(P.N);
  const planner::CoarseToFineSummary& summary = solver.solve(x);
  ASSERT_EQ(summary.final.status, planner::SolveStatus::converged);
  EXPECT_EQ(summary.levels, 4);
  EXPECT_LE(summary.final.max_violation, 1e-8);
  // Longer than a 16-knot level with the target's h range could last (8 s): 35.4 s.
  EXPECT_GT(x.duration(), 3.0 * 16 * P.h_max);
  EXPECT_NEAR(x.knots[P.N].p.x(), 1280.0, 1e-6);
  for (int k = 0; k <= P.N; ++k)
    EXPECT_LE(x.knots[k].p.z(), P.ceiling + 1e-8) << k;
  const planner::ExactCheckResult exact =
      planner::check_plan(x, P.vehicle.body, *scenario.map, P.terrain.safety_distance);
  EXPECT_TRUE(exact.ok) << exact.min_clearance;  // measured 0.73 m
  // The speed bound holds on every segment (45 m/s; the unbounded optimum reaches 68).
  for (int k = 0; k < P.N; ++k)
    EXPECT_LE((x.knots[k + 1].p - x.knots[k].p).norm() / x.h, P.speed_max + 1e-6) << k;
#ifdef NDEBUG  // 200 iterations at N = 128: too slow under the sanitizers
  // From the straight line (timed 5 s): numerical failure, iteration limit.
  EXPECT_FALSE(dmoc::testing::converges_from_the_straight_line(scenario.problem, true));
  EXPECT_FALSE(dmoc::testing::converges_from_the_straight_line(scenario.problem, false));
#endif
}

}  // namespace
