// dmoc-bench-fleet: fleets flown in one process in lockstep (LockstepFleet), planners
// cycling at once and traffic delivered after each cycle, over seeds (start and goal
// jitter, wind): per fleet size, separation violations (the closest centres in the
// downwash metric against d_v plus both hulls' radii, at every 1 ms step), arrivals, the
// travel time against each vehicle's solo flight, yields, holds, fallbacks, window replan
// times. Medians over the runs; the JSON has every run.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/fleet/lockstep_fleet.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/process/statistics.hpp"

namespace {

using namespace dmoc;

using Setup = fleet::FleetSetup;

struct Run {
  double closest = 0.0;
  int arrived = 0, yields = 0, holds = 0, fallbacks = 0, plans = 0;
  std::vector<double> travel, replan_ms;
};

// Every full plan's outcome, to stderr: when, which vehicle, its SQP iterations and time.
void trace_full_plans(fleet::LockstepFleetOptions& options, const fleet::LockstepFleet*& clock) {
  options.status = [&clock](int id, const planner_status_t& status) {
    if (status.kind != planner_status_t::KIND_FULL) return;
    std::fprintf(stderr, "t %6.2f vehicle %d: full plan, %d iterations, %.0f ms, status %d: %s\n",
                 clock ? clock->time() : 0.0, id, status.iterations, 1e-3 * status.solve_us,
                 status.status, reinterpret_cast<const char*>(status.text));
  };
}

Run fly(Setup& s, int only = -1, bool trace = false) {
  fleet::LockstepFleetOptions options;
  const fleet::LockstepFleet* clock = nullptr;
  if (trace) trace_full_plans(options, clock);
  fleet::LockstepFleet lockstep(s.scenario, s.vehicle, s.sim_options, options);
  clock = &lockstep;
  for (int i = 0; i < static_cast<int>(s.fleet.vehicles.size()); ++i)
    if (only < 0 || only == i) lockstep.add(s.fleet.vehicles[static_cast<std::size_t>(i)]);
  lockstep.run(s.fleet);
  Run run;
  run.closest = lockstep.closest_centres();
  for (int i = 0; i < lockstep.size(); ++i) {
    const fleet::VehicleRecord& r = lockstep.record(i);
    run.arrived += r.arrived_time >= 0.0;
    run.travel.push_back(r.arrived_time >= 0.0 ? r.arrived_time - r.goal_time : -1.0);
    run.replan_ms.insert(run.replan_ms.end(), r.replan_ms.begin(), r.replan_ms.end());
    run.yields += r.yields;
    run.holds += r.holds > 0;
    run.fallbacks += r.fallbacks;
    run.plans += r.plans;
  }
  return run;
}

bool load(const std::string& path, int vehicles, int seed, Setup& s) {
  const config::LoadResult loaded =
      fleet::load_fleet_setup(path, {vehicles, static_cast<std::uint64_t>(seed)},
                              config::LoadOptions{config::default_map_cache()}, s);
  if (!loaded.ok) std::fprintf(stderr, "dmoc-bench-fleet: %s\n", loaded.error.c_str());
  return loaded.ok;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "config/fleets/circle.yaml", sizes = "2,4,8", json_path;
  int seeds = 10;
  bool trace = false;
  process::CommandLine command_line("dmoc-bench-fleet",
                                    "fleets flown in lockstep in one process, over seeds");
  command_line.positional("fleet", path, "fleet YAML", false);
  command_line.option("--vehicles", sizes, "fleet sizes, comma-separated");
  command_line.option("--seeds", seeds, "seeds 1..n", 1, 1000);
  command_line.option("--json", json_path, "every run, as JSON");
  command_line.flag("--trace", trace, "every fleet full plan's outcome, to stderr");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  nlohmann::json runs = nlohmann::json::array();
  std::printf(
      "| K | runs | violations | arrived | travel / solo (median, worst) | closest (m) | "
      "yields / vehicle | held | fallbacks | replan p50 / p99 (ms) |\n"
      "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& size : process::split_list(sizes)) {
    const int K = std::stoi(size);
    int violations = 0, arrived = 0, vehicles = 0, held = 0, fallbacks = 0, plans = 0, yields = 0;
    std::vector<double> ratios, closest, replan_ms;
    for (int seed = 1; seed <= seeds; ++seed) {
      Setup s;
      if (!load(path, K, seed, s)) return 1;
      const double bound = s.centre_bound();
      const Run run = fly(s, -1, trace);
      std::vector<double> solo;
      for (int i = 0; i < K; ++i) {
        solo.push_back(fly(s, i).travel[0]);
        if (run.travel[i] > 0.0 && solo.back() > 0.0) ratios.push_back(run.travel[i] / solo.back());
      }
      violations += run.closest < bound;
      arrived += run.arrived;
      vehicles += K;
      held += run.holds;
      yields += run.yields;
      fallbacks += run.fallbacks;
      plans += run.plans;
      closest.push_back(run.closest);
      replan_ms.insert(replan_ms.end(), run.replan_ms.begin(), run.replan_ms.end());
      runs.push_back({{"vehicles", K},
                      {"seed", seed},
                      {"closest_centres", run.closest},
                      {"bound", bound},
                      {"arrived", run.arrived},
                      {"travel", run.travel},
                      {"solo", solo},
                      {"yields", run.yields},
                      {"held", run.holds},
                      {"fallbacks", run.fallbacks},
                      {"plans", run.plans}});
      std::fprintf(stderr, "K %d seed %d: closest %.2f m, arrived %d of %d\n", K, seed, run.closest,
                   run.arrived, K);
    }
    std::printf(
        "| %d | %d | %d | %d / %d | %.2f, %.2f | %.2f (min %.2f) | %.2f | %d | %.1f %% | "
        "%.2f / %.2f |\n",
        K, seeds, violations, arrived, vehicles, ratios.empty() ? 0.0 : process::median(ratios),
        ratios.empty() ? 0.0 : *std::max_element(ratios.begin(), ratios.end()),
        process::median(closest), *std::min_element(closest.begin(), closest.end()),
        static_cast<double>(yields) / vehicles, held, plans ? 100.0 * fallbacks / plans : 0.0,
        process::percentile(replan_ms, 0.5), process::percentile(replan_ms, 0.99));
    std::fflush(stdout);
  }
  if (!json_path.empty()) std::ofstream(json_path) << runs.dump(1) << "\n";
  return 0;
}
