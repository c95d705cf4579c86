// Hermite-Simpson direct collocation, separated form (problem.hpp,
// Transcription::hermite_simpson), of the continuous equations (3)-(8). Segment s spans
// knots a = 2s, m = 2s + 1, b = 2s + 2 over H = 2h. With X_j a state and F_j its rate at
// knot j, the segment's two row blocks are
//   Simpson (block 2s)            X_b - X_a - H (F_a + 4 F_m + F_b)/6
//   Hermite midpoint (block 2s+1) X_m - (X_a + X_b)/2 - H (F_a - F_b)/8
// for X = p (F = v), I Omega (F = I Omega x Omega + T), m v (F = R V + f), and for the
// attitude X_j = xi_j = cay^-1(R_a^T R_j) with F_j = g(xi_j, Omega_j) = dcay^-1(-xi_j)
// Omega_j, the rate of the chart at R_a under R' = R hat(Omega) (so xi_a = 0, g_a = Omega_a).
// Hand-derived Jacobian and Hessian (tests: PlannerNlp.*, PlannerHessian.*).
#include <array>

#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/transcription/nlp.hpp"
#include "nlp_detail.hpp"

namespace dmoc::planner {

namespace {

using detail::gyroscopic_hessian;
using detail::gyroscopic_jacobian;

// Row blocks r = 0 (Simpson), 1 (midpoint): X coefficients A[r][j], F coefficients C[r][j]
// (times H) at the segment's knots j = 0 (a), 1 (m), 2 (b).
constexpr double kA[2][3] = {{-1.0, 0.0, 1.0}, {-0.5, 1.0, -0.5}};
constexpr double kC[2][3] = {{1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0}, {1.0 / 8.0, 0.0, -1.0 / 8.0}};
constexpr double kCSum[2] = {1.0, 0.0};

// The chart's kinematics g(xi, Omega) = dcay^-1(-xi) Omega = Omega + xi x Omega / 2 +
// xi (xi . Omega) / 4, and its derivative in xi.
Vector3 chart_rate(const Vector3& xi, const Vector3& Omega) {
  return so3::dcay_inverse(-xi) * Omega;
}
Matrix3 chart_rate_d_xi(const Vector3& xi, const Vector3& Omega) {
  return -0.5 * so3::hat(Omega) +
         0.25 * (xi * Omega.transpose() + xi.dot(Omega) * Matrix3::Identity());
}

// The chart at R_a of knots m and b: xi_j and d xi_j / d delta_a, d xi_j / d delta_j.
// Where it fails (R_a^T R_j a half turn) it is zero, so every block is still written.
struct Chart {
  Vector3 xi[3];
  Matrix3 d_a[3], d_j[3];
};
Status chart_of(const Knot* at[3], bool with_jacobian, Chart& chart) {
  chart.xi[0].setZero();
  for (int j = 1; j < 3; ++j) {
    ReconstructionJacobian J;
    // (10)'s residual at Omega = 0: cay^-1(R_a^T R_j) and its Jacobian.
    const Status status = reconstruction_residual<Cayley>(
        at[0]->R, at[j]->R, Vector3::Zero(), 1.0, chart.xi[j], with_jacobian ? &J : nullptr);
    if (status != Status::ok) {
      for (int i = 1; i < 3; ++i) {
        chart.xi[i].setZero();
        chart.d_a[i].setZero();
        chart.d_j[i].setZero();
      }
      return status;
    }
    if (with_jacobian) {
      chart.d_a[j] = J.d_R_k;
      chart.d_j[j] = J.d_R_next;
    }
  }
  return Status::ok;
}

}  // namespace

Status TrajectoryNlp::write_hermite_simpson_values(const Trajectory& x, std::span<double> c) const {
  const HelicopterParameters& vehicle = problem_.vehicle;
  const Matrix3& I = vehicle.inertia;
  const double H = 2.0 * x.h;
  const Vector3 f = constant_force(vehicle);
  for (int s = 0; s < problem_.N / 2; ++s) {
    const Knot* at[3] = {&x.knots[2 * s], &x.knots[2 * s + 1], &x.knots[2 * s + 2]};
    Chart chart;
    const Status status = chart_of(at, false, chart);
    if (status != Status::ok) return status;
    Vector3 g[3], G[3], F[3];
    for (int j = 0; j < 3; ++j) {
      const int knot = 2 * s + j;
      KnotForces forces;
      evaluate_knot_forces(vehicle, at[j]->u, at[j]->alpha, false, forces);
      g[j] = chart_rate(chart.xi[j], x.Omega[knot]);
      G[j] = (I * x.Omega[knot]).cross(x.Omega[knot]) + forces.torque;
      F[j] = at[j]->R * forces.force;
    }
    for (int r = 0; r < 2; ++r) {
      Vector3 attitude = Vector3::Zero(), position = Vector3::Zero(), rate = Vector3::Zero(),
              velocity = -H * kCSum[r] * f;
      for (int j = 0; j < 3; ++j) {
        const int knot = 2 * s + j;
        const double a = kA[r][j], hc = H * kC[r][j];
        attitude += a * chart.xi[j] - hc * g[j];
        position += a * at[j]->p - hc * x.v[knot];
        rate += a * (I * x.Omega[knot]) - hc * G[j];
        velocity += a * vehicle.m * x.v[knot] - hc * F[j];
      }
      const int row = rows_.row(RowFamily::dynamics, 2 * s + r);
      detail::put3(c, row + kCollocationAttitude, attitude);
      detail::put3(c, row + kCollocationPosition, position);
      detail::put3(c, row + kCollocationRate, rate);
      detail::put3(c, row + kCollocationVelocity, velocity);
    }
  }
  return Status::ok;
}

void TrajectoryNlp::write_hermite_simpson_jacobian(const Trajectory& x, BlockWriter& w,
                                                   Status& status) const {
  const HelicopterParameters& vehicle = problem_.vehicle;
  const VariableLayout& v = variables_;
  const Matrix3& I = vehicle.inertia;
  const double H = 2.0 * x.h, m = vehicle.m;
  const Vector3 f = constant_force(vehicle);
  for (int s = 0; s < problem_.N / 2; ++s) {
    const Knot* at[3] = {&x.knots[2 * s], &x.knots[2 * s + 1], &x.knots[2 * s + 2]};
    Chart chart;
    const Status charted = chart_of(at, true, chart);
    if (charted != Status::ok) status = charted;
    KnotForces forces[3];
    for (int j = 0; j < 3; ++j)
      evaluate_knot_forces(vehicle, at[j]->u, at[j]->alpha, true, forces[j]);
    for (int r = 0; r < 2; ++r) {
      const int row = rows_.row(RowFamily::dynamics, 2 * s + r);
      const int attitude = row + kCollocationAttitude, position = row + kCollocationPosition;
      const int rate = row + kCollocationRate, velocity = row + kCollocationVelocity;
      // Attitude: delta_a collects the chart of m and b.
      Matrix3 d_delta_a = Matrix3::Zero();
      Vector3 d_h = Vector3::Zero();
      for (int j = 0; j < 3; ++j) {
        const int knot = 2 * s + j;
        const double hc = H * kC[r][j];
        const Vector3& Omega = x.Omega[knot];
        d_h -= 2.0 * kC[r][j] * chart_rate(chart.xi[j], Omega);
        if (j == 0) {
          w.diagonal(attitude, v.Omega(knot), -hc, 3);
          continue;
        }
        const Matrix3 d_xi =
            kA[r][j] * Matrix3::Identity() - hc * chart_rate_d_xi(chart.xi[j], Omega);
        d_delta_a += d_xi * chart.d_a[j];
        w.block(attitude, v.delta(knot), Matrix3(d_xi * chart.d_j[j]));
        w.block(attitude, v.Omega(knot), Matrix3(-hc * so3::dcay_inverse(-chart.xi[j])));
      }
      w.block(attitude, v.delta(2 * s), d_delta_a);
      w.block(attitude, v.h(), d_h);
      // Position, rate, velocity: linear in X_j, F_j.
      Vector3 position_h = Vector3::Zero(), rate_h = Vector3::Zero(),
              velocity_h = -2.0 * kCSum[r] * f;
      for (int j = 0; j < 3; ++j) {
        const int knot = 2 * s + j;
        const double a = kA[r][j], hc = H * kC[r][j], c2 = 2.0 * kC[r][j];
        const Vector3& Omega = x.Omega[knot];
        const Matrix3& R = at[j]->R;
        if (a != 0.0) w.diagonal(position, v.p(knot), a, 3);
        w.diagonal(position, v.v(knot), -hc, 3);
        position_h -= c2 * x.v[knot];
        w.block(rate, v.Omega(knot), Matrix3(a * I - hc * gyroscopic_jacobian(I, Omega)));
        w.block(rate, v.u(knot), Matrix32(-hc * forces[j].torque_d_u));
        w.block(rate, v.alpha(knot), Matrix32(-hc * forces[j].torque_d_alpha));
        rate_h -= c2 * ((I * Omega).cross(Omega) + forces[j].torque);
        w.diagonal(velocity, v.v(knot), a * m, 3);
        w.block(velocity, v.delta(knot), Matrix3(hc * R * so3::hat(forces[j].force)));
        w.block(velocity, v.u(knot), Matrix32(-hc * R * forces[j].force_d_u));
        w.block(velocity, v.alpha(knot), Matrix32(-hc * R * forces[j].force_d_alpha));
        velocity_h -= c2 * R * forces[j].force;
      }
      w.block(position, v.h(), position_h);
      w.block(rate, v.h(), rate_h);
      w.block(velocity, v.h(), velocity_h);
    }
  }
}

void TrajectoryNlp::write_hermite_simpson_hessian(const Trajectory& x, std::span<const double> y,
                                                  BlockWriter& w) const {
  const HelicopterParameters& vehicle = problem_.vehicle;
  const VariableLayout& v = variables_;
  const Matrix3& I = vehicle.inertia;
  const double h = x.h, H = 2.0 * h;
  const int column_h = v.h();
  auto y3 = [&](int row) { return Vector3(y[row], y[row + 1], y[row + 2]); };
  RotationHessian r;
  TranslationHessian t;
  for (int s = 0; s < problem_.N / 2; ++s) {
    const Knot* at[3] = {&x.knots[2 * s], &x.knots[2 * s + 1], &x.knots[2 * s + 2]};
    Chart chart;
    chart_of(at, true, chart);  // a failure is the Jacobian's to report
    // Per knot j: kappa_j = sum_r A[r][j] mu_r multiplies xi_j; l_j = sum_r C[r][j] mu_r
    // multiplies -H F_j (per part).
    Vector3 kappa[3], l_attitude[3], l_position[3], l_rate[3], l_velocity[3];
    for (int j = 0; j < 3; ++j) {
      kappa[j] = l_attitude[j] = l_position[j] = l_rate[j] = l_velocity[j] = Vector3::Zero();
      for (int row_block = 0; row_block < 2; ++row_block) {
        const int row = rows_.row(RowFamily::dynamics, 2 * s + row_block);
        const double a = kA[row_block][j], c = kC[row_block][j];
        kappa[j] += a * y3(row + kCollocationAttitude);
        l_attitude[j] += c * y3(row + kCollocationAttitude);
        l_position[j] += c * y3(row + kCollocationPosition);
        l_rate[j] += c * y3(row + kCollocationRate);
        l_velocity[j] += c * y3(row + kCollocationVelocity);
      }
    }
    const int a = 2 * s;
    w.symmetric(v.Omega(a), column_h, Vector3(-2.0 * l_attitude[0]));  // g_a = Omega_a
    for (int j = 1; j < 3; ++j) {
      const int knot = 2 * s + j;
      const Vector3& xi = chart.xi[j];
      const Vector3& Omega = x.Omega[knot];
      const Vector3& lambda = l_attitude[j];
      // kappa_j . xi_j - H lambda . g(xi_j, Omega_j), xi_j = xi(delta_a, delta_j).
      const Matrix3 g_xi = chart_rate_d_xi(xi, Omega);
      const Vector3 w_xi = g_xi.transpose() * lambda;
      const ReconstructionHessian c =
          reconstruction_hessian(at[0]->R.transpose() * at[j]->R, Vector3(kappa[j] - H * w_xi));
      const Matrix3 xi_xi = -H * 0.25 * (lambda * Omega.transpose() + Omega * lambda.transpose());
      const Matrix3& Ja = chart.d_a[j];
      const Matrix3& Jj = chart.d_j[j];
      w.symmetric(v.delta(a), v.delta(a), Matrix3(c.d_aa + Ja.transpose() * xi_xi * Ja));
      w.symmetric(v.delta(a), v.delta(knot), Matrix3(c.d_ab + Ja.transpose() * xi_xi * Jj));
      w.symmetric(v.delta(knot), v.delta(knot), Matrix3(c.d_bb + Jj.transpose() * xi_xi * Jj));
      // (Omega_j, xi): d/dxi of dcay^-1(-xi)^T lambda.
      const Matrix3 Omega_xi =
          -H * (0.5 * so3::hat(lambda) +
                0.25 * (xi * lambda.transpose() + lambda.dot(xi) * Matrix3::Identity()));
      w.symmetric(v.delta(a), v.Omega(knot), Matrix3(Ja.transpose() * Omega_xi.transpose()));
      w.symmetric(v.delta(knot), v.Omega(knot), Matrix3(Jj.transpose() * Omega_xi.transpose()));
      w.symmetric(v.delta(a), column_h, Vector3(-2.0 * Ja.transpose() * w_xi));
      w.symmetric(v.delta(knot), column_h, Vector3(-2.0 * Jj.transpose() * w_xi));
      w.symmetric(v.Omega(knot), column_h,
                  Vector3(-2.0 * so3::dcay_inverse(-xi).transpose() * lambda));
    }
    for (int j = 0; j < 3; ++j) {
      const int knot = 2 * s + j;
      const Knot& point = *at[j];
      const Vector3& Omega = x.Omega[knot];
      w.symmetric(v.v(knot), column_h, Vector3(-2.0 * l_position[j]));
      w.symmetric(v.Omega(knot), v.Omega(knot), Matrix3(-H * gyroscopic_hessian(I, l_rate[j])));
      w.symmetric(v.Omega(knot), column_h,
                  Vector3(-2.0 * gyroscopic_jacobian(I, Omega).transpose() * l_rate[j]));
      KnotForces forces;
      evaluate_knot_forces(vehicle, point.u, point.alpha, true, forces);
      r.d_control_control[j] = -H * torque_hessian(vehicle, point.u, point.alpha, l_rate[j]);
      r.d_control_h[j].head<2>() = -2.0 * forces.torque_d_u.transpose() * l_rate[j];
      r.d_control_h[j].tail<2>() = -2.0 * forces.torque_d_alpha.transpose() * l_rate[j];
      world_force_hessian(point, forces, l_velocity[j], -2.0, h, t.d_knot_knot[j], t.d_knot_h[j]);
      detail::write_knot_dynamics_hessian(w, v, knot, r, t, j);
    }
  }
}

}  // namespace dmoc::planner
