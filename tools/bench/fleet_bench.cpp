// dmoc-bench-fleet: fleets flown in one process in lockstep (LockstepFleet), over seeds:
// each vehicle's arrival, travel time against its solo flight, the closest approach, and
// replan times.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/config/sim_config.hpp"
#include "dmoc/fleet/lockstep_fleet.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;

struct Run {
  double closest = 0.0;
  int arrived = 0;
  std::vector<double> travel, replan_ms;
};

Run fly(config::Scenario& scenario, const config::Fleet& fleet, const HelicopterParameters& vehicle,
        const sim::SimulatorOptions& sim_options, int only = -1) {
  fleet::LockstepFleetOptions options;
  if (std::getenv("DMOC_FLEET_CONVERGED"))
    options.service.horizon.window_mode = planner::WindowMode::converged;
  if (const char* scale = std::getenv("DMOC_FLEET_SCALE"))
    options.service.horizon.separation_scale = std::atof(scale);
  if (const char* end = std::getenv("DMOC_FLEET_END"))
    options.service.horizon.neighbour_allowance.end_acceleration = std::atof(end);
  if (const char* cushion = std::getenv("DMOC_FLEET_CUSHION"))
    options.service.horizon.separation_cushion = std::atof(cushion);
  if (const char* offset = std::getenv("DMOC_FLEET_OFFSET"))
    options.service.horizon.passing_offset = std::atof(offset);
  if (std::getenv("DMOC_FLEET_STATUS"))
    options.status = [](int id, const planner_status_t& status) {
      std::fprintf(stderr, "vehicle %d status: %.2f kind %d it %d viol %.3g cost %.4g %s\n", id,
                   1e-6 * static_cast<double>(status.utime), status.kind, status.iterations,
                   status.max_violation, status.cost, status.text);
    };
  if (std::getenv("DMOC_FLEET_LOG"))
    options.log = [](int id, int level, const char* text) {
      if (level <= 1) std::fprintf(stderr, "vehicle %d: %s\n", id, text);
    };
  fleet::LockstepFleet lockstep(scenario, vehicle, sim_options, options);
  for (int i = 0; i < static_cast<int>(fleet.vehicles.size()); ++i)
    if (only < 0 || only == i) lockstep.add(fleet.vehicles[static_cast<std::size_t>(i)]);
  if (std::getenv("DMOC_FLEET_TRAFFIC"))
    lockstep.set_delivery([&lockstep](int from, const std::vector<std::uint8_t>& bytes) {
      traffic_t t;
      messages::reserve(t);
      messages::Check why;
      if (messages::decode(bytes.data(), static_cast<int>(bytes.size()), t, why) &&
          lockstep.time() > 0.95 && lockstep.time() < 1.4) {
        std::printf("traffic from %d at %.2f: start %.3f dt %.3f n %d state %d:", from + 1,
                    lockstep.time(), 1e-6 * static_cast<double>(t.start_utime), t.dt, t.n, t.state);
        for (int k = 0; k < t.n; k += 8)
          std::printf(" (%.1f %.1f %.1f)", t.samples[k].p[0], t.samples[k].p[1], t.samples[k].p[2]);
        std::printf("\n");
      }
      for (int j = 0; j < lockstep.size(); ++j)
        if (j != from) lockstep.deliver(j, bytes);
    });
  lockstep.run(fleet);
  Run run;
  run.closest = lockstep.closest_centres();
  if (std::getenv("DMOC_FLEET_CLOSEST")) {
    const double tc = lockstep.closest_time();
    for (int i = 0; i < lockstep.size(); ++i)
      for (const auto& s : lockstep.record(i).flown)
        if (std::abs(s.t - tc) < 0.6)
          std::printf("    %d t %.2f p %.2f %.2f %.2f v %.2f %.2f %.2f\n", i + 1, s.t, s.p.x(),
                      s.p.y(), s.p.z(), s.v.x(), s.v.y(), s.v.z());
  }
  for (int i = 0; i < lockstep.size(); ++i) {
    const fleet::VehicleRecord& r = lockstep.record(i);
    if (r.arrived_time >= 0.0) ++run.arrived;
    run.travel.push_back(r.arrived_time >= 0.0 ? r.arrived_time - r.goal_time : -1.0);
    run.replan_ms.insert(run.replan_ms.end(), r.replan_ms.begin(), r.replan_ms.end());
    std::printf("  vehicle %d: arrived %s %.2f s, path %.1f m, holds %d, fallbacks %d of %d\n",
                r.id, r.arrived_time >= 0 ? "yes" : "NO", run.travel.back(), r.path_length, r.holds,
                r.fallbacks, r.plans);
  }
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "config/fleets/circle.yaml";
  int vehicles = 0, seeds = 1;
  bool solo = false;
  process::CommandLine command_line("dmoc-bench-fleet", "fleets flown in lockstep in one process");
  command_line.positional("fleet", path, "fleet YAML", false);
  command_line.option("--vehicles", vehicles, "how many (0: the file's)", 0, 16);
  command_line.option("--seeds", seeds, "seeds 1..n", 1, 1000);
  command_line.flag("--solo", solo, "also fly each vehicle alone");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  for (int seed = 1; seed <= seeds; ++seed) {
    config::Fleet fleet;
    config::LoadResult loaded =
        config::load_fleet(path, {vehicles, static_cast<std::uint64_t>(seed)}, fleet);
    if (!loaded.ok) return std::fprintf(stderr, "%s\n", loaded.error.c_str()), 1;
    config::Scenario scenario;
    loaded = config::load_scenario(fleet.scenario, scenario,
                                   config::LoadOptions{config::default_map_cache()});
    if (!loaded.ok) return std::fprintf(stderr, "%s\n", loaded.error.c_str()), 1;
    HelicopterParameters vehicle;
    sim::SimulatorOptions sim_options;
    ContinuousState initial;
    loaded = config::load_simulator(fleet.sim, vehicle, sim_options, initial);
    if (!loaded.ok) return std::fprintf(stderr, "%s\n", loaded.error.c_str()), 1;
    sim_options.wind.seed = static_cast<unsigned>(seed);
    std::printf("seed %d, %zu vehicles\n", seed, fleet.vehicles.size());
    const Run run = fly(scenario, fleet, vehicle, sim_options);
    std::printf("  closest centres %.2f m; arrived %d\n", run.closest, run.arrived);
    if (solo)
      for (int i = 0; i < static_cast<int>(fleet.vehicles.size()); ++i)
        fly(scenario, fleet, vehicle, sim_options, i);
  }
  return 0;
}
