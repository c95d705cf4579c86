#include "dmoc/planner/verify/separation_check.hpp"

#include <algorithm>
#include <cmath>

#include "ccd_shapes.hpp"
#include "dmoc/core/option_check.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"

namespace dmoc::planner {

using detail::hull_center;
using detail::hull_support;
using detail::InflatedHull;

std::string SeparationCheckOptions::validate() const {
  return OptionCheck("SeparationCheckOptions")
      .range("substeps", substeps, 1, 1000)
      .above("tolerance", tolerance, 0.0, 1.0)
      .above("search_radius", search_radius, 0.0, 1e3)
      .range("from", from, -1e9, 1e9)
      .message();
}

namespace {

// A hull placed at (R, p), its world vertices scaled by s (the downwash metric).
int place(const Vector3* body, int count, const Matrix3& R, const Vector3& p, const Vector3& s,
          Vector3* world) {
  for (int i = 0; i < count; ++i)
    world[i] = s.cwiseProduct(p + R * body[i]);
  return count;
}

// Distance from hull a to hull b inflated by `grown`, to `tolerance`, capped at `cap`; 0
// when they touch.
double hull_distance(InflatedHull& a, InflatedHull& b, double grown, double cap, double tolerance,
                     ccd_t& ccd, int& pairs) {
  ++pairs;
  b.radius = grown;
  a.radius = 0.0;
  if (ccdGJKIntersect(&a, &b, &ccd)) return 0.0;
  a.radius = cap;
  if (!ccdGJKIntersect(&a, &b, &ccd)) return cap;
  double low = 0.0, high = cap;
  while (high - low > tolerance) {
    a.radius = 0.5 * (low + high);
    if (ccdGJKIntersect(&a, &b, &ccd))
      high = a.radius;
    else
      low = a.radius;
  }
  return 0.5 * (low + high);
}

}  // namespace

SeparationCheckResult check_separation(const Trajectory& x, const BodyGeometry& body,
                                       const Neighbours& neighbours, const Separation& separation,
                                       double d_v, const SeparationCheckOptions& options) {
  SeparationCheckResult result;
  result.min_separation = options.search_radius;
  if (x.N < 1 || body.hull_vertex_count == 0) return result;
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = ccd.support2 = hull_support;
  ccd.center1 = ccd.center2 = hull_center;
  ccd.max_iterations = 200;
  const Vector3 s(1.0, 1.0, 1.0 / separation.vertical_scale);
  const int substeps = std::max(1, options.substeps);
  const int samples = x.N * substeps + 1;
  const double dt = x.h / substeps;
  const double own_radius = hull_radius(body);
  Vector3 own[kMaxHullVertices], other[kMaxHullVertices];
  for (int n = 0; n < samples; ++n) {
    const double along = n * dt;
    if (along + dt < options.from) continue;
    const double t = separation.start_time + along;
    const Knot pose = sample(x, along);
    // The velocity over the samples either side (one-sided at the ends).
    const double before = std::max(along - dt, 0.0), after = std::min(along + dt, x.duration());
    const Vector3 own_velocity = (sample(x, after).p - sample(x, before).p) / (after - before);
    InflatedHull a{
        own, place(body.hull_vertices.data(), body.hull_vertex_count, pose.R, pose.p, s, own), 0.0};
    for (int i = 0; i < neighbours.size(); ++i) {
      const NeighbourPlan& q = neighbours[i];
      if (q.hull_count == 0 || (i < kMaxNeighbours && separation.ignored[i])) continue;
      const double grown = q.allowance(t, separation.now, separation.allowance);
      const Vector3 q_p = q.position(t);
      // The sweep between samples: half a sample's closing at the relative speed (scaled).
      const double sweep = 0.5 * dt * s.cwiseProduct(own_velocity - q.velocity(t)).norm();
      // Far apart (bounding spheres, scaled lengths shrink): no GJK.
      const double bound =
          (s.cwiseProduct(pose.p - q_p)).norm() - own_radius - q.radius() - grown - sweep;
      if (bound >= result.min_separation && bound >= d_v) continue;
      InflatedHull b{other, place(q.hull.data(), q.hull_count, q.attitude(t), q_p, s, other), 0.0};
      // Only distances below max(d_v, the smallest so far) change the result: the
      // bisection searches no farther (most samples cost two GJK calls).
      const double cap =
          std::min(options.search_radius, std::max(d_v, result.min_separation)) + sweep;
      const double distance =
          hull_distance(a, b, grown, cap, options.tolerance, ccd, result.pairs) - sweep;
      if (distance < result.min_separation) {
        result.min_separation = distance;
        result.min_separation_time = along;
        result.closest_vehicle = q.vehicle_id;
      }
      if (distance < d_v && result.first_violation_time < 0.0) result.first_violation_time = along;
    }
  }
  result.samples = samples;
  result.ok = result.first_violation_time < 0.0;
  return result;
}

double hull_separation(const BodyGeometry& a, const Matrix3& R_a, const Vector3& p_a,
                       const BodyGeometry& b, const Matrix3& R_b, const Vector3& p_b,
                       double vertical_scale, double cap, double tolerance) {
  if (a.hull_vertex_count == 0 || b.hull_vertex_count == 0) return cap;
  const Vector3 s(1.0, 1.0, 1.0 / vertical_scale);
  if (s.cwiseProduct(p_a - p_b).norm() - hull_radius(a) - hull_radius(b) >= cap) return cap;
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = ccd.support2 = hull_support;
  ccd.center1 = ccd.center2 = hull_center;
  ccd.max_iterations = 200;
  Vector3 world_a[kMaxHullVertices], world_b[kMaxHullVertices];
  InflatedHull hull_a{
      world_a, place(a.hull_vertices.data(), a.hull_vertex_count, R_a, p_a, s, world_a), 0.0};
  InflatedHull hull_b{
      world_b, place(b.hull_vertices.data(), b.hull_vertex_count, R_b, p_b, s, world_b), 0.0};
  int pairs = 0;
  return hull_distance(hull_a, hull_b, 0.0, cap, tolerance, ccd, pairs);
}

}  // namespace dmoc::planner
