#include "dmoc/planner/transcription/nlp.hpp"

#include "nlp_detail.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <limits>

#include "dmoc/core/discrete_hessians.hpp"

namespace dmoc::planner {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
const Vector3 kE1 = Vector3::UnitX();

Vector3 yaw_normal(double yaw) {
  return Vector3(-std::sin(yaw), std::cos(yaw), 0.0);
}

}  // namespace

TrajectoryNlp::TrajectoryNlp(const ProblemDefinition& problem)
    : problem_(problem),
      variables_(VariableLayout::of(problem.transcription, problem.N)),
      rows_(row_signature(problem)) {
  const int n = variables_.size();
  lower_.assign(n, -kInfinity);
  upper_.assign(n, kInfinity);
  set_bounds();
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(lower_[i])) lower_bounded_.push_back(i);
    if (std::isfinite(upper_[i])) upper_bounded_.push_back(i);
  }
  for (const RowBlock& b : rows_.inequalities()) {
    if (b.family != RowFamily::terrain && b.family != RowFamily::midpoint_terrain &&
        b.family != RowFamily::separation)
      continue;
    for (int j = 0; j < b.size; ++j)
      elastic_rows_.push_back(b.row + j);
  }

  Trajectory guess(problem.N);
  initial_guess(guess);
  BlockWriter jacobian(&jacobian_pattern_);
  Status status = Status::ok;
  write_jacobian(guess, jacobian, status);
  std::vector<double> zeros(equality_count() + inequality_count(), 0.0);
  BlockWriter hessian(&hessian_pattern_);
  write_hessian(guess, 1.0, zeros, hessian);
}

Status TrajectoryNlp::update(const ProblemDefinition& problem) {
  // The rows, and the cost terms that add Hessian entries.
  const FlightEnvelope &e = problem.envelope, &f = problem_.envelope;
  if (row_signature(problem) != rows_.signature() ||
      (problem.weights.w_du > 0.0) != (problem_.weights.w_du > 0.0) ||
      (problem.weights.w_sideslip > 0.0) != (problem_.weights.w_sideslip > 0.0) ||
      (e.Omega_max > 0.0) != (f.Omega_max > 0.0) || (e.speed_max > 0.0) != (f.speed_max > 0.0) ||
      (e.tilt_max > 0.0) != (f.tilt_max > 0.0) ||
      problem.reference.enabled() != problem_.reference.enabled() ||
      problem.reference.heading_enabled() != problem_.reference.heading_enabled()) {
    return Status::invalid_size;
  }
  problem_ = problem;
  set_bounds();  // same bounded set, new values (vehicle bounds, h range)
  return Status::ok;
}

void TrajectoryNlp::set_initial_state(const BoundaryConditions& measured) {
  BoundaryConditions& b = problem_.boundary;
  b.R_initial = measured.R_initial;
  b.p_initial = measured.p_initial;
  b.Omega_initial = measured.Omega_initial;
  b.velocity_initial = measured.velocity_initial;
}

void TrajectoryNlp::set_bounds() {
  const ControlBounds& b = problem_.vehicle.bounds;
  for (int k = 0; k <= problem_.N; ++k) {
    const int u = variables_.u(k), a = variables_.alpha(k);
    lower_[u] = b.u_c_min;
    upper_[u] = b.u_c_max;
    lower_[u + 1] = -b.u_psi_max;
    upper_[u + 1] = b.u_psi_max;
    lower_[a] = -b.alpha_p_max;
    upper_[a] = b.alpha_p_max;
    lower_[a + 1] = -b.alpha_r_max;
    upper_[a + 1] = b.alpha_r_max;
  }
  lower_[variables_.h()] = problem_.h_min;
  upper_[variables_.h()] = problem_.h_max;
  if (problem_.duration > 0.0 && !problem_.hold_duration) {
    // The duration sets h (coarse levels of a coarse-to-fine solve may lie outside the
    // vehicle's h range; the caller checks the target level).
    const double h = problem_.duration / problem_.N;
    lower_[variables_.h()] = h * (1.0 - kDurationPlay);
    upper_[variables_.h()] = h * (1.0 + kDurationPlay);
  }
}

