// dmoc-bench-guide: the global guide per scenario (time, samples, route; medians and the
// worst over seeds) and what it is worth: the full plan (coarse-to-fine, as the daemon
// solves it) from the guide's route against the straight line, in one run.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/process/statistics.hpp"

namespace {

using namespace dmoc;
using process::median;
using Clock = std::chrono::steady_clock;

struct Solve {
  const char* status = "";
  int iterations = 0;
  double ms = 0.0;
  double clearance = 0.0;
};

Solve solve(const config::Scenario& scenario, const planner::ProblemDefinition& problem) {
  const auto start = Clock::now();
  planner::CoarseToFineSolver solver(problem);
  planner::Trajectory x(problem.N);
  const planner::SolveSummary summary = solver.solve(x).final;
  Solve s;
  s.ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  s.status = planner::to_string(summary.status);
  s.iterations = summary.iterations;
  s.clearance =
      planner::check_plan(x, problem.vehicle.body, *scenario.map, problem.terrain.safety_distance)
          .min_clearance;
  return s;
}

// The guide over seeds 1..n on the scenario without its route: a table row.
void guide_row(config::Scenario& scenario, int seeds) {
  planner::ProblemDefinition& base = scenario.problem;
  const bool had_route = base.guess.waypoint_count > 0;
  base.guess.waypoint_count = 0;  // the guide's problem: no route given
  std::vector<double> ms, samples;
  int waypoints = 0;
  double length = 0.0;
  int failures = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    planner::ProblemDefinition P = base;
    planner::GuideOptions options = scenario.guide;
    options.seed = static_cast<std::uint32_t>(seed);
    const planner::GuideResult guide = planner::plan_guide(P, options);
    ms.push_back(guide.milliseconds);
    samples.push_back(guide.samples);
    failures += !guide.ok();
    if (seed == 1) {
      waypoints = guide.waypoints;
      length = guide.length;
    }
  }
  const planner::GridGeometry& g = scenario.field->grid();
  char extent[64];
  std::snprintf(extent, sizeof extent, "%.0f x %.0f m", g.resolution * (g.nx - 1),
                g.resolution * (g.ny - 1));
  std::printf("| %s%s | %s | %.2f / %.2f%s | %.0f | %d | %.0f | %.0f |\n", scenario.name.c_str(),
              had_route ? " (its waypoints dropped)" : "", extent, median(ms),
              *std::max_element(ms.begin(), ms.end()),
              failures ? (" (" + std::to_string(failures) + " failed)").c_str() : "",
              median(samples), waypoints, length,
              (base.boundary.p_final - base.boundary.p_initial).norm());
}

}  // namespace

int main(int argc, char** argv) {
  std::string path_option;
  int seeds = 20;
  bool no_solves = false;
  process::CommandLine command_line(
      "dmoc-bench-guide",
      "The global guide per scenario (medians and worst over seeds) and the full plan from its "
      "route against the straight line.");
  command_line.positional("scenario", path_option,
                          "a scenario YAML with terrain (default: the canyon without its "
                          "waypoints, wall_gap, ridges_1km)",
                          false);
  command_line.option("--seeds", seeds, "guide runs per scenario, seeds 1..n", 1, 1000);
  command_line.flag("--no-solves", no_solves, "the guide only");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::vector<std::string> paths{path_option};
  if (path_option.empty()) {
    paths = {"config/scenarios/canyon.yaml", "config/scenarios/wall_gap.yaml",
             "config/scenarios/ridges_1km.yaml"};
  }
  std::printf(
      "| scenario | extent | guide ms (median / worst) | samples (median) | waypoints | route "
      "m | straight m |\n|---|---|---:|---:|---:|---:|---:|\n");
  std::vector<std::string> solve_rows;
  for (const std::string& path : paths) {
    config::Scenario scenario;
    const config::LoadResult loaded = config::load_scenario(path, scenario);
    if (!loaded.ok || !scenario.map) {
      std::fprintf(stderr, "dmoc-bench-guide: %s\n",
                   loaded.ok ? (path + ": no terrain map").c_str() : loaded.error.c_str());
      return 2;
    }
    guide_row(scenario, seeds);
    planner::ProblemDefinition& base = scenario.problem;
    std::fflush(stdout);
    if (no_solves) continue;
    planner::ProblemDefinition guided = base;
    planner::plan_guide(guided, scenario.guide);
    const Solve from_guide = solve(scenario, guided);
    const Solve from_line = solve(scenario, base);
    char row[256];
    std::snprintf(
        row, sizeof row,
        "| %s | %s, %d it, %.0f ms, clearance %.2f m | %s, %d it, %.0f ms, clearance %.2f m |",
        scenario.name.c_str(), from_guide.status, from_guide.iterations, from_guide.ms,
        from_guide.clearance, from_line.status, from_line.iterations, from_line.ms,
        from_line.clearance);
    solve_rows.push_back(row);
  }
  if (!no_solves) {
    std::printf(
        "\nFull plan, coarse-to-fine (exact check clearance; d_s = 0.5 m):\n\n| scenario | from "
        "the "
        "guide's route | from the straight line |\n|---|---|---|\n");
    for (const std::string& row : solve_rows)
      std::printf("%s\n", row.c_str());
  }
  return 0;
}
