// YAML loading of fleets (config/fleets/*.yaml): the shared terrain (a scenario file), the
// simulated vehicle, and each vehicle's id, start and goals. A `circle` block places K
// vehicles on a circle, each flying to its antipode; a `vehicles` list names them one by
// one. Each vehicle's processes are given only their own entry.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dmoc/config/vehicle_config.hpp"
#include "dmoc/core/so3.hpp"

namespace dmoc::config {

inline constexpr int kMaxFleetVehicles = 16;

struct FleetGoal {
  double at = 0.0;  ///< sent this many seconds after the fleet's first goal
  Vector3 p = Vector3::Zero();
  double yaw = 0.0;
};

struct FleetVehicle {
  int id = 1;
  Vector3 start = Vector3::Zero();
  double yaw = 0.0;
  std::vector<FleetGoal> goals;  ///< in the order sent; the last is where it must arrive
};

struct Fleet {
  std::string name;
  std::string scenario;  ///< the terrain and planner settings every vehicle shares (a path)
  std::string sim;       ///< the simulated vehicle (a path)
  std::vector<FleetVehicle> vehicles;
  double tolerance = 0.5;  ///< arrived: this close to the last goal, slower than 0.3 m/s
  double timeout = 60.0;   ///< s after the last goal is sent
};

struct FleetSelection {
  int vehicles = 0;        ///< how many (0: every listed one, or the circle's own count)
  std::uint64_t seed = 0;  ///< circle: the start offsets (0: none)
};

/// Reads `fleet:`; paths in it are relative to the file. Ids are 1..K in order.
LoadResult load_fleet(const std::string& path, const FleetSelection& selection, Fleet& fleet);
LoadResult parse_fleet(const std::string& yaml_text, const std::string& source,
                       const std::string& directory, const FleetSelection& selection, Fleet& fleet);

}  // namespace dmoc::config
