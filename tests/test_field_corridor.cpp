// A distance field in a corridor along a diagonal flight (terrain.field_corridor): the same
// distances as the axis-aligned box's field where both are, in a fraction of its memory; its bad
// values refused; and the guide's route kept in it, from which the full plan converges exactly
// clear.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "config_text.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/config/yaml_reader.hpp"
#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/refine/exact_repair.hpp"
#include "dmoc/planner/verify/exact_check.hpp"

namespace {

using dmoc::testing::kScenarios;

using namespace dmoc;

// Ridges across x on a 400 m square at 1 m; a diagonal flight over them, 453 m, with the
// field given by `field` (a field_box or field_corridor line).
std::string diagonal(const std::string& field) {
  return "scenario:\n"
         "  name: diagonal\n"
         "  vehicle: ../vehicle/helicopter.yaml\n"
         "  N: 64\n"
         "  h: [0.05, 0.5]\n"
         "  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0, w_du: 1.0, w_sideslip: 0.1}\n"
         "  bounds: {tilt_max: 0.6109, speed_max: 35.0}\n"
         "  start: {p: [40.0, -160.0, 32.0], rpy: [0.0, 0.0, 0.0]}\n"
         "  goal: {p: [360.0, 160.0, 32.0], orientation: yaw, yaw: 0.0}\n"
         "  terrain:\n"
         "    ridges: {length: 400.0, width: 400.0, ridges: 2, ridge_height: 26.0, seed: 3}\n"
         "    resolution: 1.0\n"
         "    z_range: [-12.0, 90.0]\n" +
         field +
         "    safety_distance: 0.5\n"
         "    midpoints: true\n";
}

config::LoadResult parse(const std::string& text, config::Scenario& scenario) {
  return config::parse_scenario(text, "diagonal.yaml", kScenarios, scenario,
                                config::LoadOptions{DMOC_TEST_MAP_CACHE});
}

TEST(FieldCorridor, ItsFieldIsTheBoxsWhereBothAreInAQuarterOfTheMemory) {
  config::Scenario box, corridor;
  ASSERT_TRUE(parse(diagonal("    field_box: [0.0, -200.0, -12.0, 400.0, 200.0, 90.0]\n"), box).ok);
  const config::LoadResult loaded =
      parse(diagonal("    field_corridor: {width: 60.0}\n"), corridor);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  const planner::GridGeometry& g = corridor.field->grid();
  EXPECT_NEAR(g.yaw, std::atan2(320.0, 320.0), 1e-12);
  EXPECT_EQ(g.ny, 60);
  EXPECT_EQ(g.nx, static_cast<int>(std::ceil(std::hypot(320.0, 320.0) + 60.0)));
  EXPECT_LT(corridor.field->memory_bytes(), box.field->memory_bytes() / 4);
  // Points along and across the corridor, at heights from inside the ridges to above them.
  // In free space the corridor's field is the least of the distance to the ground and to its
  // sides (the voxels on its faces, surfaces half a voxel beyond their centres). Its voxels
  // are turned from the tree's and count as ground where they meet it: so its distances are
  // at most the box's (bar interpolation: 0.3 voxel) and less by at most ~1.5 voxels.
  EXPECT_TRUE(corridor.field->sides_occupied());
  const Vector3 a(40.0, -160.0, 0.0), b(360.0, 160.0, 0.0);
  const Vector3 across = Vector3(-1.0, 1.0, 0.0).normalized();
  int compared = 0, by_sides = 0, inside = 0;
  double most_over = -1e9, most_under = -1e9;
  for (double t = 0.0; t <= 1.0; t += 0.01)
    for (double side : {-25.0, -10.0, 0.0, 10.0, 25.0})
      for (double z = -8.0; z <= 60.0; z += 3.7) {
        const Vector3 p = a + t * (b - a) + side * across + Vector3(0.0, 0.0, z);
        ASSERT_TRUE(g.contains(p));
        const Vector3 q = g.to_grid(p);
        const double sides = std::min({q.x() - g.first().x(), g.last().x() - q.x(),
                                       q.y() - g.first().y(), g.last().y() - q.y()}) -
                             0.5 * g.resolution;
        const double d_box = box.field->distance(p), d_corridor = corridor.field->distance(p);
        if (d_box < -1.0) {  // in the ground: in it in both
          EXPECT_LT(d_corridor, 0.0) << p.transpose();
          ++inside;
          continue;
        }
        if (d_box < 0.0) continue;
        const double expected = std::min(d_box, sides);
        most_over = std::max(most_over, d_corridor - expected);
        most_under = std::max(most_under, expected - d_corridor);
        by_sides += sides < d_box;
        ++compared;
      }
  // Measured: over by 0.20 m (where two samplings interpolate differently), under by 1.51 m.
  EXPECT_LT(most_over, 0.3);
  EXPECT_LT(most_under, 1.6);
  EXPECT_GT(compared, 1000);
  EXPECT_GT(inside, 500);              // the comparison reaches into the ground
  EXPECT_GT(by_sides, compared / 10);  // and far enough above it that the sides are nearer
  // Outside the corridor but inside the box's: not the field's.
  EXPECT_FALSE(g.contains(Vector3(360.0, -160.0, 30.0)));
}

TEST(FieldCorridor, WithARouteInTheLinesCorridorItIsNotWidened) {
  config::Scenario scenario;
  const config::LoadResult loaded =
      parse(diagonal("    field_corridor: {width: 60.0, route_resolution: 4.0}\n"), scenario);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_TRUE(scenario.corridor_route.ok());  // over the ridges, in the corridor
  EXPECT_FALSE(scenario.corridor_widened);
  EXPECT_EQ(scenario.field->grid().ny, 60);
}

TEST(FieldCorridor, BadCorridorsAreRefusedWithTheirCause) {
  const std::pair<std::string, std::string> cases[] = {
      {"    field_corridor: {width: 0.0}\n", "need width > 0"},
      {"    field_corridor: {width: 60.0, from: [0.0, 1e300]}\n", "the distance field would have"},
      {"    field_corridor: {width: 60.0, to: [.nan, 0.0]}\n", "finite from and to"},
      {"    field_corridor: {length: 60.0}\n", "length"},
      {"    field_corridor: 60.0\n", "expected {width: W}"},
      {"    field_corridor: {width: 60.0}\n    field_box: [0, 0, 0, 1, 1, 1]\n", "not both"},
      {"    field_corridor: {width: 1e7}\n", "the distance field would have"},
      {"    field_box: [-1e6, -1e6, -12.0, 1e6, 1e6, 90.0]\n", "the distance field would have"},
  };
  for (const auto& [field, cause] : cases) {
    config::Scenario scenario;
    const config::LoadResult loaded = parse(diagonal(field), scenario);
    EXPECT_FALSE(loaded.ok) << field;
    EXPECT_NE(loaded.error.find(cause), std::string::npos) << field << ": " << loaded.error;
  }
}

TEST(FieldCorridor, TheGuidesRouteStaysInItAndThePlanFromItConvergesExactlyClear) {
  config::Scenario scenario;
  ASSERT_TRUE(parse(diagonal("    field_corridor: {width: 60.0}\n"), scenario).ok);
  const planner::GridGeometry& g = scenario.field->grid();
  planner::ProblemDefinition P = scenario.problem;
  const planner::GuideResult guide = planner::plan_guide(P, scenario.guide);
  ASSERT_EQ(guide.status, planner::GuideStatus::routed);  // the line meets a ridge
  EXPECT_GT(guide.clearance, 0.0);
  ASSERT_GE(P.guess.waypoint_count, 1);
  for (int i = 0; i < P.guess.waypoint_count; ++i) {
    EXPECT_TRUE(g.contains(P.guess.waypoints[i])) << P.guess.waypoints[i].transpose();
  }
  planner::CoarseToFineSolver solver(P);
  planner::Trajectory x(P.N);
  const planner::CoarseToFineSummary& summary = solver.solve(x);
  ASSERT_EQ(summary.final.status, planner::SolveStatus::converged);
  EXPECT_LE(summary.final.max_violation, 1e-8);
  EXPECT_LT((x.knots[P.N].p - P.boundary.p_final).norm(), 1e-6);
  // Checked exactly and repaired as dmoc-solve does (the field approximates the voxels;
  // measured: 0.30 m against d_s = 0.5 before the repair; 0.18 m with the box's field).
  const planner::RepairResult repaired =
      planner::enforce_exact_clearance(solver.finest(), x, summary.final, *scenario.map);
  EXPECT_EQ(repaired.summary.status, planner::SolveStatus::converged);
  EXPECT_TRUE(repaired.check.ok) << repaired.check.min_clearance;
  EXPECT_LE(repaired.repairs, 2);
  for (int k = 0; k <= P.N; ++k) {
    EXPECT_TRUE(g.contains(x.knots[k].p)) << k;
  }
}

// The wall with one gap, 25 m off the line (wall_gap.yaml), its field in a corridor 30 m
// wide: along the line the gap lies outside it; fitted around the guide's route in a
// coarse field, it holds the gap.
std::string wall_corridor(const std::string& corridor) {
  std::string text;
  EXPECT_TRUE(config::yaml::read_text_file(kScenarios + "wall_gap.yaml", text));
  const std::string box = "    field_box: [-2.0, -40.0, -3.0, 102.0, 40.0, 24.0]\n";
  const std::size_t at = text.find(box);
  EXPECT_NE(at, std::string::npos);
  return text.replace(at, box.size(), corridor);
}

TEST(FieldCorridor, FittedAroundTheGuidesRouteItHoldsTheWallsGapAndTheLinesDoesNot) {
  config::Scenario line, fitted;
  ASSERT_TRUE(parse(wall_corridor("    field_corridor: {width: 30.0}\n"), line).ok);
  const config::LoadResult loaded =
      parse(wall_corridor("    field_corridor: {width: 30.0, route_resolution: 2.0}\n"), fitted);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_EQ(line.corridor_route.status, planner::GuideStatus::not_run);
  ASSERT_EQ(fitted.corridor_route.status, planner::GuideStatus::routed);
  EXPECT_TRUE(fitted.corridor_widened);  // no route in the line's corridor
  const Vector3 gap(50.0, 25.0, 3.0);    // in the gap (the wall at x 48..52)
  EXPECT_FALSE(line.field->grid().contains(gap));
  EXPECT_TRUE(fitted.field->grid().contains(gap));
  EXPECT_EQ(line.field->grid().ny, 60);  // 30 m at 0.5 m
  // The route passes the gap within 4 m of its centre (y = 25): the corridor holds 15 m
  // beyond it.
  EXPECT_GE(fitted.field->grid().last().y(), 25.0 - 4.0 + 15.0 - 0.5);
  EXPECT_LE(fitted.field->grid().first().y(), -15.0 + 0.25);  // voxel centres
  EXPECT_GT(fitted.field->distance(gap), 1.5);
  // In the line's corridor there is no way round; in the fitted one the guide finds one, and
  // the full plan converges through the gap.
  planner::ProblemDefinition along = line.problem, around = fitted.problem;
  EXPECT_EQ(planner::plan_guide(along, line.guide).status, planner::GuideStatus::no_route);
  ASSERT_EQ(planner::plan_guide(around, fitted.guide).status, planner::GuideStatus::routed);
  planner::CoarseToFineSolver solver(around);
  planner::Trajectory x(around.N);
  const planner::CoarseToFineSummary& summary = solver.solve(x);
  ASSERT_EQ(summary.final.status, planner::SolveStatus::converged);
  const planner::RepairResult repaired =
      planner::enforce_exact_clearance(solver.finest(), x, summary.final, *fitted.map);
  EXPECT_TRUE(repaired.check.ok) << repaired.check.min_clearance;
  bool through_the_gap = false;
  for (int k = 0; k < around.N; ++k) {
    const Vector3 a = x.knots[k].p, b = x.knots[k + 1].p;
    if ((a.x() - 50.0) * (b.x() - 50.0) <= 0.0)
      through_the_gap = std::abs(0.5 * (a.y() + b.y()) - 25.0) < 4.0;
  }
  EXPECT_TRUE(through_the_gap);
}

TEST(FieldCorridor, TheDaemonKeepsGoalsAndStatesInItAndRebuildsItOnANewMap) {
  config::Scenario scenario;
  ASSERT_TRUE(parse(diagonal("    field_corridor: {width: 60.0}\n"), scenario).ok);
  std::vector<std::string> warnings, logs;
  daemon::ServiceOutput output;
  output.plan = [](const plan_t&) {};
  output.status = [](const planner_status_t&) {};
  output.log = [&](int level, const char* text) { (level <= 1 ? warnings : logs).push_back(text); };
  daemon::PlannerService service(daemon::lockstep_options(daemon::ServiceOptions{}), scenario,
                                 output);
  // A goal inside the map and clear of the ground, but off the corridor: not the field's.
  const Vector3 off(360.0, -160.0, 45.0);
  ASSERT_FALSE(scenario.field->grid().contains(off));
  goal_t goal{};
  goal.utime = 5;
  goal.goal_id = 9;
  for (int a = 0; a < 3; ++a)
    goal.p[a] = off[a];
  const auto goal_bytes = messages::encode(goal);
  service.on_goal(goal_bytes.data(), static_cast<int>(goal_bytes.size()));
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.back().find("goal 9: outside the map's field corridor"), std::string::npos)
      << warnings.back();
  // A vehicle state there: outside the envelope (the field's box and its margin).
  ContinuousState state;
  state.p = off;
  ControlInput hover;
  hover.u = Vector2(scenario.problem.vehicle.m * scenario.problem.vehicle.g, 0.0);
  vehicle_state_t message;
  messages::from_state(state, hover, 1000, message, vehicle_state_t::MODE_TRACKING);
  const auto state_bytes = messages::encode(message);
  service.on_state(state_bytes.data(), static_cast<int>(state_bytes.size()));
  EXPECT_NE(warnings.back().find("outside the map box"), std::string::npos) << warnings.back();
  // The same map sent as an update: the field rebuilt on the same turned grid, its sides
  // occupied, sample for sample the one built from the scenario.
  const std::vector<float> before = scenario.field->samples();
  const planner::GridGeometry grid = scenario.field->grid();
  std::ostringstream blob;
  ASSERT_TRUE(scenario.map->writeBinary(blob));
  const std::string data = blob.str();
  map_update_t update{};
  update.utime = 2000;
  update.map_id = 4;
  update.data.assign(data.begin(), data.end());
  update.size = static_cast<int>(update.data.size());
  const auto map_bytes = messages::encode(update);
  service.on_map(map_bytes.data(), static_cast<int>(map_bytes.size()));
  ASSERT_FALSE(logs.empty());
  EXPECT_NE(logs.back().find("map 4 loaded"), std::string::npos) << logs.back();
  EXPECT_EQ(scenario.field->grid().yaw, grid.yaw);
  EXPECT_EQ(scenario.field->grid().nx, grid.nx);
  EXPECT_TRUE(scenario.field->sides_occupied());
  EXPECT_TRUE(scenario.field->samples() == before);
}

}  // namespace
