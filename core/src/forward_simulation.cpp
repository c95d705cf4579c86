#include "dmoc/core/forward_simulation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace dmoc {

namespace {

// Newton's method on A(Omega) = dtau^-1(h Omega)^T I Omega = b from Omega_start, with
// J = dA/dOmega = dtau^-1(h Omega)^T I + h d/dx[dtau^-1(x)^T Pi]; writes Omega, the
// iteration count and the final residual into result.
template <class Map>
Status solve_momentum(const Matrix3& inertia, const Vector3& b, const Vector3& Omega_start,
                      double h, const NewtonOptions& options, StepResult& result) {
  const double tolerance = options.tolerance * std::max(1.0, b.lpNorm<Eigen::Infinity>());
  Vector3 Omega = Omega_start;
  Matrix3 dN;
  Vector3 residual = Map::dtau_inverse_transpose_times(h * Omega, inertia * Omega, &dN) - b;
  double residual_norm = residual.lpNorm<Eigen::Infinity>();
  auto newton_step = [&](const Vector3& from, const Vector3& from_residual, Vector3& to,
                         Vector3& to_residual) {
    const Matrix3 J = Map::dtau_inverse(h * from).transpose() * inertia + h * dN;
    const Vector3 correction = J.partialPivLu().solve(from_residual);
    to = from - correction;
    to_residual = Map::dtau_inverse_transpose_times(h * to, inertia * to, &dN) - b;
    return to_residual.lpNorm<Eigen::Infinity>();
  };
  int iterations = 0;
  while (!(residual_norm <= tolerance)) {
    if (iterations == options.max_iterations || !std::isfinite(residual_norm)) {
      result.newton_iterations = iterations;
      result.newton_residual = residual_norm;
      return std::isfinite(residual_norm) ? Status::newton_not_converged
                                          : Status::non_finite_result;
    }
    residual_norm = newton_step(Omega, residual, Omega, residual);
    ++iterations;
  }
  if (options.polish && residual_norm > 0.0) {
    Vector3 polished, polished_residual;
    const double polished_norm = newton_step(Omega, residual, polished, polished_residual);
    ++iterations;
    if (polished_norm < residual_norm) {
      Omega = polished;
      residual_norm = polished_norm;
    }
  }
  result.Omega = Omega;
  result.newton_iterations = iterations;
  result.newton_residual = residual_norm;
  return Status::ok;
}

}  // namespace

template <class Map>
Status forward_step(const HelicopterParameters& parameters, const Knot& previous,
                    const Knot& current, const Vector2& u_next, const Vector2& alpha_next,
                    const Vector3& Omega_previous, double h, const NewtonOptions& options,
                    StepResult& result) {
  if (!all_finite(previous) || !all_finite(current) || !u_next.allFinite() ||
      !alpha_next.allFinite() || !Omega_previous.allFinite() || !std::isfinite(h)) {
    return Status::non_finite_input;
  }
  if (!(h > 0.0)) return Status::invalid_time_step;

  std::array<KnotForces, 3> forces;
  evaluate_knot_forces(parameters, previous.u, previous.alpha, false, forces[0]);
  evaluate_knot_forces(parameters, current.u, current.alpha, false, forces[1]);
  evaluate_knot_forces(parameters, u_next, alpha_next, false, forces[2]);

  // (16) as A(Omega_k) = b with A(Omega) = dtau^-1(h Omega)^T I Omega.
  const Matrix3& inertia = parameters.inertia;
  const Vector3 b =
      Map::dtau_inverse_transpose_times(-h * Omega_previous, inertia * Omega_previous) +
      0.25 * h * (forces[0].torque + 2.0 * forces[1].torque + forces[2].torque);
  const Status solved = solve_momentum<Map>(inertia, b, Omega_previous, h, options, result);
  if (solved != Status::ok) return solved;
  const Vector3 Omega = result.Omega;

  // (10): R_{k+1} = R_k tau(h Omega_k).
  result.R_next = current.R * Map::tau(h * Omega);

  // h (17) solved for p_{k+1}.
  const Vector3 world_force_sum = previous.R * forces[0].force + 2.0 * current.R * forces[1].force +
                                  result.R_next * forces[2].force;
  const Vector3 impulse = 0.25 * h * world_force_sum + h * constant_force(parameters);
  result.p_next = 2.0 * current.p - previous.p + (h / parameters.m) * impulse;
  if (!result.R_next.allFinite() || !result.p_next.allFinite() || !Omega.allFinite()) {
    return Status::non_finite_result;
  }
  return Status::ok;
}

