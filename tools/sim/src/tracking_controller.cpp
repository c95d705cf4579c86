#include "dmoc/sim/tracking_controller.hpp"

#include <algorithm>
#include <cmath>

namespace dmoc::sim {
namespace {

// The main rotor's axis in the body frame: the first column of F_V(alpha).
Vector3 rotor_axis(const Vector2& alpha) {
  return F_V(alpha).col(0);
}

// The rotation of least angle taking the unit vector a to the unit vector b, its angle
// limited to max_angle.
Matrix3 rotation_between(const Vector3& a, const Vector3& b, double max_angle) {
  const Vector3 axis = a.cross(b);
  const double s = axis.norm();
  const double angle = std::min(std::atan2(s, a.dot(b)), max_angle);
  if (s < 1e-12) return Matrix3::Identity();  // aligned (or opposite: not corrected)
  return so3::exp(angle / s * axis);
}

Matrix3 yaw_rotation(double yaw) {
  return so3::exp(Vector3(0.0, 0.0, yaw));
}

// Knot velocity from the plan's forces: p_{k+1} = p_k + h v_k + h^2/2 a_k (second order).
Vector3 knot_velocity(const HelicopterParameters& nominal, const plan_t& plan, int k) {
  const int last = plan.n - 1;
  const int a = std::min(k, last - 1);  // the segment [a, a+1] used
  const plan_knot_t& from = plan.knots[a];
  const plan_knot_t& to = plan.knots[a + 1];
  const double h = to.t - from.t;
  const Vector3 chord =
      (Vector3(to.p[0], to.p[1], to.p[2]) - Vector3(from.p[0], from.p[1], from.p[2])) / h;
  const plan_knot_t& at = plan.knots[k];
  const Vector3 external(plan.external_force[0], plan.external_force[1], plan.external_force[2]);
  const Vector3 force = messages::rotation(at.q) *
                            (F_V(Vector2(at.alpha_p, at.alpha_r)) * Vector2(at.u_c, at.u_psi)) +
                        gravity_force(nominal) + external;
  const Vector3 acceleration = force / nominal.m;
  const double sign = k == a ? -1.0 : 1.0;  // from the segment's start, or from its end
  return chord + sign * 0.5 * h * acceleration;
}

}  // namespace

TrackingReference plan_reference(const HelicopterParameters& nominal, const plan_t& plan,
                                 double t) {
  TrackingReference r;
  const int n = plan.n;
  auto position = [&](int k) {
    return Vector3(plan.knots[k].p[0], plan.knots[k].p[1], plan.knots[k].p[2]);
  };
  auto controls = [&](int k, Vector2& u, Vector2& alpha) {
    u = Vector2(plan.knots[k].u_c, plan.knots[k].u_psi);
    alpha = Vector2(plan.knots[k].alpha_p, plan.knots[k].alpha_r);
  };
  if (t >= plan.knots[n - 1].t) {  // past the end: the last knot, at rest
    r.R = messages::rotation(plan.knots[n - 1].q);
    r.p = position(n - 1);
    controls(n - 1, r.u, r.alpha);
    return r;
  }
  int k = 0;
  while (k + 2 < n && plan.knots[k + 1].t <= t)
    ++k;
  const plan_knot_t& a = plan.knots[k];
  const plan_knot_t& b = plan.knots[k + 1];
  const double h = b.t - a.t;
  const double s = std::clamp((t - a.t) / h, 0.0, 1.0);
  const Matrix3 R_a = messages::rotation(a.q);
  Vector3 rotation;
  r.R = so3::interpolate(R_a, messages::rotation(b.q), s, &rotation);
  r.Omega = rotation / h;
  // Cubic Hermite in position: the basis and its derivative at s.
  const Vector3 p_a = position(k), p_b = position(k + 1);
  const Vector3 v_a = knot_velocity(nominal, plan, k), v_b = knot_velocity(nominal, plan, k + 1);
  const double s2 = s * s, s3 = s2 * s;
  r.p = (2 * s3 - 3 * s2 + 1) * p_a + (s3 - 2 * s2 + s) * h * v_a + (-2 * s3 + 3 * s2) * p_b +
        (s3 - s2) * h * v_b;
  r.v = (6 * s2 - 6 * s) / h * p_a + (3 * s2 - 4 * s + 1) * v_a + (-6 * s2 + 6 * s) / h * p_b +
        (3 * s2 - 2 * s) * v_b;
  Vector2 u_a, u_b, alpha_a, alpha_b;
  controls(k, u_a, alpha_a);
  controls(k + 1, u_b, alpha_b);
  r.u = (1 - s) * u_a + s * u_b;
  r.alpha = (1 - s) * alpha_a + s * alpha_b;
  return r;
}

TrackingReference hold_reference(const HelicopterParameters& nominal, const Vector3& p, double yaw,
                                 const Vector3& disturbance) {
  TrackingReference r;
  r.p = p;
  const Vector3 thrust = -(gravity_force(nominal) + disturbance);
  const double magnitude = thrust.norm();
  r.R = yaw_rotation(yaw);
  if (magnitude > 1e-9)
    r.R = rotation_between(Vector3::UnitZ(), thrust / magnitude, M_PI / 4) * r.R;
  r.u = Vector2(std::clamp(magnitude, nominal.bounds.u_c_min, nominal.bounds.u_c_max), 0.0);
  return r;
}

bool controls_for_torque(const HelicopterParameters& nominal, double u_c, const Vector3& tau,
                         Vector2& alpha, double& u_psi) {
  const ControlBounds& b = nominal.bounds;
  u_psi = std::clamp(tau.z() / nominal.d_r, -b.u_psi_max, b.u_psi_max);
  const double lever = nominal.d_t * u_c;  // torque per unit sine of a blade angle
  if (!(lever > 1e-6)) {
    alpha.setZero();
    return false;
  }
  // tau_x = d_t u_c sin a_r, tau_y = d_t u_c sin a_p cos a_r (F_Omega, section III-A).
  const double sin_r =
      std::clamp(tau.x() / lever, -std::sin(b.alpha_r_max), std::sin(b.alpha_r_max));
  const double a_r = std::asin(sin_r);
  const double sin_p = std::clamp(tau.y() / (lever * std::cos(a_r)), -std::sin(b.alpha_p_max),
                                  std::sin(b.alpha_p_max));
  alpha = Vector2(std::asin(sin_p), a_r);
  return true;
}

TrackingController::TrackingController(const HelicopterParameters& nominal,
                                       const TrackingGains& gains)
    : nominal_(nominal), gains_(gains) {}

ControlInput TrackingController::update(const TrackingReference& reference,
                                        const ContinuousState& state, double dt) {
  const double m = nominal_.m;
  const Vector3 e_p = state.p - reference.p;
  // Conditional integration: no wind-up while far off (braking, a new plan far away).
  if (e_p.norm() < 1.0) {
    integral_ += dt * m * gains_.position_integral * e_p;
    const double limit = gains_.integral_limit * m * nominal_.g;
    if (integral_.norm() > limit) integral_ *= limit / integral_.norm();
  }
  // Each loop's output limited apart in the horizontal and the vertical, so that altitude
  // is held while a far-off point or a large speed error saturates the horizontal.
  auto limited = [](const Vector3& v, double bound) -> Vector3 {
    const double horizontal = v.head<2>().norm();
    const double scale = horizontal > bound ? bound / horizontal : 1.0;
    return Vector3(scale * v.x(), scale * v.y(), std::clamp(v.z(), -bound, bound));
  };
  const Vector3 velocity_setpoint =
      reference.v - limited(gains_.position * e_p, gains_.max_speed_correction);
  const Vector3 acceleration =
      -limited(gains_.velocity * (state.v - velocity_setpoint), gains_.max_acceleration);
  // The main rotor's force in the reference, corrected by the position loop (the tail
  // rotor's side force is left as the reference has it).
  const Vector3 main_reference = reference.R * (rotor_axis(reference.alpha) * reference.u.x());
  const Vector3 main = main_reference + m * acceleration - integral_;
  // Commanded attitude: the reference's, tilted so that the rotor axis points along the
  // wanted main-rotor force (Lee et al.: b3 along the desired force).
  const Vector3 axis_reference = reference.R * rotor_axis(reference.alpha);
  Matrix3 R_command = reference.R;
  if (main.norm() > 1e-9) {
    R_command = rotation_between(axis_reference, main.normalized(), gains_.max_tilt_correction) *
                reference.R;
  }
  // Upset: far off the commanded tilt, the tilt comes first (the heading is kept as it
  // is), and the error is the geodesic angle, so that no yaw half a turn away can cancel
  // it (the vee of the skew part vanishes at pi). Entered and left with hysteresis.
  const Vector3 axis_now = state.R * rotor_axis(reference.alpha);
  const Vector3 axis_wanted = R_command * rotor_axis(reference.alpha);
  const double tilt_error =
      std::atan2(axis_now.cross(axis_wanted).norm(), axis_now.dot(axis_wanted));
  if (tilt_error > gains_.upset_enter) upset_ = true;
  if (tilt_error < gains_.upset_leave) upset_ = false;
  ControlInput c;
  // The collective: the wanted force along the rotor axis, but, far off the commanded
  // attitude, not below a floor: roll and pitch torque is the rotor's thrust times its
  // blade angles (F_Omega), so a cut collective would leave no way back.
  const double along_axis = main.dot(state.R * rotor_axis(reference.alpha));
  const double floor = std::min(main.norm(), gains_.upset_thrust * m * nominal_.g);
  const double u_c =
      std::clamp(std::max(along_axis, floor), nominal_.bounds.u_c_min, nominal_.bounds.u_c_max);
  Vector3 tau;
  if (upset_) {
    // Right the vehicle: turn the rotor axis onto the wanted one, at rest.
    const Matrix3 R_upright = rotation_between(axis_now, axis_wanted, M_PI) * state.R;
    const Vector3 e_R = so3::log(R_upright.transpose() * state.R);
    tau = -nominal_.inertia * (gains_.attitude * e_R + gains_.rate * state.Omega) +
          state.Omega.cross(nominal_.inertia * state.Omega);
  } else {
    // Attitude loop on SO(3) (Lee et al., with the geodesic error log(R_c^T R) for
    // vee(R_c^T R - R^T R_c)/2: the same to second order, and not vanishing near a half
    // turn, e.g. of heading), e_Omega = Omega - R^T R_c Omega_c.
    const Vector3 e_R = so3::log(R_command.transpose() * state.R);
    const Vector3 e_Omega = state.Omega - state.R.transpose() * R_command * reference.Omega;
    const Vector3 tau_reference = F_Omega(nominal_, reference.alpha) * reference.u;
    tau = tau_reference - nominal_.inertia * (gains_.attitude * e_R + gains_.rate * e_Omega) +
          state.Omega.cross(nominal_.inertia * state.Omega) -
          reference.Omega.cross(nominal_.inertia * reference.Omega);
  }
  double u_psi = 0.0;
  Vector2 alpha;
  controls_for_torque(nominal_, u_c, tau, alpha, u_psi);
  c.u = Vector2(u_c, u_psi);
  c.alpha = alpha;
  return c;
}

}  // namespace dmoc::sim
