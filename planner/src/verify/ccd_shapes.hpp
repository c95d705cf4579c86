// libccd shapes shared by the exact checks: a convex hull (world frame) inflated by a
// ball, so that distances come from bisection on the radius (libccd has no separation
// distance call).
#pragma once

#include <ccd/ccd.h>

#include <cmath>

#include "dmoc/core/helicopter.hpp"

namespace dmoc::planner::detail {

struct InflatedHull {
  const Vector3* vertices;  // world frame
  int count;
  double radius;  // Minkowski sum with a ball of this radius
};

inline void hull_support(const void* object, const ccd_vec3_t* direction, ccd_vec3_t* out) {
  const auto* hull = static_cast<const InflatedHull*>(object);
  const Vector3 d(direction->v[0], direction->v[1], direction->v[2]);
  int best = 0;
  double best_dot = hull->vertices[0].dot(d);
  for (int i = 1; i < hull->count; ++i) {
    const double dot = hull->vertices[i].dot(d);
    if (dot > best_dot) {
      best_dot = dot;
      best = i;
    }
  }
  const double norm = d.norm();
  const Vector3 s = hull->vertices[best] + (norm > 0.0 ? hull->radius / norm : 0.0) * d;
  ccdVec3Set(out, s.x(), s.y(), s.z());
}

inline void hull_center(const void* object, ccd_vec3_t* out) {
  const auto* hull = static_cast<const InflatedHull*>(object);
  Vector3 c = Vector3::Zero();
  for (int i = 0; i < hull->count; ++i)
    c += hull->vertices[i];
  c /= hull->count;
  ccdVec3Set(out, c.x(), c.y(), c.z());
}

}  // namespace dmoc::planner::detail
