#include "dmoc/core/helicopter.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace dmoc {

namespace {
bool finite_nonnegative(double value) {
  return std::isfinite(value) && value >= 0.0;
}
}  // namespace

double hull_radius(const BodyGeometry& body) {
  double radius = 0.0;
  for (int i = 0; i < body.hull_vertex_count; ++i)
    radius = std::max(radius, body.hull_vertices[i].norm());
  return radius;
}

Status validate(const HelicopterParameters& parameters) {
  const HelicopterParameters& q = parameters;
  if (!(std::isfinite(q.m) && q.m > 0.0)) return Status::invalid_parameters;
  if (!q.inertia.allFinite() || !q.external_force.allFinite()) return Status::invalid_parameters;
  if ((q.inertia - q.inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * q.inertia.norm()) {
    return Status::invalid_parameters;
  }
  Eigen::SelfAdjointEigenSolver<Matrix3> eigen(q.inertia, Eigen::EigenvaluesOnly);
  if (!(eigen.eigenvalues().minCoeff() > 0.0)) return Status::invalid_parameters;
  if (!finite_nonnegative(q.d_t) || !finite_nonnegative(q.d_r) || !finite_nonnegative(q.g)) {
    return Status::invalid_parameters;
  }
  const ControlBounds& b = q.bounds;
  if (!std::isfinite(b.u_c_min) || !std::isfinite(b.u_c_max) || b.u_c_min > b.u_c_max ||
      !finite_nonnegative(b.u_psi_max) || !finite_nonnegative(b.alpha_p_max) ||
      !finite_nonnegative(b.alpha_r_max)) {
    return Status::invalid_parameters;
  }
  if (q.body.sphere_count < 0 || q.body.sphere_count > kMaxBodySpheres ||
      q.body.hull_vertex_count < 0 || q.body.hull_vertex_count > kMaxHullVertices) {
    return Status::invalid_parameters;
  }
  for (int i = 0; i < q.body.sphere_count; ++i) {
    const BodySphere& sphere = q.body.spheres[static_cast<std::size_t>(i)];
    if (!sphere.center.allFinite() || !finite_nonnegative(sphere.radius)) {
      return Status::invalid_parameters;
    }
  }
  for (int i = 0; i < q.body.hull_vertex_count; ++i) {
    if (!q.body.hull_vertices[static_cast<std::size_t>(i)].allFinite()) {
      return Status::invalid_parameters;
    }
  }
  return Status::ok;
}

Matrix32 F_Omega(const HelicopterParameters& parameters, const Vector2& alpha) {
  const double sin_p = std::sin(alpha[0]), sin_r = std::sin(alpha[1]);
  const double cos_r = std::cos(alpha[1]);
  Matrix32 F;
  F << parameters.d_t * sin_r, 0.0, parameters.d_t * sin_p * cos_r, 0.0, 0.0, parameters.d_r;
  return F;
}

Matrix32 F_V(const Vector2& alpha) {
  const double sin_p = std::sin(alpha[0]), cos_p = std::cos(alpha[0]);
  const double sin_r = std::sin(alpha[1]), cos_r = std::cos(alpha[1]);
  Matrix32 F;
  F << sin_p * cos_r, 0.0, -sin_r, -1.0, cos_p * cos_r, 0.0;
  return F;
}

void evaluate_knot_forces(const HelicopterParameters& parameters, const Vector2& u,
                          const Vector2& alpha, bool with_derivatives, KnotForces& forces) {
  const double sin_p = std::sin(alpha[0]), cos_p = std::cos(alpha[0]);
  const double sin_r = std::sin(alpha[1]), cos_r = std::cos(alpha[1]);
  const double d_t = parameters.d_t, d_r = parameters.d_r;
  const double u_c = u[0], u_psi = u[1];

  forces.torque = Vector3(d_t * sin_r * u_c, d_t * sin_p * cos_r * u_c, d_r * u_psi);
  forces.force = Vector3(sin_p * cos_r * u_c, -sin_r * u_c - u_psi, cos_p * cos_r * u_c);
  if (!with_derivatives) return;

  forces.torque_d_u << d_t * sin_r, 0.0, d_t * sin_p * cos_r, 0.0, 0.0, d_r;
  forces.torque_d_alpha << 0.0, d_t * cos_r * u_c, d_t * cos_p * cos_r * u_c,
      -d_t * sin_p * sin_r * u_c, 0.0, 0.0;
  forces.force_d_u << sin_p * cos_r, 0.0, -sin_r, -1.0, cos_p * cos_r, 0.0;
  forces.force_d_alpha << cos_p * cos_r * u_c, -sin_p * sin_r * u_c, 0.0, -cos_r * u_c,
      -sin_p * cos_r * u_c, -cos_p * sin_r * u_c;
}

}  // namespace dmoc
