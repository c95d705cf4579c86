// YAML loading of vehicle parameters (config/vehicle/*.yaml). Lives in tools/ because
// core and planner never read files. Errors name the file, the key and the line.
#pragma once

#include <string>

#include "dmoc/core/helicopter.hpp"
#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::config {

struct LoadResult {
  bool ok = false;
  std::string error;  ///< "FILE:LINE: KEY: reason" when !ok
};

/// What a vehicle file says beyond its dynamics, for every scenario that flies it.
struct VehicleDefaults {
  planner::FlightEnvelope limits{};  ///< vehicle.limits (0: none)
  double w_du = 0.0;                 ///< vehicle.shaping.w_du
  double w_sideslip = 0.0;           ///< vehicle.shaping.w_sideslip
};

/// Parses YAML text (source names it in messages) into parameters (and the limits and
/// shaping weights when defaults is given); the top-level key is `vehicle`. Unknown keys
/// are errors, so typos do not pass silently.
LoadResult parse_vehicle(const std::string& yaml_text, const std::string& source,
                         HelicopterParameters& parameters, VehicleDefaults* defaults = nullptr);

/// Reads and parses a file.
LoadResult load_vehicle(const std::string& path, HelicopterParameters& parameters,
                        VehicleDefaults* defaults = nullptr);

}  // namespace dmoc::config