template <class Map>
Status initial_step(const HelicopterParameters& parameters, const Knot& first,
                    const Vector2& u_next, const Vector2& alpha_next, const Vector3& Omega_0,
                    const Vector3& v_0, double h, const NewtonOptions& options,
                    StepResult& result) {
  if (!all_finite(first) || !u_next.allFinite() || !alpha_next.allFinite() ||
      !Omega_0.allFinite() || !v_0.allFinite() || !std::isfinite(h)) {
    return Status::non_finite_input;
  }
  if (!(h > 0.0)) return Status::invalid_time_step;
  KnotForces forces_0, forces_1;
  evaluate_knot_forces(parameters, first.u, first.alpha, false, forces_0);
  evaluate_knot_forces(parameters, u_next, alpha_next, false, forces_1);
  const Vector3 b = parameters.inertia * Omega_0 + 0.25 * h * (forces_0.torque + forces_1.torque);
  const Status solved = solve_momentum<Map>(parameters.inertia, b, Omega_0, h, options, result);
  if (solved != Status::ok) return solved;
  result.R_next = first.R * Map::tau(h * result.Omega);
  const Vector3 impulse = parameters.m * v_0 +
                          0.25 * h * (first.R * forces_0.force + result.R_next * forces_1.force) +
                          0.5 * h * constant_force(parameters);
  result.p_next = first.p + (h / parameters.m) * impulse;
  if (!result.R_next.allFinite() || !result.p_next.allFinite()) return Status::non_finite_result;
  return Status::ok;
}

template <class Map>
Status simulate(const HelicopterParameters& parameters, std::span<Knot> knots,
                std::span<Vector3> Omega, double h, const NewtonOptions& options,
                SimulationReport* report) {
  if (report) *report = SimulationReport{};
  if (knots.size() < 2 || Omega.size() < knots.size() - 1) return Status::invalid_size;
  if (validate(parameters) != Status::ok) return Status::invalid_parameters;
  if (!knots[0].R.allFinite() || !knots[0].p.allFinite() || !knots[1].p.allFinite() ||
      !Omega[0].allFinite() || !std::isfinite(h)) {
    return Status::non_finite_input;
  }
  if (!(h > 0.0)) return Status::invalid_time_step;

  knots[1].R = knots[0].R * Map::tau(h * Omega[0]);
  const std::size_t N = knots.size() - 1;
  StepResult step;
  for (std::size_t k = 1; k < N; ++k) {
    const Status status = forward_step<Map>(parameters, knots[k - 1], knots[k], knots[k + 1].u,
                                            knots[k + 1].alpha, Omega[k - 1], h, options, step);
    if (status != Status::ok) return status;
    Omega[k] = step.Omega;
    knots[k + 1].R = step.R_next;
    knots[k + 1].p = step.p_next;
    if (report) {
      report->steps = static_cast<int>(k);
      report->max_newton_iterations =
          std::max(report->max_newton_iterations, step.newton_iterations);
      report->max_newton_residual = std::max(report->max_newton_residual, step.newton_residual);
    }
  }
  return Status::ok;
}

template <class Map>
SegmentVelocities segment_velocities(const HelicopterParameters& parameters, const Knot& start,
                                     const Knot& end, const Vector3& Omega, double h) {
  KnotForces a, b;
  evaluate_knot_forces(parameters, start.u, start.alpha, false, a);
  evaluate_knot_forces(parameters, end.u, end.alpha, false, b);
  const Matrix3& I = parameters.inertia;
  const Vector3 torque_impulse = 0.25 * h * (a.torque + b.torque);
  const Vector3 force_impulse =
      0.25 * h * (start.R * a.force + end.R * b.force) + 0.5 * h * constant_force(parameters);
  const Vector3 average = (end.p - start.p) / h;
  const auto solve = [&](const Vector3& momentum) -> Vector3 { return I.ldlt().solve(momentum); };
  SegmentVelocities out;
  out.Omega_start = solve(Map::dtau_inverse_transpose_times(h * Omega, I * Omega) - torque_impulse);
  out.Omega_end = solve(Map::dtau_inverse_transpose_times(-h * Omega, I * Omega) + torque_impulse);
  out.v_start = average - force_impulse / parameters.m;
  out.v_end = average + force_impulse / parameters.m;
  return out;
}

#define DMOC_INSTANTIATE_FORWARD_SIMULATION(MAP)                                                  \
  template Status forward_step<MAP>(const HelicopterParameters&, const Knot&, const Knot&,        \
                                    const Vector2&, const Vector2&, const Vector3&, double,       \
                                    const NewtonOptions&, StepResult&);                           \
  template Status initial_step<MAP>(const HelicopterParameters&, const Knot&, const Vector2&,     \
                                    const Vector2&, const Vector3&, const Vector3&, double,       \
                                    const NewtonOptions&, StepResult&);                           \
  template Status simulate<MAP>(const HelicopterParameters&, std::span<Knot>, std::span<Vector3>, \
                                double, const NewtonOptions&, SimulationReport*);                 \
  template SegmentVelocities segment_velocities<MAP>(const HelicopterParameters&, const Knot&,    \
                                                     const Knot&, const Vector3&, double);

DMOC_INSTANTIATE_FORWARD_SIMULATION(Cayley)
DMOC_INSTANTIATE_FORWARD_SIMULATION(Exponential)
#undef DMOC_INSTANTIATE_FORWARD_SIMULATION

}  // namespace dmoc