double TrajectoryNlp::value(const Trajectory& x, int i) const {
  if (i == variables_.h()) return x.h;
  const int k = i / variables_.stride, local = i % variables_.stride;
  if (local >= VariableLayout::kV) return x.v[k][local - VariableLayout::kV];
  if (local >= VariableLayout::kOmega) return x.Omega[k][local - VariableLayout::kOmega];
  const Knot& knot = x.knots[k];
  if (local >= VariableLayout::kAlpha) return knot.alpha[local - VariableLayout::kAlpha];
  if (local >= VariableLayout::kU) return knot.u[local - VariableLayout::kU];
  if (local >= VariableLayout::kP) return knot.p[local - VariableLayout::kP];
  return 0.0;
}

void TrajectoryNlp::retract(const Trajectory& from, std::span<const double> dx, double step,
                            Trajectory& to) const {
  const int N = problem_.N;
  const bool velocities = variables_.knot_velocities();
  to.N = N;
  to.transcription = problem_.transcription;
  auto segment3 = [&](int offset) { return Vector3(dx[offset], dx[offset + 1], dx[offset + 2]); };
  auto segment2 = [&](int offset) { return Vector2(dx[offset], dx[offset + 1]); };
  for (int k = 0; k <= N; ++k) {
    const Knot& a = from.knots[k];
    Knot& b = to.knots[k];
    b.R = a.R * so3::cay(step * segment3(variables_.delta(k)));
    b.p = a.p + step * segment3(variables_.p(k));
    b.u = a.u + step * segment2(variables_.u(k));
    b.alpha = a.alpha + step * segment2(variables_.alpha(k));
    if (k < N || velocities) to.Omega[k] = from.Omega[k] + step * segment3(variables_.Omega(k));
    if (velocities) to.v[k] = from.v[k] + step * segment3(variables_.v(k));
  }
  to.h = from.h + step * dx[variables_.h()];
}

Status TrajectoryNlp::evaluate_initial_rows(const Trajectory& x, std::span<double> c) const {
  const BoundaryConditions& bc = problem_.boundary;
  auto put3 = [&](int row, const Vector3& v) {
    c[row] = v[0];
    c[row + 1] = v[1];
    c[row + 2] = v[2];
  };
  const Matrix3 Q0 = bc.R_initial.transpose() * x.knots[0].R;
  if (!(Cayley::domain_margin(Q0) > kMinimumDomainMargin)) return Status::singular_rotation;
  put3(rows_.row(RowFamily::initial_rotation), so3::cay_inverse(Q0));
  put3(rows_.row(RowFamily::initial_position), x.knots[0].p - bc.p_initial);
  if (rows_.has(RowFamily::initial_velocity_state)) {
    const int row = rows_.row(RowFamily::initial_velocity_state);
    put3(row, x.Omega[0] - bc.Omega_initial);
    put3(row + 3, x.v[0] - bc.velocity_initial);
  } else if (bc.exact_initial_velocity) {
    write_end_velocity_values(x, false, c);
  } else {
    const int row = rows_.row(RowFamily::initial_velocity_average);
    put3(row, x.Omega[0] - bc.Omega_initial);
    put3(row + 3, x.knots[1].p - x.knots[0].p - x.h * bc.velocity_initial);
  }
  for (int i = 0; i < rows_.initial_rows(); ++i) {
    if (!std::isfinite(c[i])) return Status::non_finite_result;
  }
  return Status::ok;
}

