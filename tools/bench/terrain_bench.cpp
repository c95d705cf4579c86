// dmoc-bench-terrain: the canyon map and distance field (build time, memory), the cost of
// one clearance query per body sphere, and the canyon solve (cold and coarse-to-fine),
// medians over repeats.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/transcription/clearance.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/process/statistics.hpp"
#include "dmoc/terrain/terrain.hpp"

namespace {

using namespace dmoc;
using process::median;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Median ns per query over `queries` points cycled from sample, repeats times.
template <class Query>
double time_queries(const std::vector<Vector3>& sample, int repeats, Query query) {
  const int queries = 1 << 20;
  std::vector<double> ns;
  double sink = 0.0;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < queries; ++i)
      sink += query(sample[i & 4095]);
    ns.push_back(1e6 * ms_since(start) / queries);
  }
  if (sink == 12345.678) std::printf(" ");
  return median(ns);
}

// Map and field builds: the scenario loaded repeats times; false when it does not load.
bool time_builds(const std::string& path, int repeats, config::Scenario& scenario) {
  std::vector<double> map_ms, field_ms;
  for (int r = 0; r < repeats; ++r) {
    const config::LoadResult loaded = config::load_scenario(path, scenario);
    if (!loaded.ok) {
      std::fprintf(stderr, "dmoc-bench-terrain: %s\n", loaded.error.c_str());
      return false;
    }
    map_ms.push_back(1e3 * scenario.map_build_seconds);
    field_ms.push_back(1e3 * scenario.field_build_seconds);
  }
  const planner::GridGeometry& g = scenario.field->grid();
  std::printf("| quantity | median |\n|---|---:|\n");
  std::printf("| canyon OcTree build (%zu leaves, %.1f MB) | %.1f ms |\n",
              scenario.map->getNumLeafNodes(), scenario.map->memoryUsage() / 1e6, median(map_ms));
  std::printf("| distance field build (%d x %d x %d at %.2f m, %.1f MB) | %.1f ms |\n", g.nx, g.ny,
              g.nz, g.resolution, scenario.field->memory_bytes() / 1e6, median(field_ms));
  return true;
}

// Field and clearance queries at random points in the flight region (cache-cold), along a
// path 0.03 m apart (as a plan's knots and midpoints query it), and on a turned grid.
void time_field_queries(const config::Scenario& scenario, int repeats) {
  std::mt19937 random(1);
  std::uniform_real_distribution<double> ux(0.0, 120.0), uy(-15.0, 15.0), uz(0.5, 18.0);
  std::vector<Vector3> points(4096), path_points(4096);
  for (auto& p : points)
    p = Vector3(ux(random), uy(random), uz(random));
  for (int i = 0; i < 4096; ++i) {
    const double x = 0.03 * i;
    path_points[i] = Vector3(x, 3.0 * std::sin(0.05 * x), 4.0 + std::cos(0.1 * x));
  }
  const planner::SignedDistanceField& field = *scenario.field;
  auto with_gradient = [&](const planner::SignedDistanceField& f) {
    return [&f](const Vector3& p) {
      Vector3 gradient;
      return f.distance(p, &gradient) + gradient.x();
    };
  };
  auto with_hessian = [&](const planner::SignedDistanceField& f) {
    return [&f](const Vector3& p) {
      Vector3 gradient;
      Matrix3 hessian;
      return f.distance(p, &gradient, &hessian) + hessian(0, 1);
    };
  };
  const double value_ns =
      time_queries(points, repeats, [&](const Vector3& p) { return field.distance(p); });
  const double gradient_ns = time_queries(points, repeats, with_gradient(field));
  const double hessian_ns = time_queries(points, repeats, with_hessian(field));
  const BodySphere& sphere = scenario.problem.vehicle.body.spheres[0];
  const double constraint_ns = time_queries(points, repeats, [&](const Vector3& p) {
    planner::ClearanceDerivatives d;
    planner::knot_clearance(field, Matrix3::Identity(), p, sphere.center, sphere.radius, 0.5, false,
                            d);
    return d.value;
  });
  // The same samples on a grid turned by 0.3 rad (a corridor's field): the query rotates p
  // in and the derivatives out.
  planner::GridGeometry turned = field.grid();
  turned.yaw = 0.3;
  std::vector<std::uint8_t> occupied(turned.size());
  for (std::size_t i = 0; i < occupied.size(); ++i)
    occupied[i] = field.samples()[i] < 0.0f ? 1 : 0;
  const planner::SignedDistanceField turned_field =
      planner::SignedDistanceField::from_occupancy(turned, occupied);
  std::vector<Vector3> turned_points(points.size());  // the same places in the turned grid
  for (std::size_t i = 0; i < points.size(); ++i)
    turned_points[i] = turned.to_world(points[i]);
  const double turned_hessian_ns = time_queries(turned_points, repeats, with_hessian(turned_field));
  const double path_gradient_ns = time_queries(path_points, repeats, with_gradient(field));
  std::printf(
      "| field query: value (random points) | %.1f ns |\n| field query: value + gradient (random "
      "points) | %.1f ns |\n",
      value_ns, gradient_ns);
  std::printf("| field query: value + gradient (points along a path) | %.1f ns |\n",
              path_gradient_ns);
  std::printf("| field query: value + gradient + Hessian (random points) | %.1f ns |\n",
              hessian_ns);
  std::printf(
      "| field query on a turned grid (a corridor's): value + gradient + Hessian (random "
      "points) | %.1f ns |\n",
      turned_hessian_ns);
  std::printf(
      "| knot clearance constraint per body sphere (value + gradient, random points) | %.1f ns |\n",
      constraint_ns);
}

