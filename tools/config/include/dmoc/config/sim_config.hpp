// YAML loading of the simulated vehicle (config/sim/*.yaml): its vehicle file, step and
// publish rate, the onboard controller, the start, wind and model mismatch. Errors name
// the file, the key and the line.
#pragma once

#include <string>

#include "dmoc/config/vehicle_config.hpp"
#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/sim/options.hpp"

namespace dmoc::config {

/// Reads the `simulator` block of a file; its `vehicle` path is relative to the file.
/// `initial` keeps the values it has where the file gives none.
LoadResult load_simulator(const std::string& path, HelicopterParameters& vehicle,
                          sim::SimulatorOptions& options, ContinuousState& initial);

}  // namespace dmoc::config
