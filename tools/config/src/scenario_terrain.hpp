// The `terrain:` block of a scenario: the map (built, cached or read) and its distance field
// (scenario_config.cpp's reader calls it).
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "dmoc/config/scenario_config.hpp"

namespace dmoc::config::detail {

void read_terrain(const YAML::Node& node, const std::string& directory,
                  const LoadOptions& load_options, Scenario& out);

}  // namespace dmoc::config::detail
