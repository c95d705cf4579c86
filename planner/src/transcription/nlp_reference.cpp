// The path reference's cost terms (problem.hpp, PathReference): positions
// weight h sum c_k |p_k - p_ref,k|^2 and headings heading_weight h sum c_k s_k^2,
// s_k = r_k . R_k e1 with r_k = (-sin psi_k, cos psi_k, 0); value, gradient and Hessian.
#include <cmath>

#include "nlp_detail.hpp"

namespace dmoc::planner::detail {

namespace {

const Vector3 kE1 = Vector3::UnitX();

// s = mu . cay(delta) e1 at 0 with mu = R^T r: its gradient e1 x mu and Hessian in delta.
struct Across {
  double s;
  Vector3 d_delta;
  Vector3 mu;
};
Across across(const Matrix3& R, double yaw) {
  const Vector3 mu = R.transpose() * Vector3(-std::sin(yaw), std::cos(yaw), 0.0);
  return {mu.dot(kE1), kE1.cross(mu), mu};
}

}  // namespace

double reference_cost(const ProblemDefinition& P, const Trajectory& x) {
  const PathReference& r = P.reference;
  double off = 0.0, turned = 0.0;
  for (int k = 0; k <= P.N; ++k) {
    const double c = quadrature_weight(k, P.N, P.transcription);
    if (r.enabled()) off += c * (x.knots[k].p - r.p[k]).squaredNorm();
    if (r.heading_enabled()) turned += c * std::pow(across(x.knots[k].R, r.yaw[k]).s, 2);
  }
  return x.h * (r.weight * off + r.heading_weight * turned);
}

void add_reference_gradient(const ProblemDefinition& P, const VariableLayout& v,
                            const Trajectory& x, std::span<double> gradient) {
  const PathReference& r = P.reference;
  auto add = [&](int offset, const Vector3& g) {
    for (int i = 0; i < 3; ++i)
      gradient[offset + i] += g[i];
  };
  double off = 0.0, turned = 0.0;
  for (int k = 0; k <= P.N; ++k) {
    const double c = quadrature_weight(k, P.N, P.transcription);
    if (r.enabled()) {
      const Vector3 d = x.knots[k].p - r.p[k];
      off += c * d.squaredNorm();
      add(v.p(k), Vector3(2.0 * x.h * c * r.weight * d));
    }
    if (r.heading_enabled()) {
      const Across a = across(x.knots[k].R, r.yaw[k]);
      turned += c * a.s * a.s;
      add(v.delta(k), Vector3(2.0 * x.h * c * r.heading_weight * a.s * a.d_delta));
    }
  }
  gradient[v.h()] += r.weight * off + r.heading_weight * turned;
}

void write_reference_hessian(const ProblemDefinition& P, const VariableLayout& v,
                             const Trajectory& x, double sigma, BlockWriter& w) {
  const PathReference& r = P.reference;
  const int H = v.h();
  for (int k = 0; k <= P.N; ++k) {
    const double c = 2.0 * sigma * quadrature_weight(k, P.N, P.transcription);
    if (r.enabled()) {
      w.symmetric(v.p(k), v.p(k), Matrix3((c * r.weight * x.h) * Matrix3::Identity()));
      w.symmetric(v.p(k), H, Vector3((c * r.weight) * (x.knots[k].p - r.p[k])));
    }
    if (r.heading_enabled()) {
      const Across a = across(x.knots[k].R, r.yaw[k]);
      const double b = c * r.heading_weight;
      w.symmetric(v.delta(k), v.delta(k),
                  Matrix3((b * x.h) * (a.d_delta * a.d_delta.transpose() +
                                       a.s * rotated_vector_hessian(a.mu, kE1))));
      w.symmetric(v.delta(k), H, Vector3((b * a.s) * a.d_delta));
    }
  }
}

}  // namespace dmoc::planner::detail
