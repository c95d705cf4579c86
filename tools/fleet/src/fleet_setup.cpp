#include "dmoc/fleet/fleet_setup.hpp"

#include "dmoc/config/sim_config.hpp"

namespace dmoc::fleet {

double FleetSetup::centre_bound(double separation_distance) const {
  return separation_distance + 2.0 * hull_radius(scenario.problem.vehicle.body);
}

config::LoadResult load_fleet_setup(const std::string& path,
                                    const config::FleetSelection& selection,
                                    const config::LoadOptions& map, FleetSetup& setup) {
  config::LoadResult loaded = config::load_fleet(path, selection, setup.fleet);
  if (loaded.ok) loaded = config::load_scenario(setup.fleet.scenario, setup.scenario, map);
  ContinuousState initial;
  if (loaded.ok)
    loaded = config::load_simulator(setup.fleet.sim, setup.vehicle, setup.sim_options, initial);
  if (selection.seed != 0) setup.sim_options.wind.seed = static_cast<unsigned>(selection.seed);
  return loaded;
}

}  // namespace dmoc::fleet