// (10), (16), h (17) at every segment (constraint_rows.hpp, kDynamics*).
template <class Map>
Status TrajectoryNlp::write_dmoc_values(const Trajectory& x, std::span<double> c) const {
  const ProblemDefinition& P = problem_;
  const double h = x.h;
  Vector3 residual;
  Status status = reconstruction_residual<Map>(x.knots[0].R, x.knots[1].R, x.Omega[0], h, residual);
  if (status != Status::ok) return status;
  detail::put3(c, rows_.row(RowFamily::dynamics, 0) + kDynamicsReconstruction, residual);
  StageResiduals stage;
  for (int k = 1; k < P.N; ++k) {
    status = evaluate_stage<Map>(P.vehicle, x.knots[k - 1], x.knots[k], x.knots[k + 1],
                                 x.Omega[k - 1], x.Omega[k], h, stage);
    if (status != Status::ok) return status;
    const int row = rows_.row(RowFamily::dynamics, k);
    detail::put3(c, row + kDynamicsReconstruction, stage.reconstruction);
    detail::put3(c, row + kDynamicsRotation, stage.rotation);
    detail::put3(c, row + kDynamicsTranslation, stage.translation);
  }
  return Status::ok;
}

Status TrajectoryNlp::evaluate_constraints(const Trajectory& x, std::span<double> c,
                                           std::span<double> g) const {
  const ProfileScope timed(profile_, ProfileCategory::dynamics_values);
  const ProblemDefinition& P = problem_;
  const BoundaryConditions& bc = P.boundary;
  const int N = P.N;
  const double h = x.h;
  using detail::put3;
  Status status = evaluate_initial_rows(x, c);
  if (status != Status::ok) return status;
  switch (P.transcription) {
    case Transcription::cayley_dmoc:
      status = write_dmoc_values<Cayley>(x, c);
      break;
    case Transcription::exponential_dmoc:
      status = write_dmoc_values<Exponential>(x, c);
      break;
    case Transcription::trapezoidal:
      status = write_collocation_values(x, c);
      break;
    case Transcription::hermite_simpson:
      status = write_hermite_simpson_values(x, c);
      break;
  }
  if (status != Status::ok) return status;
  put3(c, rows_.row(RowFamily::final_position), x.knots[N].p - bc.p_final);
  if (rows_.has(RowFamily::final_velocity_state)) {
    const int row = rows_.row(RowFamily::final_velocity_state);
    put3(c, row, x.Omega[N] - bc.Omega_final);
    put3(c, row + 3, x.v[N] - bc.velocity_final);
  } else if (bc.exact_final_velocity) {
    write_end_velocity_values(x, true, c);
  } else {
    const int row = rows_.row(RowFamily::final_velocity_average);
    put3(c, row, x.Omega[N - 1] - bc.Omega_final);
    put3(c, row + 3, x.knots[N].p - x.knots[N - 1].p - h * bc.velocity_final);
  }
  if (bc.terminal_rotation == TerminalRotation::full) {
    const Matrix3 QN = bc.R_final.transpose() * x.knots[N].R;
    if (!(Cayley::domain_margin(QN) > kMinimumDomainMargin)) return Status::singular_rotation;
    put3(c, rows_.row(RowFamily::terminal_rotation), so3::cay_inverse(QN));
  } else if (bc.terminal_rotation == TerminalRotation::yaw_only) {
    c[rows_.row(RowFamily::terminal_yaw)] = yaw_normal(bc.yaw_final).dot(x.knots[N].R * kE1);
  }
  write_held_values(x, c);

  write_inequality_values(x, g);
  for (double value : c) {
    if (!std::isfinite(value)) return Status::non_finite_result;
  }
  for (double value : g) {
    if (!std::isfinite(value)) return Status::non_finite_result;
  }
  return Status::ok;
}

Status TrajectoryNlp::evaluate_jacobian(const Trajectory& x, std::span<double> values) const {
  const ProfileScope timed(profile_, ProfileCategory::dynamics_jacobian);
  BlockWriter writer(values);
  Status status = Status::ok;
  write_jacobian(x, writer, status);
  return status;
}

