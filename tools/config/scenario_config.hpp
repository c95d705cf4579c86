// YAML loading of scenarios (config/scenarios/*.yaml) into planner problem definitions.
// Errors name the file, the line and the key; geometric nonsense (a goal inside an
// obstacle, N out of range) is rejected here with the reason.
#pragma once

#include <memory>
#include <string>

#include "dmoc/planner/distance_field.hpp"
#include "dmoc/planner/problem.hpp"
#include "vehicle_config.hpp"

namespace octomap {
class OcTree;
}

namespace dmoc::config {

inline constexpr int kMaxScenarioN = 2000;

struct Scenario {
  std::string name;
  planner::ProblemDefinition problem;
  /// With a `terrain` block: the map and its distance field (problem.terrain.field points
  /// into `field`, so keep the Scenario alive while solving).
  std::shared_ptr<octomap::OcTree> map;
  std::shared_ptr<planner::SignedDistanceField> field;
  double map_build_seconds = 0.0;
  double field_build_seconds = 0.0;
};

/// directory: where relative paths (the vehicle file) are resolved.
LoadResult parse_scenario(const std::string& yaml_text, const std::string& source,
                          const std::string& directory, Scenario& scenario);
LoadResult load_scenario(const std::string& path, Scenario& scenario);

/// Checks a problem for inputs the planner cannot accept: N, h bounds, and start or
/// goal inside an obstacle or below the floor. Empty string when fine.
std::string check_problem(const planner::ProblemDefinition& problem);

/// R = Rz(yaw) Ry(pitch) Rx(roll).
Matrix3 rotation_from_rpy(const Vector3& rpy);

}  // namespace dmoc::config
