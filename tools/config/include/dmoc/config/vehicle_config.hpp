// YAML loading of vehicle parameters (config/vehicle/*.yaml). Lives in tools/ because
// core and planner never read files. Errors name the file, the key and the line.
#pragma once

#include <string>

#include "dmoc/core/helicopter.hpp"

namespace dmoc::config {

struct LoadResult {
  bool ok = false;
  std::string error;  ///< "FILE:LINE: KEY: reason" when !ok
};

/// Parses YAML text (source names it in messages) into parameters; the top-level key is
/// `vehicle`. Unknown keys are errors, so typos do not pass silently.
LoadResult parse_vehicle(const std::string& yaml_text, const std::string& source,
                         HelicopterParameters& parameters);

/// Reads and parses a file.
LoadResult load_vehicle(const std::string& path, HelicopterParameters& parameters);

}  // namespace dmoc::config