// The Jacobian of (10), (16), h (17): segment 0's reconstruction, then stages 1..N-1.
template <class Map>
void TrajectoryNlp::write_dmoc_jacobian(const Trajectory& x, BlockWriter& w, Status& status) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  const int N = P.N;
  const double h = x.h;
  auto write_reconstruction = [&](int k, const ReconstructionJacobian& J) {
    const int row = rows_.row(RowFamily::dynamics, k) + kDynamicsReconstruction;
    w.block(row, v.delta(k), J.d_R_k);
    w.block(row, v.delta(k + 1), J.d_R_next);
    w.diagonal(row, v.Omega(k), J.d_Omega, 3);
    w.block(row, v.h(), J.d_h);
  };
  Vector3 residual;
  ReconstructionJacobian reconstruction;
  Status s = reconstruction_residual<Map>(x.knots[0].R, x.knots[1].R, x.Omega[0], h, residual,
                                          &reconstruction);
  if (s != Status::ok) status = s;
  write_reconstruction(0, reconstruction);
  StageResiduals stage;
  StageJacobians J;
  for (int k = 1; k < N; ++k) {
    s = evaluate_stage<Map>(P.vehicle, x.knots[k - 1], x.knots[k], x.knots[k + 1], x.Omega[k - 1],
                            x.Omega[k], h, stage, &J);
    if (s != Status::ok) status = s;
    write_reconstruction(k, J.reconstruction);
    const int row = rows_.row(RowFamily::dynamics, k);
    const int rotation = row + kDynamicsRotation, translation = row + kDynamicsTranslation;
    w.block(rotation, v.Omega(k - 1), J.rotation.d_Omega_previous);
    w.block(rotation, v.Omega(k), J.rotation.d_Omega);
    for (int j = 0; j < 3; ++j) {
      const int knot = k - 1 + j;
      w.block(rotation, v.u(knot), J.rotation.d_u[j]);
      w.block(rotation, v.alpha(knot), J.rotation.d_alpha[j]);
    }
    w.block(rotation, v.h(), J.rotation.d_h);
    for (int j = 0; j < 3; ++j) {
      const int knot = k - 1 + j;
      w.block(translation, v.delta(knot), J.translation.d_R[j]);
      w.diagonal(translation, v.p(knot), J.translation.d_p[j], 3);
      w.block(translation, v.u(knot), J.translation.d_u[j]);
      w.block(translation, v.alpha(knot), J.translation.d_alpha[j]);
    }
    w.block(translation, v.h(), J.translation.d_h);
  }
}

