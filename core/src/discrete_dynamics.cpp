#include "dmoc/core/discrete_dynamics.hpp"

#include <cmath>

namespace dmoc {

bool all_finite(const Knot& knot) {
  return knot.R.allFinite() && knot.p.allFinite() && knot.u.allFinite() && knot.alpha.allFinite();
}

template <class Map>
Status reconstruction_residual(const Matrix3& R_k, const Matrix3& R_next, const Vector3& Omega,
                               double h, Vector3& residual, ReconstructionJacobian* jacobian) {
  if (!R_k.allFinite() || !R_next.allFinite() || !Omega.allFinite() || !std::isfinite(h)) {
    return Status::non_finite_input;
  }
  if (!(h > 0.0)) return Status::invalid_time_step;
  const Matrix3 Q = R_k.transpose() * R_next;
  if (!(Map::domain_margin(Q) > kMinimumDomainMargin)) return Status::singular_rotation;
  const Vector3 x = Map::tau_inverse(Q);
  residual = x - h * Omega;
  if (jacobian) {
    // R_k cay(d): Q -> cay(-d) Q; R_next cay(d): Q -> Q cay(d) = cay(Q d) Q, and
    // dtau^-1(x) Q = dtau^-1(-x) since dtau(-x) = Ad_{tau(-x)} dtau(x).
    jacobian->d_R_k = -Map::dtau_inverse(x);
    jacobian->d_R_next = Map::dtau_inverse(-x);
    jacobian->d_Omega = -h;
    jacobian->d_h = -Omega;
  }
  return Status::ok;
}

template <class Map>
void rotation_residual(const Matrix3& inertia, const std::array<const KnotForces*, 3>& forces,
                       const Vector3& Omega_previous, const Vector3& Omega, double h,
                       Vector3& residual, RotationJacobian* jacobian) {
  const Vector3 Pi = inertia * Omega;
  const Vector3 Pi_previous = inertia * Omega_previous;
  Matrix3 dN_current, dN_previous;
  Matrix3* want_current = jacobian ? &dN_current : nullptr;
  Matrix3* want_previous = jacobian ? &dN_previous : nullptr;
  // mu_k^+ = dtau^-1(h Omega_k)^T Pi_k and mu_{k-1}^- = dtau^-1(-h Omega_{k-1})^T Pi_{k-1}.
  const Vector3 momentum = Map::dtau_inverse_transpose_times(h * Omega, Pi, want_current);
  const Vector3 momentum_previous =
      Map::dtau_inverse_transpose_times(-h * Omega_previous, Pi_previous, want_previous);
  const Vector3 torque_sum = forces[0]->torque + 2.0 * forces[1]->torque + forces[2]->torque;
  residual = momentum - momentum_previous - 0.25 * h * torque_sum;
  if (!jacobian) return;

  jacobian->d_Omega = Map::dtau_inverse(h * Omega).transpose() * inertia + h * dN_current;
  jacobian->d_Omega_previous =
      -(Map::dtau_inverse(-h * Omega_previous).transpose() * inertia - h * dN_previous);
  jacobian->d_h = dN_current * Omega + dN_previous * Omega_previous - 0.25 * torque_sum;
  static constexpr std::array<double, 3> weight = {1.0, 2.0, 1.0};
  for (std::size_t j = 0; j < 3; ++j) {
    const double scale = -0.25 * h * weight[j];
    jacobian->d_u[j] = scale * forces[j]->torque_d_u;
    jacobian->d_alpha[j] = scale * forces[j]->torque_d_alpha;
  }
}

void translation_residual(const HelicopterParameters& parameters,
                          const std::array<const Knot*, 3>& knots,
                          const std::array<const KnotForces*, 3>& forces, double h,
                          Vector3& residual, TranslationJacobian* jacobian) {
  const double m = parameters.m;
  const Vector3 second_difference = knots[2]->p - 2.0 * knots[1]->p + knots[0]->p;
  static constexpr std::array<double, 3> weight = {1.0, 2.0, 1.0};
  Vector3 world_force_sum = Vector3::Zero();  // sum_j w_j R_j F_V(alpha_j) u_j
  std::array<Vector3, 3> world_force;
  for (std::size_t j = 0; j < 3; ++j) {
    world_force[j] = knots[j]->R * forces[j]->force;
    world_force_sum += weight[j] * world_force[j];
  }
  const Vector3 f_g = constant_force(parameters);
  residual = (m / h) * second_difference - 0.25 * h * world_force_sum - h * f_g;
  if (!jacobian) return;

  jacobian->d_p = {m / h, -2.0 * m / h, m / h};
  for (std::size_t j = 0; j < 3; ++j) {
    const double scale = -0.25 * h * weight[j];
    // R cay(delta) V ~ R V + R delta^ V = R V - R V^ delta.
    jacobian->d_R[j] = -scale * knots[j]->R * so3::hat(forces[j]->force);
    jacobian->d_u[j] = scale * knots[j]->R * forces[j]->force_d_u;
    jacobian->d_alpha[j] = scale * knots[j]->R * forces[j]->force_d_alpha;
  }
  jacobian->d_h = -(m / (h * h)) * second_difference - 0.25 * world_force_sum - f_g;
}

template <class Map>
Status evaluate_stage(const HelicopterParameters& parameters, const Knot& previous,
                      const Knot& current, const Knot& next, const Vector3& Omega_previous,
                      const Vector3& Omega, double h, StageResiduals& residuals,
                      StageJacobians* jacobians) {
  if (!all_finite(previous) || !all_finite(current) || !all_finite(next) ||
      !Omega_previous.allFinite() || !Omega.allFinite() || !std::isfinite(h)) {
    return Status::non_finite_input;
  }
  if (!(h > 0.0)) return Status::invalid_time_step;

  const bool with_derivatives = jacobians != nullptr;
  const Status status =
      reconstruction_residual<Map>(current.R, next.R, Omega, h, residuals.reconstruction,
                                   with_derivatives ? &jacobians->reconstruction : nullptr);
  if (status != Status::ok) return status;

  std::array<KnotForces, 3> forces;
  const std::array<const Knot*, 3> knots = {&previous, &current, &next};
  for (std::size_t j = 0; j < 3; ++j) {
    evaluate_knot_forces(parameters, knots[j]->u, knots[j]->alpha, with_derivatives, forces[j]);
  }
  const std::array<const KnotForces*, 3> force_pointers = {&forces[0], &forces[1], &forces[2]};
  rotation_residual<Map>(parameters.inertia, force_pointers, Omega_previous, Omega, h,
                         residuals.rotation, with_derivatives ? &jacobians->rotation : nullptr);
  translation_residual(parameters, knots, force_pointers, h, residuals.translation,
                       with_derivatives ? &jacobians->translation : nullptr);
  if (!residuals.rotation.allFinite() || !residuals.translation.allFinite()) {
    return Status::non_finite_result;
  }
  return Status::ok;
}

#define DMOC_INSTANTIATE_DISCRETE_DYNAMICS(MAP)                                                 \
  template Status reconstruction_residual<MAP>(const Matrix3&, const Matrix3&, const Vector3&,  \
                                               double, Vector3&, ReconstructionJacobian*);      \
  template void rotation_residual<MAP>(const Matrix3&, const std::array<const KnotForces*, 3>&, \
                                       const Vector3&, const Vector3&, double, Vector3&,        \
                                       RotationJacobian*);                                      \
  template Status evaluate_stage<MAP>(const HelicopterParameters&, const Knot&, const Knot&,    \
                                      const Knot&, const Vector3&, const Vector3&, double,      \
                                      StageResiduals&, StageJacobians*);

DMOC_INSTANTIATE_DISCRETE_DYNAMICS(Cayley)
DMOC_INSTANTIATE_DISCRETE_DYNAMICS(Exponential)
#undef DMOC_INSTANTIATE_DISCRETE_DYNAMICS

}  // namespace dmoc
