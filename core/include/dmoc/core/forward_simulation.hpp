// Forward simulation with the discrete equations: solve (16) for Omega_k by Newton's
// method, then (10) for R_{k+1} and (17) for p_{k+1}.
#pragma once

#include <span>

#include "dmoc/core/discrete_dynamics.hpp"

namespace dmoc {

struct NewtonOptions {
  /// Converged when |residual of (16)|_inf <= tolerance * max(1, |right-hand side|_inf).
  double tolerance = 1e-13;
  /// Iteration cap; reaching it without convergence gives newton_not_converged.
  int max_iterations = 20;
  /// After convergence take one more Newton step, kept if it lowers the residual. With
  /// quadratic convergence this reaches round-off, so the discrete momentum does not
  /// drift by the tolerance every step over long runs.
  bool polish = true;
};

struct StepResult {
  Vector3 Omega = Vector3::Zero();       ///< Omega_k, average over segment k
  Matrix3 R_next = Matrix3::Identity();  ///< R_{k+1} = R_k tau(h Omega_k)
  Vector3 p_next = Vector3::Zero();      ///< p_{k+1} from (17)
  int newton_iterations = 0;
  double newton_residual = 0.0;  ///< final |residual of (16)|_inf
};

/// One step k -> k+1 (k >= 1). Knots previous = k-1 and current = k give R, p, u, alpha;
/// (u_next, alpha_next) are the controls at k+1. Omega_previous = Omega_{k-1} is also the
/// Newton starting point. On error the result is left unspecified.
template <class Map>
Status forward_step(const HelicopterParameters& parameters, const Knot& previous,
                    const Knot& current, const Vector2& u_next, const Vector2& alpha_next,
                    const Vector3& Omega_previous, double h, const NewtonOptions& options,
                    StepResult& result);

/// The first step from instantaneous velocities at t_0 (section IV's remark on boundary
/// velocities): the discrete Legendre transform with the half impulses f_0^- of (12),
///   dtau^-1(h Omega_0)^T I Omega_0 = I Omega(0) + h/4 (T_0 + T_1),
///   p_1 = p_0 + h v(0) + h^2/(4 m) (R_0 V_0 + R_1 V_1) + h^2/(2 m) f,  f = f_g + external,
/// solved for Omega_0 by Newton's method, with R_1 = R_0 tau(h Omega_0). first = knot 0
/// (R, p, u, alpha); (u_next, alpha_next) are the controls at knot 1.
template <class Map>
Status initial_step(const HelicopterParameters& parameters, const Knot& first,
                    const Vector2& u_next, const Vector2& alpha_next, const Vector3& Omega_0,
                    const Vector3& v_0, double h, const NewtonOptions& options, StepResult& result);

/// The continuous velocities at both ends of segment k that the discrete trajectory
/// carries: the discrete Legendre transform with the half impulses of (12) (section IV's
/// remark), the inverse of initial_step. With T, V the knot torques and body forces and
/// f = f_g + external,
///   at t_k:     I Omega = dtau^-1( h Omega_k)^T I Omega_k - h/4 (T_k + T_{k+1}),
///               m v     = m (p_{k+1} - p_k)/h - h/4 (R_k V_k + R_{k+1} V_{k+1}) - h/2 f,
///   at t_{k+1}: I Omega = dtau^-1(-h Omega_k)^T I Omega_k + h/4 (T_k + T_{k+1}),
///               m v     = m (p_{k+1} - p_k)/h + h/4 (R_k V_k + R_{k+1} V_{k+1}) + h/2 f.
/// (16) and (17) say that where two segments meet, the two values agree.
struct SegmentVelocities {
  Vector3 Omega_start = Vector3::Zero(), v_start = Vector3::Zero();  ///< body rate, world v at t_k
  Vector3 Omega_end = Vector3::Zero(), v_end = Vector3::Zero();      ///< at t_{k+1}
};
template <class Map>
SegmentVelocities segment_velocities(const HelicopterParameters& parameters, const Knot& start,
                                     const Knot& end, const Vector3& Omega, double h);

struct SimulationReport {
  int steps = 0;  ///< steps completed before an error, if any
  int max_newton_iterations = 0;
  double max_newton_residual = 0.0;
};

/// Simulates in place. Inputs: knots[k].u, knots[k].alpha for k = 0..N, knots[0].R,
/// knots[0].p, knots[1].p, Omega[0], and h. Outputs: knots[1..N].R, knots[2..N].p,
/// Omega[1..N-1]. N = knots.size() - 1 >= 1 and Omega.size() >= N.
template <class Map>
Status simulate(const HelicopterParameters& parameters, std::span<Knot> knots,
                std::span<Vector3> Omega, double h, const NewtonOptions& options = {},
                SimulationReport* report = nullptr);

/// Sets p_1 = p_0 + h v from an initial average velocity v over segment 0, for simulate().
inline void set_initial_average_velocity(std::span<Knot> knots, const Vector3& v, double h) {
  if (knots.size() >= 2) knots[1].p = knots[0].p + h * v;
}

}  // namespace dmoc