void TrajectoryNlp::write_jacobian(const Trajectory& x, BlockWriter& w, Status& status) const {
  const ProblemDefinition& P = problem_;
  const BoundaryConditions& bc = P.boundary;
  const VariableLayout& v = variables_;
  const int N = P.N;
  // Initial conditions.
  w.block(rows_.row(RowFamily::initial_rotation), v.delta(0),
          Cayley::dtau_inverse(-so3::cay_inverse(bc.R_initial.transpose() * x.knots[0].R)));
  w.diagonal(rows_.row(RowFamily::initial_position), v.p(0), 1.0, 3);
  if (rows_.has(RowFamily::initial_velocity_state)) {
    const int row = rows_.row(RowFamily::initial_velocity_state);
    w.diagonal(row, v.Omega(0), 1.0, 3);
    w.diagonal(row + 3, v.v(0), 1.0, 3);
  } else if (bc.exact_initial_velocity) {
    write_end_velocity_jacobian(x, false, w);
  } else {
    const int row = rows_.row(RowFamily::initial_velocity_average);
    w.diagonal(row, v.Omega(0), 1.0, 3);
    w.diagonal(row + 3, v.p(1), 1.0, 3);
    w.diagonal(row + 3, v.p(0), -1.0, 3);
    w.block(row + 3, v.h(), -bc.velocity_initial);
  }

  switch (P.transcription) {
    case Transcription::cayley_dmoc:
      write_dmoc_jacobian<Cayley>(x, w, status);
      break;
    case Transcription::exponential_dmoc:
      write_dmoc_jacobian<Exponential>(x, w, status);
      break;
    case Transcription::trapezoidal:
      write_collocation_jacobian(x, w, status);
      break;
    case Transcription::hermite_simpson:
      write_hermite_simpson_jacobian(x, w, status);
      break;
  }

  // Final conditions.
  w.diagonal(rows_.row(RowFamily::final_position), v.p(N), 1.0, 3);
  if (rows_.has(RowFamily::final_velocity_state)) {
    const int row = rows_.row(RowFamily::final_velocity_state);
    w.diagonal(row, v.Omega(N), 1.0, 3);
    w.diagonal(row + 3, v.v(N), 1.0, 3);
  } else if (bc.exact_final_velocity) {
    write_end_velocity_jacobian(x, true, w);
  } else {
    const int row = rows_.row(RowFamily::final_velocity_average);
    w.diagonal(row, v.Omega(N - 1), 1.0, 3);
    w.diagonal(row + 3, v.p(N), 1.0, 3);
    w.diagonal(row + 3, v.p(N - 1), -1.0, 3);
    w.block(row + 3, v.h(), -bc.velocity_final);
  }
  if (bc.terminal_rotation == TerminalRotation::full) {
    const Vector3 xN = so3::cay_inverse(bc.R_final.transpose() * x.knots[N].R);
    w.block(rows_.row(RowFamily::terminal_rotation), v.delta(N), Cayley::dtau_inverse(-xN));
  } else if (bc.terminal_rotation == TerminalRotation::yaw_only) {
    const Vector3 mu = x.knots[N].R.transpose() * yaw_normal(bc.yaw_final);
    w.block(rows_.row(RowFamily::terminal_yaw), v.delta(N), kE1.cross(mu).transpose());
  }
  write_held_jacobian(w);

  write_inequality_jacobian(x, w);
}

Status TrajectoryNlp::evaluate_hessian(const Trajectory& x, double sigma, std::span<const double> y,
                                       std::span<double> values) const {
  const ProfileScope timed(profile_, ProfileCategory::dynamics_hessian);
  BlockWriter writer(values);
  write_hessian(x, sigma, y, writer);
  for (double value : values) {
    if (!std::isfinite(value)) return Status::non_finite_result;
  }
  return Status::ok;
}

// The Hessian of the multiplier-weighted (10), (16), h (17).
template <class Map>
void TrajectoryNlp::write_dmoc_hessian(const Trajectory& x, std::span<const double> y,
                                       BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  const int N = P.N;
  const double h = x.h;
  const int H = v.h();
  auto y3 = [&](int row) { return Vector3(y[row], y[row + 1], y[row + 2]); };
  // Reconstruction of every segment: cay^-1 part and -h Omega . lambda.
  for (int k = 0; k < N; ++k) {
    const Vector3 lambda = y3(rows_.row(RowFamily::dynamics, k) + kDynamicsReconstruction);
    const ReconstructionHessian c =
        reconstruction_hessian<Map>(x.knots[k].R.transpose() * x.knots[k + 1].R, lambda);
    w.symmetric(v.delta(k), v.delta(k), c.d_aa);
    w.symmetric(v.delta(k), v.delta(k + 1), c.d_ab);
    w.symmetric(v.delta(k + 1), v.delta(k + 1), c.d_bb);
    w.symmetric(v.Omega(k), H, -lambda);
  }

  // Rotation (16) and translation (17) at k = 1..N-1.
  RotationHessian r;
  TranslationHessian t;
  for (int k = 1; k < N; ++k) {
    const std::array<const Knot*, 3> knots = {&x.knots[k - 1], &x.knots[k], &x.knots[k + 1]};
    const int row = rows_.row(RowFamily::dynamics, k);
    rotation_hessian<Map>(P.vehicle, knots, x.Omega[k - 1], x.Omega[k], h,
                          y3(row + kDynamicsRotation), r);
    const Vector3 lt = y3(row + kDynamicsTranslation);
    translation_hessian(P.vehicle, knots, h, lt, t);
    w.symmetric(v.Omega(k - 1), v.Omega(k - 1), r.d_Omega_previous_Omega_previous);
    w.symmetric(v.Omega(k), v.Omega(k), r.d_Omega_Omega);
    w.symmetric(v.Omega(k - 1), H, r.d_Omega_previous_h);
    w.symmetric(v.Omega(k), H, r.d_Omega_h);
    w.symmetric(H, H, Eigen::Matrix<double, 1, 1>(r.d_h_h + t.d_h_h));
    for (int j = 0; j < 3; ++j) {
      const int knot = k - 1 + j;
      detail::write_knot_dynamics_hessian(w, v, knot, r, t, j);
      w.symmetric(v.p(knot), H, t.d_p_h[j] * lt);
    }
  }
}

