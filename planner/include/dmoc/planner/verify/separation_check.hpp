// The exact check of a plan against the other vehicles' broadcast plans: this vehicle's
// hull against each neighbour's, at equal times, at the knots and at sub-samples between
// them (the terrain check's sampling), in the downwash-scaled metric of the separation
// rows (S = diag(1, 1, 1/vertical_scale) applied to both hulls), each neighbour's hull
// grown by its allowance (NeighbourAllowance). Between samples, what the two could close
// at their relative speed (|v_rel| dt / 2) is taken off: the check holds for the path
// swept, not only its samples. libccd's GJK answers intersection; distances come from
// bisection on an inflation radius, to `tolerance`.
#pragma once

#include <string>

#include "dmoc/planner/problem/neighbours.hpp"
#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::planner {

struct SeparationCheckOptions {
  int substeps = 4;            ///< samples per segment (plus the final knot)
  double tolerance = 1e-3;     ///< of the bisection on distance (m)
  double search_radius = 5.0;  ///< separations above this are reported as this
  double from = 0.0;           ///< s along the plan: earlier samples are not checked
  std::string validate() const;
};

struct SeparationCheckResult {
  bool ok = true;
  double min_separation = 0.0;  ///< hull to hull, scaled, less the sweep allowance (m)
  double min_separation_time = 0.0;
  int closest_vehicle = -1;            ///< the neighbour at min_separation; -1: none near
  double first_violation_time = -1.0;  ///< first sample below d_v; -1 if none
  int samples = 0;
  int pairs = 0;  ///< hull pairs tested by GJK
};

/// Plan x, its knot 0 at separation.start_time on the neighbours' clock, against every
/// neighbour: ok when every sample keeps d_v (hull to hull; separation.distance, its
/// vertical_scale, now and allowance as the rows have them, but d_v alone: the hulls are
/// explicit here).
SeparationCheckResult check_separation(const Trajectory& x, const BodyGeometry& body,
                                       const Neighbours& neighbours, const Separation& separation,
                                       double d_v, const SeparationCheckOptions& options = {});

/// Two hulls' distance at poses (R_a, p_a) and (R_b, p_b) in the downwash metric (every
/// vertex scaled by S = diag(1, 1, 1 / vertical_scale)), to `tolerance`, reported as `cap`
/// when farther; 0 when they touch. For monitors of flown states.
double hull_separation(const BodyGeometry& a, const Matrix3& R_a, const Vector3& p_a,
                       const BodyGeometry& b, const Matrix3& R_b, const Vector3& p_b,
                       double vertical_scale, double cap = 10.0, double tolerance = 1e-3);

}  // namespace dmoc::planner
