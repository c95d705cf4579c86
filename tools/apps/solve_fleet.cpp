// dmoc-solve --fleet: a fleet file's vehicles planned jointly (the centralized reference,
// dmoc/fleet/fleet_reference.hpp), each also alone; a table per vehicle and, optionally,
// the plans as JSON.
#include "solve_fleet.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

#include "dmoc/fleet/fleet_reference.hpp"
#include "dmoc/process/json.hpp"

namespace dmoc {

int solve_fleet(const FleetSolveOptions& options) {
  fleet::FleetSetup setup;
  const config::LoadResult loaded =
      fleet::load_fleet_setup(options.path, {options.vehicles, options.seed},
                              config::LoadOptions{config::default_map_cache()}, setup);
  if (!loaded.ok) return std::fprintf(stderr, "dmoc-solve: %s\n", loaded.error.c_str()), 2;
  fleet::FleetReferenceOptions reference_options;
  if (options.N > 0) reference_options.N = options.N;
  reference_options.separation_distance = options.separation;
  reference_options.solver.max_iterations = options.max_iterations;
  const fleet::FleetReference r = fleet::solve_fleet_reference(setup, reference_options);
  if (!r.error.empty()) return std::fprintf(stderr, "dmoc-solve: %s\n", r.error.c_str()), 2;
  const planner::SolveSummary& s = r.joint.summary;
  std::printf(
      "fleet %s: %zu vehicles planned jointly, N = %d, pairs kept %.2f m apart (centres, "
      "downwash metric)\n",
      setup.fleet.name.c_str(), setup.fleet.vehicles.size(), reference_options.N, r.distance);
  std::printf("joint          %s, %d IPOPT iterations, %.0f ms, cost %.6g, max violation %.1e\n",
              planner::to_string(s.status), s.iterations, s.solve_ms, s.cost, s.max_violation);
  std::printf("closest        %.3f m, vehicles %d and %d\n", r.joint.closest,
              r.joint.closest_a >= 0 ? setup.fleet.vehicles[r.joint.closest_a].id : 0,
              r.joint.closest_b >= 0 ? setup.fleet.vehicles[r.joint.closest_b].id : 0);
  std::printf(
      "| vehicle | alone | cost alone | cost joint | joint / alone | duration (s) |\n"
      "|---:|---|---:|---:|---:|---:|\n");
  nlohmann::json vehicles = nlohmann::json::array();
  double alone = 0.0;
  for (std::size_t a = 0; a < r.plans.size(); ++a) {
    const double joint = r.joint.costs.empty() ? 0.0 : r.joint.costs[a];
    alone += r.solo_costs[a];
    std::printf("| %d | %s | %.6g | %.6g | %.4f | %.2f |\n", setup.fleet.vehicles[a].id,
                planner::to_string(r.solo_status[a]), r.solo_costs[a], joint,
                joint / r.solo_costs[a], r.plans[a].duration());
    nlohmann::json knots = nlohmann::json::array();
    for (int k = 0; k <= r.plans[a].N; ++k) {
      const Vector3& p = r.plans[a].knots[static_cast<std::size_t>(k)].p;
      knots.push_back({p.x(), p.y(), p.z()});
    }
    vehicles.push_back({{"vehicle", setup.fleet.vehicles[a].id},
                        {"cost_alone", r.solo_costs[a]},
                        {"cost_joint", joint},
                        {"duration_s", r.plans[a].duration()},
                        {"p", knots}});
  }
  std::printf("all            joint / alone %.4f\n", s.cost / alone);
  if (!options.json.empty()) {
    const nlohmann::json out = {
        {"fleet", setup.fleet.name},    {"status", planner::to_string(s.status)},
        {"iterations", s.iterations},   {"cost", s.cost},
        {"cost_alone", alone},          {"max_violation", s.max_violation},
        {"closest_m", r.joint.closest}, {"distance_m", r.distance},
        {"N", reference_options.N},     {"vehicles", vehicles}};
    if (!process::write_json_file(options.json, out))
      return std::fprintf(stderr, "dmoc-solve: cannot write %s\n", options.json.c_str()), 1;
    std::printf("wrote %s\n", options.json.c_str());
  }
  return s.status == planner::SolveStatus::converged ? 0 : 1;
}

}  // namespace dmoc