void TrajectoryNlp::write_hessian(const Trajectory& x, double sigma, std::span<const double> y,
                                  BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const BoundaryConditions& bc = P.boundary;
  const VariableLayout& v = variables_;
  const int N = P.N;
  auto y3 = [&](int row) { return Vector3(y[row], y[row + 1], y[row + 2]); };

  write_cost_hessian(x, sigma, w);

  // Initial orientation.
  w.symmetric(v.delta(0), v.delta(0),
              reconstruction_hessian(bc.R_initial.transpose() * x.knots[0].R,
                                     y3(rows_.row(RowFamily::initial_rotation)))
                  .d_bb);

  if (rows_.has(RowFamily::initial_velocity_exact)) write_end_velocity_hessian(x, false, y, w);
  if (rows_.has(RowFamily::final_velocity_exact)) write_end_velocity_hessian(x, true, y, w);

  switch (P.transcription) {
    case Transcription::cayley_dmoc:
      write_dmoc_hessian<Cayley>(x, y, w);
      break;
    case Transcription::exponential_dmoc:
      write_dmoc_hessian<Exponential>(x, y, w);
      break;
    case Transcription::trapezoidal:
      write_collocation_hessian(x, y, w);
      break;
    case Transcription::hermite_simpson:
      write_hermite_simpson_hessian(x, y, w);
      break;
  }

  // Terminal orientation.
  if (bc.terminal_rotation == TerminalRotation::full) {
    const Vector3 lambda = y3(rows_.row(RowFamily::terminal_rotation));
    w.symmetric(v.delta(N), v.delta(N),
                reconstruction_hessian(bc.R_final.transpose() * x.knots[N].R, lambda).d_bb);
  } else if (bc.terminal_rotation == TerminalRotation::yaw_only) {
    const Vector3 mu = x.knots[N].R.transpose() * yaw_normal(bc.yaw_final);
    const double lambda = y[rows_.row(RowFamily::terminal_yaw)];
    w.symmetric(v.delta(N), v.delta(N), lambda * rotated_vector_hessian(mu, kE1));
  }

  write_inequality_hessian(x, y, w);
}

double TrajectoryNlp::max_violation(const Trajectory& x, std::span<double> c,
                                    std::span<double> g) const {
  if (evaluate_constraints(x, c, g) != Status::ok) return kInfinity;
  double violation = 0.0;
  for (double value : c)
    violation = std::max(violation, std::abs(value));
  for (double value : g)
    violation = std::max(violation, -value);
  return violation;
}

