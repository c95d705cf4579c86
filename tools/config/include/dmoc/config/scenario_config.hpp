// YAML loading of scenarios (config/scenarios/*.yaml) into planner problem definitions.
// Errors name the file, the line and the key; geometric nonsense (a goal inside an
// obstacle, N out of range) is rejected here with the reason.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dmoc/config/vehicle_config.hpp"
#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/planner/problem/problem.hpp"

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
  /// The map stores the terrain's surface shell only (terrain.shell_depth > 0, the default
  /// for height grids): its distance field fills the ground below the surface, and so do
  /// the fields of maps that replace it.
  bool map_is_shell = false;
  double map_build_seconds = 0.0;
  double field_build_seconds = 0.0;
  /// With terrain.field_corridor.route_resolution: the guide's route in a coarse field, of
  /// the line's corridor or (corridor_widened: none there) of the map's box, which the
  /// corridor was then widened to hold; status not_run otherwise. Its time.
  planner::GuideResult corridor_route;
  bool corridor_widened = false;
  double corridor_route_seconds = 0.0;
  bool map_from_cache = false;  ///< the map was read from LoadOptions::map_cache
  /// The global guide (`guide:`): used by the tools when the scenario gives no waypoints
  /// (`guide: {enabled: false}` keeps the straight line).
  planner::GuideOptions guide;
  bool use_guide = true;
  /// What loaded but may not be what was meant, e.g. a z range that cuts the terrain
  /// (given when the map is built, not when it is read from the cache). Tools print them.
  std::vector<std::string> warnings;
};

struct LoadOptions {
  /// A directory for built terrain maps: a `canyon` or `asc` terrain is built once and
  /// read back afterwards (the full OcTree, so nothing is lost), keyed by a hash of the
  /// terrain block and the DEM file's bytes. Empty: always built. A daemon restarted
  /// mid-flight plans again sooner with it (the canyon: ~0.9 s to build, ~0.1 s to read).
  std::string map_cache;
};

/// Where a user's built maps are cached by default: $XDG_CACHE_HOME/dmoc/maps, else
/// $HOME/.cache/dmoc/maps; empty when neither variable is set (no cache).
std::string default_map_cache();

/// directory: where relative paths (the vehicle file) are resolved.
LoadResult parse_scenario(const std::string& yaml_text, const std::string& source,
                          const std::string& directory, Scenario& scenario,
                          const LoadOptions& options = {});
LoadResult load_scenario(const std::string& path, Scenario& scenario,
                         const LoadOptions& options = {});

/// Only the scenario's start (position, attitude, velocities), without loading the rest
/// (no vehicle file, no terrain): where a simulator puts the vehicle for that scenario.
LoadResult load_scenario_start(const std::string& path, ContinuousState& start);

/// Checks a problem for inputs the planner cannot accept: N, h bounds, and start or
/// goal inside an obstacle or below the floor. Empty string when fine.
std::string check_problem(const planner::ProblemDefinition& problem);

/// R = Rz(yaw) Ry(pitch) Rx(roll).
Matrix3 rotation_from_rpy(const Vector3& rpy);

}  // namespace dmoc::config
