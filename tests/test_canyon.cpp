// The canyon flight of section V at a small resolution: converged, and the exact libccd
// check clears the hull by d_s (within 1 cm).
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/config/yaml_reader.hpp"
#include "dmoc/planner/refine/exact_repair.hpp"
#include "dmoc/planner/verify/exact_check.hpp"

namespace {

using namespace dmoc;
const std::string kCanyon = std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml";

TEST(Canyon, SolvedAtSmallResolutionAndExactlyClear) {
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(kCanyon, scenario);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  ASSERT_TRUE(scenario.map && scenario.field);
  planner::ProblemDefinition P = scenario.problem;
  P.N = 24;
  // The paper's cost (the scenario's shaping off): its plan hugs the walls and falls
  // short of d_s, which is what the repair is for.
  P.weights.w_du = P.weights.w_sideslip = 0.0;
  P.tilt_max = 0.0;
  planner::InteriorPointSolver solver(P);
  planner::Trajectory x(P.N);
  solver.nlp().initial_guess(x);
  const planner::SolveSummary first = solver.solve(x);
  ASSERT_EQ(first.status, planner::SolveStatus::converged);
  const double d_s = P.terrain.safety_distance;
  const planner::ExactCheckResult before =
      planner::check_plan(x, P.vehicle.body, *scenario.map, d_s);
  const planner::RepairResult result =
      planner::enforce_exact_clearance(solver, x, first, *scenario.map);
  EXPECT_EQ(result.summary.status, planner::SolveStatus::converged);
  EXPECT_TRUE(result.check.ok);
  EXPECT_GE(result.check.min_clearance, P.terrain.safety_distance - 0.01);
  // The field-based solve falls short of d_s exactly (the field and the sampled rows only
  // approximate the hull), one repair closes it, and its margin is that shortfall plus the
  // 1 cm tolerance.
  EXPECT_LT(before.min_clearance, d_s - 0.01);
  EXPECT_EQ(result.repairs, 1);
  EXPECT_NEAR(result.margin, d_s - before.min_clearance + 0.01, 2e-3);
  // It flies from one end of the canyon to the other under the ceiling.
  EXPECT_NEAR(x.knots[P.N].p.x(), 120.0, 1e-8);
  for (int k = 0; k <= P.N; ++k)
    EXPECT_LE(x.knots[k].p.z(), P.ceiling + 1e-8);
}

TEST(Canyon, StartInsideTheTerrainIsRejected) {
  config::Scenario scenario;
  std::string text;
  ASSERT_TRUE(config::yaml::read_text_file(kCanyon, text));
  const std::string from = "    p: [0.0, 0.0, 3.0]";
  text.replace(text.find(from), from.size(), "    p: [0.0, 0.0, -1.0]");
  const config::LoadResult loaded = config::parse_scenario(
      text, "canyon.yaml", std::string(DMOC_SOURCE_DIR) + "/config/scenarios", scenario);
  EXPECT_FALSE(loaded.ok);
  EXPECT_NE(loaded.error.find("start position is inside the terrain"), std::string::npos)
      << loaded.error;
}

TEST(Canyon, MalformedTerrainBlockNamesTheKey) {
  config::Scenario scenario;
  std::string text;
  ASSERT_TRUE(config::yaml::read_text_file(kCanyon, text));
  const std::string from = "    resolution: 0.5";
  text.replace(text.find(from), from.size(), "    resolution: -0.5");
  const config::LoadResult loaded = config::parse_scenario(
      text, "canyon.yaml", std::string(DMOC_SOURCE_DIR) + "/config/scenarios", scenario);
  EXPECT_FALSE(loaded.ok);
  EXPECT_NE(loaded.error.find("scenario.terrain: need resolution > 0"), std::string::npos)
      << loaded.error;
}

}  // namespace
