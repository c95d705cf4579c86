// The simple helicopter of section III-A: parameters, the torque basis F_Omega(alpha)
// and the body force basis F_V(alpha), and their derivatives.
#pragma once

#include <array>

#include "dmoc/core/so3.hpp"
#include "dmoc/core/status.hpp"

namespace dmoc {

/// A sphere in the body frame (metres), for clearance approximations.
struct BodySphere {
  Vector3 center = Vector3::Zero();
  double radius = 0.0;
};

/// Control and blade-angle bounds: u = (u_c, u_psi), alpha = (alpha_p, alpha_r).
struct ControlBounds {
  double u_c_min = 0.0;      ///< Collective lower bound (N).
  double u_c_max = 39.2;     ///< Collective upper bound (N), 4 m g by default.
  double u_psi_max = 2.0;    ///< |u_psi| bound (N).
  double alpha_p_max = 0.5;  ///< |alpha_p| bound (rad).
  double alpha_r_max = 0.5;  ///< |alpha_r| bound (rad).
};

inline constexpr int kMaxBodySpheres = 8;
inline constexpr int kMaxHullVertices = 32;

/// Body geometry used later for clearance: a few spheres and a convex hull, body frame.
struct BodyGeometry {
  std::array<BodySphere, kMaxBodySpheres> spheres{};
  int sphere_count = 0;
  std::array<Vector3, kMaxHullVertices> hull_vertices{};
  int hull_vertex_count = 0;
};

/// The radius of the hull's bounding sphere about the body origin (m).
double hull_radius(const BodyGeometry& body);

/// Vehicle parameters; defaults are the scenario vehicle (config/vehicle/helicopter.yaml).
struct HelicopterParameters {
  double m = 1.0;                                            ///< Mass (kg).
  Matrix3 inertia = Vector3(0.05, 0.07, 0.05).asDiagonal();  ///< Body inertia I (kg m^2).
  double d_t = 0.2;                                          ///< Main rotor to centre of mass (m).
  double d_r = 0.4;                                          ///< Rear rotor to centre of mass (m).
  double g = 9.8;  ///< Gravity (m/s^2); f_g = (0, 0, -g m).
  /// A constant world-frame force besides gravity (N), e.g. an estimated disturbance
  /// (wind, mass error) that a receding-horizon planner feeds back. Default none.
  Vector3 external_force = Vector3::Zero();
  ControlBounds bounds{};
  BodyGeometry body{};
};

/// ok, or invalid_parameters when m <= 0, the inertia is not symmetric positive definite,
/// a length or bound is negative or non-finite, or the geometry counts are out of range.
Status validate(const HelicopterParameters& parameters);

/// F_Omega(alpha) = [d_t sin a_r, 0; d_t sin a_p cos a_r, 0; 0, d_r] (section III-A).
Matrix32 F_Omega(const HelicopterParameters& parameters, const Vector2& alpha);

/// F_V(alpha) = [sin a_p cos a_r, 0; -sin a_r, -1; cos a_p cos a_r, 0] (section III-A).
Matrix32 F_V(const Vector2& alpha);

/// Torque F_Omega(alpha) u and body force F_V(alpha) u at one knot, with derivatives.
struct KnotForces {
  Vector3 torque;           ///< F_Omega(alpha) u
  Vector3 force;            ///< F_V(alpha) u (body frame)
  Matrix32 torque_d_u;      ///< = F_Omega(alpha)
  Matrix32 torque_d_alpha;  ///< columns: d/d alpha_p, d/d alpha_r
  Matrix32 force_d_u;       ///< = F_V(alpha)
  Matrix32 force_d_alpha;
};

/// Fills forces at (u, alpha); derivatives only when with_derivatives.
void evaluate_knot_forces(const HelicopterParameters& parameters, const Vector2& u,
                          const Vector2& alpha, bool with_derivatives, KnotForces& forces);

/// Gravity f_g = (0, 0, -g m).
inline Vector3 gravity_force(const HelicopterParameters& parameters) {
  return Vector3(0.0, 0.0, -parameters.g * parameters.m);
}

/// The constant world force of (17): f_g plus external_force.
inline Vector3 constant_force(const HelicopterParameters& parameters) {
  return gravity_force(parameters) + parameters.external_force;
}

}  // namespace dmoc
