#include "dmoc/planner/verify/exact_check.hpp"

#include <ccd/ccd.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>

#include "ccd_shapes.hpp"
#include "dmoc/core/option_check.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"

namespace dmoc::planner {

using detail::hull_center;
using detail::hull_support;
using detail::InflatedHull;

std::string ExactCheckOptions::validate() const {
  return OptionCheck("ExactCheckOptions")
      .range("substeps", substeps, 1, 1000)
      .above("search_radius", search_radius, 0.0, 1e3)
      .above("tolerance", tolerance, 0.0, 1.0)
      .range("recovery_fraction", recovery_fraction, 0.0, 1.0)
      .message();
}

namespace {

struct Box {
  Vector3 center;
  double half;
};

void box_support(const void* object, const ccd_vec3_t* direction, ccd_vec3_t* out) {
  const auto* box = static_cast<const Box*>(object);
  ccdVec3Set(out, box->center.x() + std::copysign(box->half, direction->v[0]),
             box->center.y() + std::copysign(box->half, direction->v[1]),
             box->center.z() + std::copysign(box->half, direction->v[2]));
}

void box_center(const void* object, ccd_vec3_t* out) {
  const auto* box = static_cast<const Box*>(object);
  ccdVec3Set(out, box->center.x(), box->center.y(), box->center.z());
}

}  // namespace

double hull_clearance(const octomap::OcTree& tree, const BodyGeometry& body, const Matrix3& R,
                      const Vector3& p, const ExactCheckOptions& options, int* voxel_tests,
                      bool* outside_map) {
  Vector3 world[kMaxHullVertices];
  double bound = 0.0;
  for (int i = 0; i < body.hull_vertex_count; ++i) {
    world[i] = p + R * body.hull_vertices[i];
    bound = std::max(bound, (world[i] - p).norm());
  }
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = hull_support;
  ccd.support2 = box_support;
  ccd.center1 = hull_center;
  ccd.center2 = box_center;
  ccd.max_iterations = 200;
  ccd.mpr_tolerance = 1e-9;
  ccd.epa_tolerance = 1e-9;
  InflatedHull hull{world, body.hull_vertex_count, 0.0};

  double best = options.search_radius;
  const double reach = bound + options.search_radius;
  // The tree's keys cover +-32768 voxels around its origin; a box beyond them would wrap
  // its keys. Clamp the search box to that range; a pose outside it is outside the map.
  const double limit = (32768.0 - 2.0) * tree.getResolution();
  if (!(p.cwiseAbs().maxCoeff() <= limit - reach) || !R.allFinite()) {
    if (outside_map) *outside_map = true;
    if (!(p.cwiseAbs().maxCoeff() < limit + reach) || !R.allFinite()) return best;
  }
  auto clamp = [limit](double v) { return std::clamp(v, -limit, limit); };
  const octomap::point3d low(clamp(p.x() - reach), clamp(p.y() - reach), clamp(p.z() - reach));
  const octomap::point3d high(clamp(p.x() + reach), clamp(p.y() + reach), clamp(p.z() + reach));
  for (auto it = tree.begin_leafs_bbx(low, high), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    Box box{Vector3(c.x(), c.y(), c.z()), 0.5 * it.getSize()};
    // Lower bound: the hull lies inside the ball of radius `bound` around p.
    const Vector3 outside =
        ((p - box.center).cwiseAbs() - Vector3::Constant(box.half)).cwiseMax(0.0);
    if (outside.norm() - bound >= best) continue;
    if (voxel_tests) ++*voxel_tests;
    hull.radius = 0.0;
    if (ccdGJKIntersect(&hull, &box, &ccd)) {
      ccd_real_t depth;
      ccd_vec3_t direction, position;
      const double penetration =
          ccdMPRPenetration(&hull, &box, &ccd, &depth, &direction, &position) == 0 ? depth : 0.0;
      best = std::min(best, -penetration);
      continue;
    }
    // Bisection on the inflation radius in [0, best).
    hull.radius = best;
    if (!ccdGJKIntersect(&hull, &box, &ccd)) continue;  // at least `best` away
    double low_r = 0.0, high_r = best;
    while (high_r - low_r > options.tolerance) {
      hull.radius = 0.5 * (low_r + high_r);
      if (ccdGJKIntersect(&hull, &box, &ccd))
        high_r = hull.radius;
      else
        low_r = hull.radius;
    }
    best = std::min(best, 0.5 * (low_r + high_r));
  }
  return best;
}

ExactCheckResult check_plan(const Trajectory& x, const BodyGeometry& body,
                            const octomap::OcTree& tree, double safety_distance,
                            const ExactCheckOptions& options) {
  ExactCheckResult result;
  result.min_clearance = options.search_radius;
  if (body.hull_vertex_count == 0 || x.N < 1) return result;
  const int substeps = std::max(1, options.substeps);
  const int samples = x.N * substeps + 1;
  // Only clearances below max(d_s, the minimum so far) can change the result, so each
  // pose searches no farther than that (the voxels near the hull, not within 3 m).
  ExactCheckOptions pose_options = options;
  const double ramp = std::max(1.0, options.recovery_fraction * x.N) * substeps;  // samples
  for (int s = 0; s < samples; ++s) {
    const double t = x.h * s / substeps;
    const Knot pose = sample(x, t);
    pose_options.search_radius =
        std::min(options.search_radius, std::max(safety_distance, result.min_clearance));
    const double clearance = hull_clearance(tree, body, pose.R, pose.p, pose_options,
                                            &result.voxel_tests, &result.outside_map);
    if (s == 0) result.start_clearance = clearance;
    if (s == 0 && options.recover_from_start && clearance > 0.0 && clearance < safety_distance)
      result.allowance = safety_distance - 0.5 * clearance;
    if (clearance < result.min_clearance) {
      result.min_clearance = clearance;
      result.min_clearance_time = t;
    }
    const double progress = std::min(1.0, s / ramp);
    const double bound = safety_distance - result.allowance * (1.0 - progress * progress);
    if (clearance < bound && result.first_violation_time < 0.0) {
      result.first_violation_time = t;
    }
  }
  result.samples = samples;
  result.ok = result.first_violation_time < 0.0 && !result.outside_map;
  return result;
}

}  // namespace dmoc::planner
