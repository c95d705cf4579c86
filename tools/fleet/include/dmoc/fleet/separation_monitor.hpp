// The independent separation monitor: from every vehicle's flown states (a fleet's log,
// read by dmoc-fleet-report), the least hull-to-hull distance of every pair in the
// downwash metric (the separation rows' S), at each state of either vehicle, the other's
// state interpolated to its time; which pair, and when.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "dmoc/core/helicopter.hpp"

namespace dmoc::fleet {

struct TimedState {
  std::int64_t utime = 0;
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
};

struct PairSeparation {
  int vehicle_a = 0, vehicle_b = 0;
  double min_separation = std::numeric_limits<double>::infinity();  ///< m, scaled
  std::int64_t utime = 0;                                           ///< when
  int samples = 0;  ///< instants compared (both vehicles' states there)
};

struct SeparationReport {
  PairSeparation closest;  ///< the pair that came closest
  std::vector<PairSeparation> pairs;
  int violations = 0;  ///< instants, over all pairs, below d_v
};

struct MonitorOptions {
  double vertical_scale = 2.0;
  double d_v = 1.0;
  double max_gap =
      0.05;           ///< s: the other vehicle's states this far apart, or more, bracket no instant
  double cap = 10.0;  ///< separations above this are reported as this
};

/// flown[i]: vehicle ids[i]'s states in time order. Every vehicle has `body`.
SeparationReport monitor_separation(const std::vector<int>& ids,
                                    const std::vector<std::vector<TimedState>>& flown,
                                    const BodyGeometry& body, const MonitorOptions& options = {});

}  // namespace dmoc::fleet