// The canyon solve: cold, coarse-to-fine, and the exact check.
void time_solves(const config::Scenario& scenario, int repeats) {
  const planner::ProblemDefinition& P = scenario.problem;
  std::vector<double> cold_ms, c2f_ms, check_ms;
  int cold_iterations = 0, c2f_iterations = 0;
  planner::Trajectory x(P.N);
  planner::InteriorPointSolver cold(P);
  planner::CoarseToFineSolver c2f(P);
  for (int r = 0; r < repeats; ++r) {
    cold.nlp().initial_guess(x);
    const planner::SolveSummary s = cold.solve(x);
    cold_ms.push_back(s.solve_ms);
    cold_iterations = s.iterations;
    const auto start = Clock::now();
    const planner::ExactCheckResult check =
        planner::check_plan(x, P.vehicle.body, *scenario.map, P.terrain.safety_distance);
    check_ms.push_back(ms_since(start));
    if (r == 0) {
      std::printf("| canyon cold solve N = %d: status %s, min exact clearance %.3f m | |\n", P.N,
                  planner::to_string(s.status), check.min_clearance);
    }
    const planner::CoarseToFineSummary& f = c2f.solve(x);
    c2f_ms.push_back(f.final.solve_ms);
    c2f_iterations = f.final.iterations;
  }
  std::printf("| canyon cold solve (%d iterations) | %.1f ms |\n", cold_iterations,
              median(cold_ms));
  std::printf("| canyon coarse-to-fine solve (%d iterations over levels) | %.1f ms |\n",
              c2f_iterations, median(c2f_ms));
  std::printf("| exact libccd check of the plan | %.1f ms |\n", median(check_ms));
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "config/scenarios/canyon.yaml";
  int repeats = 5;
  process::CommandLine command_line(
      "dmoc-bench-terrain",
      "Map build, distance field, clearance queries and the exact check: medians.");
  command_line.positional("scenario", path, "scenario YAML with a terrain map", false);
  command_line.option("--repeats", repeats, "builds per figure", 1);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  config::Scenario scenario;
  if (!time_builds(path, repeats, scenario)) return 2;
  time_field_queries(scenario, repeats);
  time_solves(scenario, repeats);
  return 0;
}
