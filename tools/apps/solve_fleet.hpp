// dmoc-solve --fleet (solve_fleet.cpp).
#pragma once

#include <cstdint>
#include <string>

namespace dmoc {

struct FleetSolveOptions {
  std::string path;  ///< the fleet YAML
  int vehicles = 0;  ///< as in the fleet tool (0: the file's)
  std::uint64_t seed = 0;
  int N = 0;                ///< 0: FleetReferenceOptions' default
  double separation = 1.0;  ///< d_v (m)
  int max_iterations = 3000;
  std::string json;
};

/// Exit code: 0 converged, 1 not, 2 bad input.
int solve_fleet(const FleetSolveOptions& options);

}  // namespace dmoc
