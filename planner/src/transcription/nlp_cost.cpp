// The cost of problem (18) (problem.hpp, CostWeights): value, gradient and Hessian.
//   effort      h sum_k c_k w_u |u_k|^2 (trapezoid weights c_k; Hermite-Simpson: Simpson's
//               1/3, 4/3, 2/3, ..., 4/3, 1/3, the quadrature of its dynamics)
//   smoothness  w_alpha sum_k |alpha_{k+1} - alpha_k|^2 / h, w_du sum_k |u_{k+1} - u_k|^2 / h
//   time        w_T N h
//   rates       w_Omega h sum_k |Omega_k|^2
//   sideslip    w_sideslip h sum_k s_k^2,  s_k = e2 . R_k^T (p_{k+1} - p_k) / h, the body-lateral
//               velocity of segment k: zero when the nose points along the flight path.
//   reference   a path to stay near (nlp_reference.cpp)
//   envelope    the vehicle's limits as a penalty, zero inside them (nlp_envelope.cpp)
#include <cmath>

#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/transcription/nlp.hpp"
#include "nlp_detail.hpp"

namespace dmoc::planner {

namespace {

const Vector3 kE2 = Vector3::UnitY();

using detail::quadrature_weight;

// f = e2 . R^T d = mu^T cay(delta) e2 (mu = R^T d, d = p_{k+1} - p_k) and its derivatives.
struct Sideslip {
  double f;
  Vector3 d_delta;  // e2 x mu
  Vector3 d_next;   // R e2 (d_p_k = -d_next)
};
Sideslip sideslip(const Knot& a, const Knot& b) {
  const Vector3 mu = a.R.transpose() * (b.p - a.p);
  return {mu.dot(kE2), kE2.cross(mu), a.R * kE2};
}

}  // namespace

double TrajectoryNlp::cost(const Trajectory& x) const {
  const ProfileScope timed(profile_, ProfileCategory::cost);
  const CostWeights& w = problem_.weights;
  const int N = problem_.N;
  double effort = 0.0, smoothness = 0.0, control_rate = 0.0, rates = 0.0, slip = 0.0;
  for (int k = 0; k <= N; ++k)
    effort += quadrature_weight(k, N, problem_.transcription) * x.knots[k].u.squaredNorm();
  for (int k = 0; k < N; ++k) {
    smoothness += (x.knots[k + 1].alpha - x.knots[k].alpha).squaredNorm();
    control_rate += (x.knots[k + 1].u - x.knots[k].u).squaredNorm();
    rates += x.Omega[k].squaredNorm();
    if (w.w_sideslip > 0.0) slip += std::pow(sideslip(x.knots[k], x.knots[k + 1]).f, 2);
  }
  const double value =
      x.h * (w.w_u * effort + w.w_Omega * rates) +
      (w.w_alpha * smoothness + w.w_du * control_rate + w.w_sideslip * slip) / x.h +
      w.w_T * N * x.h;
  const double shaped =
      problem_.envelope.any() ? value + detail::envelope_cost(problem_, x) : value;
  return problem_.reference.any() ? shaped + detail::reference_cost(problem_, x) : shaped;
}

void TrajectoryNlp::cost_gradient(const Trajectory& x, std::span<double> gradient) const {
  const ProfileScope timed(profile_, ProfileCategory::cost);
  const CostWeights& w = problem_.weights;
  const VariableLayout& v = variables_;
  const int N = problem_.N;
  const double h = x.h;
  std::fill(gradient.begin(), gradient.end(), 0.0);
  auto add = [&](int offset, const auto& g) {
    for (int i = 0; i < g.size(); ++i)
      gradient[offset + i] += g[i];
  };
  double effort = 0.0, smoothness = 0.0, control_rate = 0.0, rates = 0.0, slip = 0.0;
  for (int k = 0; k <= N; ++k) {
    const double c = quadrature_weight(k, N, problem_.transcription);
    effort += c * x.knots[k].u.squaredNorm();
    add(v.u(k), Vector2(2.0 * h * c * w.w_u * x.knots[k].u));
  }
  for (int k = 0; k < N; ++k) {
    const Vector2 difference = x.knots[k + 1].alpha - x.knots[k].alpha;
    smoothness += difference.squaredNorm();
    add(v.alpha(k + 1), Vector2(2.0 * w.w_alpha * difference / h));
    add(v.alpha(k), Vector2(-2.0 * w.w_alpha * difference / h));
    const Vector2 du = x.knots[k + 1].u - x.knots[k].u;
    control_rate += du.squaredNorm();
    add(v.u(k + 1), Vector2(2.0 * w.w_du * du / h));
    add(v.u(k), Vector2(-2.0 * w.w_du * du / h));
    rates += x.Omega[k].squaredNorm();
    add(v.Omega(k), Vector3(2.0 * h * w.w_Omega * x.Omega[k]));
    if (w.w_sideslip > 0.0) {
      const Sideslip s = sideslip(x.knots[k], x.knots[k + 1]);
      slip += s.f * s.f;
      const double scale = 2.0 * w.w_sideslip * s.f / h;
      add(v.delta(k), Vector3(scale * s.d_delta));
      add(v.p(k + 1), Vector3(scale * s.d_next));
      add(v.p(k), Vector3(-scale * s.d_next));
    }
  }
  gradient[v.h()] =
      w.w_u * effort + w.w_Omega * rates -
      (w.w_alpha * smoothness + w.w_du * control_rate + w.w_sideslip * slip) / (h * h) + w.w_T * N;
  if (problem_.envelope.any()) detail::add_envelope_gradient(problem_, v, x, gradient);
  if (problem_.reference.any()) detail::add_reference_gradient(problem_, v, x, gradient);
}

void TrajectoryNlp::write_cost_hessian(const Trajectory& x, double sigma, BlockWriter& w) const {
  const CostWeights& weights = problem_.weights;
  const VariableLayout& v = variables_;
  const int N = problem_.N;
  const double h = x.h;
  const int H = v.h();
  const Eigen::Matrix2d I2 = Eigen::Matrix2d::Identity();
  // Effort h c_k w_u |u_k|^2.
  for (int k = 0; k <= N; ++k) {
    const double c = quadrature_weight(k, N, problem_.transcription);
    w.symmetric(v.u(k), v.u(k), (2.0 * sigma * h * c * weights.w_u) * I2);
    w.symmetric(v.u(k), H, (2.0 * sigma * c * weights.w_u) * x.knots[k].u);
  }
  // Differences weight |z_{k+1} - z_k|^2 / h of z = alpha (and z = u when w_du > 0).
  double h_h = 0.0;
  auto difference_terms = [&](int (VariableLayout::*offset)(int) const, double weight,
                              const Vector2& difference, int k) {
    const double a = 2.0 * sigma * weight / h;
    w.symmetric((v.*offset)(k), (v.*offset)(k), a * I2);
    w.symmetric((v.*offset)(k + 1), (v.*offset)(k + 1), a * I2);
    w.symmetric((v.*offset)(k), (v.*offset)(k + 1), -a * I2);
    const Vector2 g = (2.0 * sigma * weight / (h * h)) * difference;
    w.symmetric((v.*offset)(k + 1), H, -g);
    w.symmetric((v.*offset)(k), H, g);
    h_h += 2.0 * sigma * weight * difference.squaredNorm() / (h * h * h);
  };
  for (int k = 0; k < N; ++k) {
    difference_terms(&VariableLayout::alpha, weights.w_alpha,
                     x.knots[k + 1].alpha - x.knots[k].alpha, k);
    if (weights.w_du > 0.0)
      difference_terms(&VariableLayout::u, weights.w_du, x.knots[k + 1].u - x.knots[k].u, k);
  }
  // Rate damping w_Omega h |Omega_k|^2 (blocks written even when w_Omega = 0: fixed pattern).
  for (int k = 0; k < N; ++k) {
    w.symmetric(v.Omega(k), v.Omega(k), (2.0 * sigma * h * weights.w_Omega) * Matrix3::Identity());
    w.symmetric(v.Omega(k), H, (2.0 * sigma * weights.w_Omega) * x.Omega[k]);
  }
  // Sideslip w f^2 / h: (2 w / h) (grad f grad f^T + f hess f), h column -(2 w f / h^2) grad f.
  if (weights.w_sideslip > 0.0) {
    const double c = 2.0 * sigma * weights.w_sideslip;
    for (int k = 0; k < N; ++k) {
      const Knot& a = x.knots[k];
      const Sideslip s = sideslip(a, x.knots[k + 1]);
      const Vector3 mu = a.R.transpose() * (x.knots[k + 1].p - a.p);
      const Matrix3 cross = so3::hat(kE2) * a.R.transpose();  // d(e2 x mu)/d(p_{k+1})
      const Matrix3 dd =
          (c / h) * (s.d_delta * s.d_delta.transpose() + s.f * rotated_vector_hessian(mu, kE2));
      const Matrix3 dn = (c / h) * (s.d_delta * s.d_next.transpose() + s.f * cross);
      const Matrix3 nn = (c / h) * (s.d_next * s.d_next.transpose());
      w.symmetric(v.delta(k), v.delta(k), dd);
      w.symmetric(v.delta(k), v.p(k + 1), dn);
      w.symmetric(v.delta(k), v.p(k), Matrix3(-dn));
      w.symmetric(v.p(k + 1), v.p(k + 1), nn);
      w.symmetric(v.p(k), v.p(k), nn);
      w.symmetric(v.p(k), v.p(k + 1), Matrix3(-nn));
      const double g = -c * s.f / (h * h);
      w.symmetric(v.delta(k), H, Vector3(g * s.d_delta));
      w.symmetric(v.p(k + 1), H, Vector3(g * s.d_next));
      w.symmetric(v.p(k), H, Vector3(-g * s.d_next));
      h_h += c * s.f * s.f / (h * h * h);
    }
  }
  w.symmetric(H, H, Eigen::Matrix<double, 1, 1>(h_h));
  if (problem_.envelope.any()) detail::write_envelope_hessian(problem_, v, x, sigma, w);
  if (problem_.reference.any()) detail::write_reference_hessian(problem_, v, x, sigma, w);
}

}  // namespace dmoc::planner
