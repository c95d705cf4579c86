// The exact check of a plan against the map (section V's dist(A(R, p), O)): the vehicle's
// convex hull (vehicle.body.hull_vertices) against the occupied voxels of an OcTree near
// it, at the knots and at sub-samples between them reconstructed on the group
// (R_k exp(s log(R_k^T R_{k+1})), p by cubic Hermite). libccd's GJK answers
// intersection; distances come from bisection on an inflation radius of the hull
// (libccd has no separation-distance call) to `tolerance`, and penetration from MPR.
#pragma once

#include <string>

#include "dmoc/planner/problem/problem.hpp"

namespace octomap {
class OcTree;
}

namespace dmoc::planner {

struct ExactCheckOptions {
  int substeps = 4;            ///< samples per segment (plus the final knot)
  double search_radius = 3.0;  ///< clearances above this are reported as this
  double tolerance = 1e-3;     ///< of the bisection on distance (m)
  /// Recovery from inside d_s (as TerrainClearance::shortfall in the optimizer): when the
  /// plan starts at a clearance c < d_s, the bound at its start is c / 2 and rises as
  /// 1 - s^2 to d_s at knot recovery_fraction * N. A plan so accepted never gets within
  /// half its starting clearance of the terrain, and regains d_s.
  bool recover_from_start = false;
  double recovery_fraction = 0.25;

  /// Empty when every field is in range; else the first that is not, with its range.
  std::string validate() const;
};

struct ExactCheckResult {
  bool ok = false;             ///< min_clearance >= safety_distance everywhere (or the ramp)
  double min_clearance = 0.0;  ///< hull to occupied voxels (m); negative: penetration; exact
                               ///< below search_radius
  double min_clearance_time = 0.0;
  double first_violation_time = -1.0;  ///< first sample with clearance < d_s; -1 if none
  int samples = 0;
  int voxel_tests = 0;
  bool outside_map = false;      ///< some sample lies beyond the map's key range: not ok
  double allowance = 0.0;        ///< d_s lowered by this at the start (recover_from_start)
  double start_clearance = 0.0;  ///< at the first sample
};

/// Minimum distance between the hull placed at (R, p) and occupied voxels (capped at
/// search_radius). Safe for any pose: one beyond the tree's key range (about +-16 km at
/// 0.5 m voxels), or not finite, sets *outside_map and is searched only where the tree
/// reaches (not at all when it is that far or not finite).
double hull_clearance(const octomap::OcTree& tree, const BodyGeometry& body, const Matrix3& R,
                      const Vector3& p, const ExactCheckOptions& options,
                      int* voxel_tests = nullptr, bool* outside_map = nullptr);

ExactCheckResult check_plan(const Trajectory& x, const BodyGeometry& body,
                            const octomap::OcTree& tree, double safety_distance,
                            const ExactCheckOptions& options = {});

}  // namespace dmoc::planner
