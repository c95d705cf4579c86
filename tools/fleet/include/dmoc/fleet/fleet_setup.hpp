// A fleet file loaded with what its vehicles share: the scenario (terrain, problem) and
// the simulated vehicle.
#pragma once

#include <string>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/sim/options.hpp"

namespace dmoc::fleet {

/// A fleet file with what its vehicles share: the scenario (terrain, problem) and the
/// simulator's model and options.
struct FleetSetup {
  config::Fleet fleet;
  config::Scenario scenario;
  HelicopterParameters vehicle;
  sim::SimulatorOptions sim_options;
  /// The closest two vehicles' centres may come in the downwash metric: d_v plus both
  /// hulls' radii (the hulls' distance is at least the centres' less the radii).
  double centre_bound(double separation_distance = 1.0) const;
};

/// Loads a fleet file, its scenario (maps cached as `map` says) and simulator; a nonzero
/// selection seed also seeds the wind.
config::LoadResult load_fleet_setup(const std::string& path,
                                    const config::FleetSelection& selection,
                                    const config::LoadOptions& map, FleetSetup& setup);

}  // namespace dmoc::fleet