void TrajectoryNlp::initial_guess(Trajectory& x) const {
  const ProblemDefinition& P = problem_;
  const int N = P.N;
  x.N = N;
  x.h = std::clamp((P.duration > 0.0 ? P.duration : P.guess.duration) / N, P.h_min, P.h_max);
  // The polyline start -> waypoints -> goal and its length.
  const int points = P.guess.waypoint_count + 2;
  auto point = [&](int i) {
    if (i == 0) return P.boundary.p_initial;
    if (i == points - 1) return P.boundary.p_final;
    return P.guess.waypoints[i - 1];
  };
  double length = 0.0;
  for (int i = 1; i < points; ++i)
    length += (point(i) - point(i - 1)).norm();
  // Arc length at knot k: even spacing, or the rest-to-rest trapezoid over T = N h.
  const double T = N * x.h;
  double a = P.guess.acceleration;
  double cruise = 0.0;
  if (a > 0.0) {
    if (a * T * T < 4.0 * length) a = 4.0 * length / (T * T);  // triangular
    cruise = 0.5 * (a * T - std::sqrt(std::max(0.0, a * a * T * T - 4.0 * a * length)));
  }
  auto arc_length = [&](int k) {
    if (!(a > 0.0)) {
      // p_0 = p_1 and p_{N-1} = p_N: the interior knots share the path.
      const int j = std::clamp(k, 1, N - 1);
      return length * (N > 2 ? static_cast<double>(j - 1) / (N - 2) : (k == 0 ? 0.0 : 1.0));
    }
    const double t = static_cast<double>(k) / N * T;
    const double ramp = cruise / a;
    if (t <= ramp) return 0.5 * a * t * t;
    if (t >= T - ramp) return length - 0.5 * a * (T - t) * (T - t);
    return 0.5 * a * ramp * ramp + cruise * (t - ramp);
  };
  // The attitude: R_initial, turned along the way to the goal's heading (or rotation).
  const BoundaryConditions& b = P.boundary;
  Matrix3 R_end = b.R_initial;
  if (b.terminal_rotation == TerminalRotation::full) R_end = b.R_final;
  if (b.terminal_rotation == TerminalRotation::yaw_only) {
    const double turn = std::remainder(b.yaw_final - so3::heading(b.R_initial), 2.0 * M_PI);
    R_end = Matrix3(Eigen::AngleAxisd(turn, Vector3::UnitZ())) * b.R_initial;
  }
  const bool turning = !R_end.isApprox(b.R_initial, 1e-12) && R_end.allFinite();
  for (int k = 0; k <= N; ++k) {
    double remaining = std::clamp(arc_length(k), 0.0, length);
    Vector3 p = point(points - 1);
    for (int i = 1; i < points; ++i) {
      const double segment = (point(i) - point(i - 1)).norm();
      if (remaining <= segment || i == points - 1) {
        const double t = segment > 0.0 ? std::min(remaining / segment, 1.0) : 1.0;
        p = point(i - 1) + t * (point(i) - point(i - 1));
        break;
      }
      remaining -= segment;
    }
    Knot& knot = x.knots[k];
    knot.R =
        turning ? so3::interpolate(b.R_initial, R_end, static_cast<double>(k) / N) : b.R_initial;
    knot.p = p;
    knot.u = Vector2(P.vehicle.m * P.vehicle.g, 0.0);
    knot.alpha = Vector2::Zero();
    x.Omega[k] = Vector3::Zero();
  }
  // Collocation: the knot velocities of the path, the given ones at the ends.
  x.transcription = P.transcription;
  if (!x.knot_velocities()) {
    if (turning)  // the turn's body rates, by the reconstruction (10)
      for (int k = 0; k < N; ++k)
        x.Omega[k] = so3::cay_inverse(x.knots[k].R.transpose() * x.knots[k + 1].R) / x.h;
    return;
  }
  for (int k = 1; k < N; ++k)
    x.v[k] = (x.knots[k + 1].p - x.knots[k - 1].p) / (2.0 * x.h);
  x.v[0] = P.boundary.velocity_initial;
  x.v[N] = P.boundary.velocity_final;
  x.Omega[0] = P.boundary.Omega_initial;
  x.Omega[N] = P.boundary.Omega_final;
}

}  // namespace dmoc::planner
