// Scenario files: the shipped ones match scenarios A and B as built in code; bad files and
// infeasible or oversized problems are rejected with a clear message.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "config_text.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "planner_scenarios.hpp"

namespace {

using dmoc::testing::kScenarios;
using dmoc::testing::replace;

using namespace dmoc;
std::string read(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

config::LoadResult parse_b(const std::string& text, config::Scenario& scenario) {
  return config::parse_scenario(text, "b.yaml", kScenarios, scenario);
}

TEST(ScenarioConfig, ShippedScenariosMatchTheIssue) {
  config::Scenario a, b;
  const auto loaded_a = config::load_scenario(kScenarios + "a_reach.yaml", a);
  const auto loaded_b = config::load_scenario(kScenarios + "b_spheres.yaml", b);
  ASSERT_TRUE(loaded_a.ok) << loaded_a.error;
  ASSERT_TRUE(loaded_b.ok) << loaded_b.error;
  const planner::ProblemDefinition ea = dmoc::testing::scenario_a(16);
  const planner::ProblemDefinition eb = dmoc::testing::scenario_b(16);
  EXPECT_EQ(a.problem.N, 16);
  EXPECT_EQ(a.problem.boundary.p_final, ea.boundary.p_final);
  EXPECT_EQ(a.problem.boundary.terminal_rotation, planner::TerminalRotation::full);
  EXPECT_EQ(a.problem.h_min, 0.02);
  EXPECT_EQ(a.problem.h_max, 0.5);
  EXPECT_EQ(a.problem.weights.w_u, 1.0);
  EXPECT_EQ(a.problem.weights.w_T, 0.0);
  EXPECT_DOUBLE_EQ(a.problem.vehicle.bounds.u_c_max, 4 * 9.8);
  ASSERT_EQ(b.problem.sphere_count, 3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_LT((b.problem.spheres[j].center - eb.spheres[j].center).norm(), 1e-14);
    EXPECT_EQ(b.problem.spheres[j].radius, 2.0);
  }
  EXPECT_TRUE(b.problem.floor.enabled);
  EXPECT_EQ(b.problem.floor.height(1.0, 2.0), eb.floor.height(1.0, 2.0));
  // Exact end velocities unless a scenario asks for the paper's average ones.
  EXPECT_TRUE(a.problem.boundary.exact_initial_velocity && a.problem.boundary.exact_final_velocity);
  const std::string text = read(kScenarios + "b_spheres.yaml");
  config::Scenario average;
  ASSERT_TRUE(parse_b(replace(text, "  N: 16", "  N: 16\n  end_conditions: average"), average).ok);
  EXPECT_FALSE(average.problem.boundary.exact_initial_velocity);
  EXPECT_FALSE(average.problem.boundary.exact_final_velocity);
  const auto wrong = parse_b(replace(text, "  N: 16", "  N: 16\n  end_conditions: paper"), average);
  EXPECT_NE(wrong.error.find("scenario.end_conditions: expected exact or average"),
            std::string::npos)
      << wrong.error;
  // Cayley DMOC unless a scenario names another transcription.
  EXPECT_EQ(a.problem.transcription, planner::Transcription::cayley_dmoc);
  config::Scenario collocation;
  ASSERT_TRUE(
      parse_b(replace(text, "  N: 16", "  N: 16\n  transcription: trapezoidal"), collocation).ok);
  EXPECT_EQ(collocation.problem.transcription, planner::Transcription::trapezoidal);
  const auto unknown =
      parse_b(replace(text, "  N: 16", "  N: 16\n  transcription: simpson"), collocation);
  EXPECT_NE(unknown.error.find("scenario.transcription: expected cayley_dmoc, exponential_dmoc, "
                               "trapezoidal or hermite_simpson"),
            std::string::npos)
      << unknown.error;
  // Hermite-Simpson pairs the knots: N must be even.
  config::Scenario simpson;
  ASSERT_TRUE(
      parse_b(replace(text, "  N: 16", "  N: 16\n  transcription: hermite_simpson"), simpson).ok);
  EXPECT_EQ(simpson.problem.transcription, planner::Transcription::hermite_simpson);
  const auto odd =
      parse_b(replace(text, "  N: 16", "  N: 15\n  transcription: hermite_simpson"), simpson);
  EXPECT_NE(odd.error.find("N = 15 is odd; hermite_simpson needs N even"), std::string::npos)
      << odd.error;
}

TEST(ScenarioConfig, TheStartAloneIsReadWithoutTheRest) {
  ContinuousState start;
  start.p = Vector3(9, 9, 9);
  const auto loaded = config::load_scenario_start(kScenarios + "ridges_1km.yaml", start);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_EQ(start.p, Vector3(10.0, 0.0, 30.0));
  EXPECT_TRUE(start.R.isApprox(Matrix3::Identity()));
  EXPECT_EQ(start.v, Vector3::Zero());
  const auto missing = config::load_scenario_start(kScenarios + "no_such.yaml", start);
  EXPECT_FALSE(missing.ok);
  EXPECT_NE(missing.error.find("cannot open file"), std::string::npos) << missing.error;
}

// A scenario inherits its vehicle's shaping weights unless it names them, and its limits
// as the envelope; a bound narrows a limit to a hard row, and may not widen it.
TEST(ScenarioConfig, VehicleLimitsAndShapingApplyUnlessTheScenarioNarrowsThem) {
  const std::string b = read(kScenarios + "b_spheres.yaml");
  const std::string flyable = replace(b, "vehicle: ../vehicle/helicopter_paper.yaml",
                                      "vehicle: ../vehicle/helicopter.yaml");
  config::Scenario paper, inherited, named, narrowed, widened;
  ASSERT_TRUE(parse_b(b, paper).ok);
  EXPECT_EQ(paper.problem.weights.w_du, 0.0);
  EXPECT_FALSE(paper.problem.envelope.any());
  const auto loaded = parse_b(flyable, inherited);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  const planner::ProblemDefinition& P = inherited.problem;
  EXPECT_EQ(P.weights.w_du, 1.0);
  EXPECT_EQ(P.weights.w_sideslip, 0.1);
  EXPECT_EQ(P.envelope.tilt_max, 0.6109);
  EXPECT_EQ(P.envelope.speed_max, 55.0);
  EXPECT_EQ(P.envelope.Omega_max, 5.0);
  EXPECT_EQ(P.tilt_max, 0.0);  // no hard rows
  ASSERT_TRUE(
      parse_b(replace(flyable, "w_T: 0.0}", "w_T: 0.0, w_du: 0.0, w_sideslip: 0.3}"), named).ok);
  EXPECT_EQ(named.problem.weights.w_du, 0.0);
  EXPECT_EQ(named.problem.weights.w_sideslip, 0.3);
  const std::string bounded = replace(flyable, "  start:", "  bounds: {tilt_max: 0.5}\n  start:");
  ASSERT_TRUE(parse_b(bounded, narrowed).ok);
  EXPECT_EQ(narrowed.problem.tilt_max, 0.5);           // a hard row ...
  EXPECT_EQ(narrowed.problem.envelope.tilt_max, 0.0);  // ... in place of the penalty
  EXPECT_EQ(narrowed.problem.envelope.speed_max, 55.0);
  const auto wide = parse_b(replace(bounded, "tilt_max: 0.5", "speed_max: 70"), widened);
  EXPECT_FALSE(wide.ok);
  EXPECT_NE(wide.error.find("scenario.bounds.speed_max: exceeds the vehicle's limit 55"),
            std::string::npos)
      << wide.error;
}

TEST(ScenarioConfig, MalformedFilesNameTheKey) {
  const std::string good = read(kScenarios + "b_spheres.yaml");
  struct Case {
    std::string from, to, expected;
  } cases[] = {
      {"N: 16", "N: sixteen", "scenario.N: expected a number, got 'sixteen'"},
      {"N: 16", "N: 16.5", "scenario.N: expected an integer"},
      {"    p: [10.0, 5.0, 2.0]", "    p: [10.0, 5.0]", "scenario.goal.p"},
      {"orientation: full", "orientation: sideways", "scenario.goal.orientation: expected full"},
      {"w_alpha: 1.0", "w_alfa: 1.0", "scenario.weights.w_alfa: unknown key"},
      {"w_alpha: 1.0", "w_alpha: -1.0", "scenario.weights: weights must be >= 0"},
      {"      amplitude: 0.5", "      amplitude: [0.5]", "scenario.obstacles.floor.amplitude"},
      {"vehicle: ../vehicle/helicopter_paper.yaml", "vehicle: ../vehicle/missing.yaml",
       "cannot open"},
      {"h: [0.02, 0.5]", "h: [0.5, 0.02]", "h bounds"},
      {"    Omega: [0.0, 0.0, 0.0]", "    Omega: [.nan, 0.0, 0.0]", "not finite"},
  };
  for (const Case& c : cases) {
    config::Scenario scenario;
    const auto result = parse_b(replace(good, c.from, c.to), scenario);
    EXPECT_FALSE(result.ok) << c.to;
    EXPECT_NE(result.error.find(c.expected), std::string::npos)
        << "error: " << result.error << "\nexpected: " << c.expected;
  }
}

TEST(ScenarioConfig, GoalInsideASphereIsRejectedAsInfeasible) {
  const std::string good = read(kScenarios + "b_spheres.yaml");
  config::Scenario scenario;
  const auto inside =
      parse_b(replace(good, "    route_spheres:",
                      "    spheres: [{center: [10.0, 5.0, 2.5], radius: 1.5, min_distance: 2.0}]\n"
                      "    route_spheres:"),
              scenario);
  EXPECT_FALSE(inside.ok);
  EXPECT_NE(inside.error.find("goal position is inside obstacle sphere 0"), std::string::npos)
      << inside.error;
  EXPECT_NE(inside.error.find("infeasible"), std::string::npos);
}

TEST(ScenarioConfig, SolverReportsAnInfeasibleProblemHonestly) {
  // The same problem built in code, past the file checks: the solver must not crash and
  // must not call it converged.
  planner::ProblemDefinition P = dmoc::testing::scenario_b(16);
  P.spheres[P.sphere_count++] = {P.boundary.p_final + Vector3(0, 0, 0.5), 2.0};
  planner::InteriorPointSolver solver(P);
  planner::Trajectory x(P.N);
  solver.nlp().initial_guess(x);
  const planner::SolveSummary summary = solver.solve(x);
  EXPECT_NE(summary.status, planner::SolveStatus::converged);
  EXPECT_GT(summary.max_violation, 1e-3);
}

TEST(ScenarioConfig, OversizedHorizonIsRejected) {
  const std::string good = read(kScenarios + "a_reach.yaml");
  config::Scenario scenario;
  const auto result = parse_b(replace(good, "N: 16", "N: 100000"), scenario);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.error.find("N = 100000 is outside [2, 2000]"), std::string::npos)
      << result.error;
}

TEST(ScenarioConfig, SolverRejectsATrajectoryLargerThanItsWorkspace) {
  // A solver sized for N = 16 given a 32-knot trajectory: an error status, no crash.
  planner::InteriorPointSolver solver(dmoc::testing::scenario_a(16));
  planner::Trajectory x(32);
  planner::TrajectoryNlp(dmoc::testing::scenario_a(32)).initial_guess(x);
  EXPECT_EQ(solver.solve(x).status, planner::SolveStatus::invalid_input);
}

}  // namespace

namespace {

TEST(ScenarioConfig, AZRangeThatCutsTheTerrainIsAWarning) {
  // (The shipped canyon fits: ABuiltTerrainIsCachedAndReadBackUnchanged.)
  const std::string canyon = read(kScenarios + "canyon.yaml");
  config::Scenario cut;
  const auto loaded =
      config::parse_scenario(replace(canyon, "z_range: [-3.0, 30.0]", "z_range: [-3.0, 12.0]"),
                             "cut.yaml", kScenarios, cut);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_NE(cut.warnings[0].find("the z range [-3.00, 12.00] m cuts"), std::string::npos)
      << cut.warnings[0];
}

TEST(ScenarioConfig, AProceduralTerrainTooLargeIsRefusedBeforeItIsMade) {
  // A hostile length would allocate without end: the height grid is bounded first.
  const std::string wall = read(kScenarios + "wall_gap.yaml");
  const std::string canyon = read(kScenarios + "canyon.yaml");
  const std::string texts[] = {
      replace(wall, "length: 100.0, width: 80.0", "length: 1.0e9, width: 80.0"),
      replace(canyon, "length: 120.0, width: 14.0", "length: 1.0e9, width: 14.0")};
  for (const std::string& text : texts) {
    config::Scenario huge;
    const auto loaded = config::parse_scenario(text, "huge.yaml", kScenarios, huge);
    EXPECT_FALSE(loaded.ok);
    EXPECT_NE(loaded.error.find("the height grid would have"), std::string::npos) << loaded.error;
  }
}

TEST(ScenarioConfig, AGivenMapsDistanceFieldIsOnTheMapsOwnGrid) {
  // A map at 0.3 m (a floor of occupied voxels): without a `resolution` the field takes
  // the map's; with one, the scenario's.
  octomap::OcTree floor(0.3);
  for (double x = -6.0; x <= 126.0; x += 0.3)
    for (double y = -26.0; y <= 26.0; y += 0.3)
      floor.updateNode(octomap::point3d(x, y, -2.0), true);
  const std::string map = ::testing::TempDir() + "/dmoc-floor-0.3.bt";
  ASSERT_TRUE(floor.writeBinary(map));
  std::string text = read(kScenarios + "canyon.yaml");
  text = replace(text,
                 "    canyon: {length: 120.0, width: 14.0, depth: 25.0, bends: 2, amplitude: 12.0, "
                 "roughness: 1.0, seed: 3}",
                 "    map: " + map);
  const std::string own = replace(text, "    resolution: 0.5\n", "");
  config::Scenario scenario;
  const config::LoadResult loaded = config::parse_scenario(own, "own.yaml", kScenarios, scenario);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_NEAR(scenario.field->grid().resolution, 0.3, 1e-9);
  config::Scenario asked;
  ASSERT_TRUE(config::parse_scenario(text, "asked.yaml", kScenarios, asked).ok);
  EXPECT_NEAR(asked.field->grid().resolution, 0.5, 1e-9);
  std::filesystem::remove(map);
}

TEST(ScenarioConfig, ABuiltTerrainIsCachedAndReadBackUnchanged) {
  const std::string cache = ::testing::TempDir() + "/dmoc-map-cache-test";
  std::filesystem::remove_all(cache);
  config::LoadOptions options;
  options.map_cache = cache;
  config::Scenario built, cached, fresh;
  const std::string canyon = kScenarios + "canyon.yaml";
  ASSERT_TRUE(config::load_scenario(canyon, built, options).ok);
  EXPECT_FALSE(built.map_from_cache);
  EXPECT_TRUE(built.warnings.empty());  // its rim (25 m) is inside its z range [-3, 30]
  ASSERT_TRUE(config::load_scenario(canyon, cached, options).ok);
  EXPECT_TRUE(cached.map_from_cache);
  ASSERT_TRUE(config::load_scenario(canyon, fresh).ok);  // no cache: built again
  EXPECT_FALSE(fresh.map_from_cache);
  // The same tree, leaf by leaf, and so the same distance field, bit for bit.
  EXPECT_EQ(cached.map->size(), fresh.map->size());
  EXPECT_EQ(cached.map->getNumLeafNodes(), fresh.map->getNumLeafNodes());
  long occupied_cached = 0, occupied_fresh = 0;
  for (auto it = cached.map->begin_leafs(); it != cached.map->end_leafs(); ++it)
    occupied_cached += cached.map->isNodeOccupied(*it) ? 1 : 0;
  for (auto it = fresh.map->begin_leafs(); it != fresh.map->end_leafs(); ++it)
    occupied_fresh += fresh.map->isNodeOccupied(*it) ? 1 : 0;
  EXPECT_GT(occupied_fresh, 1000);
  EXPECT_EQ(occupied_cached, occupied_fresh);
  const planner::GridGeometry& g = fresh.field->grid();
  ASSERT_EQ(cached.field->grid().nx, g.nx);
  const Vector3 extent = g.resolution * Vector3(g.nx - 1, g.ny - 1, g.nz - 1);
  for (int i = 0; i < 1000; ++i) {  // points spread through the box
    const Vector3 fraction(std::fmod(0.618 * i, 1.0), std::fmod(0.414 * i, 1.0),
                           std::fmod(0.732 * i, 1.0));
    const Vector3 p = g.origin + fraction.cwiseProduct(extent);
    ASSERT_EQ(cached.field->distance(p), fresh.field->distance(p)) << i;
  }
  // A damaged cache file is not trusted: the map is built again and the file replaced.
  for (const auto& entry : std::filesystem::directory_iterator(cache))
    std::ofstream(entry.path(), std::ios::trunc) << "not an octree";
  config::Scenario rebuilt;
  ASSERT_TRUE(config::load_scenario(canyon, rebuilt, options).ok);
  EXPECT_FALSE(rebuilt.map_from_cache);
  EXPECT_EQ(rebuilt.map->getNumLeafNodes(), fresh.map->getNumLeafNodes());
  config::Scenario again;
  ASSERT_TRUE(config::load_scenario(canyon, again, options).ok);
  EXPECT_TRUE(again.map_from_cache);
  std::filesystem::remove_all(cache);
}

}  // namespace
