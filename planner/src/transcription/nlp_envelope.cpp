// The flight envelope's cost term (problem.hpp, FlightEnvelope): weight sum max(0, e)^2
// over each limit's excess e, with its gradient and Hessian. Its blocks are written
// whenever a limit is set (zeros inside the envelope), so the pattern is fixed.
#include <cmath>

#include "nlp_detail.hpp"

namespace dmoc::planner::detail {

namespace {

// The excess e of one limit at one knot or segment, its gradient and Hessian over the
// variables it depends on (Omega_k; p_k, p_{k+1}, h; or delta_k).
struct RateExcess {
  double e;
  Vector3 d_Omega;
  double d2_scale;  // Hessian: d2_scale I
};
RateExcess rate_excess(const Vector3& Omega, double Omega_max) {
  const double s = 1.0 / (Omega_max * Omega_max);
  return {s * Omega.squaredNorm() - 1.0, 2.0 * s * Omega, 2.0 * s};
}

// e = |d|^2 / (v h)^2 - 1, d = p_{k+1} - p_k.
struct SpeedExcess {
  double e;
  Vector3 d_next;  // d_p_k = -d_next
  double d_h;
  double pp;       // Hessian in (p_{k+1}, p_{k+1}): pp I (and -pp I, pp I for p_k)
  Vector3 next_h;  // (p_{k+1}, h) block; (p_k, h) is its negative
  double hh;
};
SpeedExcess speed_excess(const Vector3& d, double h, double v) {
  const double s = 1.0 / (v * v * h * h), d2 = d.squaredNorm();
  return {s * d2 - 1.0, Vector3(2.0 * s * d),      -2.0 * s * d2 / h,
          2.0 * s,      Vector3(-4.0 * s * d / h), 6.0 * s * d2 / (h * h)};
}

// e = (cos tilt_max - R(2,2)) / (1 - cos tilt_max); R(2,2) = e3 . R e3, as the tilt row.
struct TiltExcess {
  double e;
  Vector3 d_delta;
  Matrix3 d2_delta;
};
TiltExcess tilt_excess(const Matrix3& R, double tilt_max) {
  const double c = std::cos(tilt_max), s = 1.0 / (1.0 - c);
  const Vector3 mu = R.transpose() * kE3;
  return {s * (c - R(2, 2)), Vector3(-s * kE3.cross(mu)),
          Matrix3(-s * rotated_vector_hessian(mu, kE3))};
}

double positive(double e) {
  return e > 0.0 ? e : 0.0;
}

}  // namespace

double envelope_cost(const ProblemDefinition& P, const Trajectory& x) {
  const FlightEnvelope& envelope = P.envelope;
  double sum = 0.0;
  for (int k = 0; k < P.N; ++k) {
    if (envelope.Omega_max > 0.0)
      sum += std::pow(positive(rate_excess(x.Omega[k], envelope.Omega_max).e), 2);
    if (envelope.speed_max > 0.0) {
      const Vector3 d = x.knots[k + 1].p - x.knots[k].p;
      sum += std::pow(positive(speed_excess(d, x.h, envelope.speed_max).e), 2);
    }
  }
  if (envelope.tilt_max > 0.0)
    for (int k = 0; k <= P.N; ++k)
      sum += std::pow(positive(tilt_excess(x.knots[k].R, envelope.tilt_max).e), 2);
  return envelope.weight * sum;
}

void add_envelope_gradient(const ProblemDefinition& P, const VariableLayout& v, const Trajectory& x,
                           std::span<double> gradient) {
  const FlightEnvelope& envelope = P.envelope;
  auto add = [&](int offset, const Vector3& g) {
    for (int i = 0; i < 3; ++i)
      gradient[offset + i] += g[i];
  };
  for (int k = 0; k < P.N; ++k) {
    if (envelope.Omega_max > 0.0) {
      const RateExcess r = rate_excess(x.Omega[k], envelope.Omega_max);
      if (r.e > 0.0) add(v.Omega(k), Vector3(2.0 * envelope.weight * r.e * r.d_Omega));
    }
    if (envelope.speed_max > 0.0) {
      const SpeedExcess s = speed_excess(x.knots[k + 1].p - x.knots[k].p, x.h, envelope.speed_max);
      if (s.e > 0.0) {
        const double c = 2.0 * envelope.weight * s.e;
        add(v.p(k + 1), Vector3(c * s.d_next));
        add(v.p(k), Vector3(-c * s.d_next));
        gradient[v.h()] += c * s.d_h;
      }
    }
  }
  if (envelope.tilt_max > 0.0) {
    for (int k = 0; k <= P.N; ++k) {
      const TiltExcess t = tilt_excess(x.knots[k].R, envelope.tilt_max);
      if (t.e > 0.0) add(v.delta(k), Vector3(2.0 * envelope.weight * t.e * t.d_delta));
    }
  }
}

// sigma weight (2 grad e grad e^T + 2 e hess e) where e > 0; zero blocks elsewhere.
void write_envelope_hessian(const ProblemDefinition& P, const VariableLayout& v,
                            const Trajectory& x, double sigma, BlockWriter& w) {
  const FlightEnvelope& envelope = P.envelope;
  const double c = 2.0 * sigma * envelope.weight;
  const Matrix3 I = Matrix3::Identity();
  for (int k = 0; k < P.N; ++k) {
    if (envelope.Omega_max > 0.0) {
      const RateExcess r = rate_excess(x.Omega[k], envelope.Omega_max);
      const bool on = r.e > 0.0;
      w.symmetric(v.Omega(k), v.Omega(k),
                  on ? Matrix3(c * (r.d_Omega * r.d_Omega.transpose() + r.e * r.d2_scale * I))
                     : Matrix3::Zero());
    }
    if (envelope.speed_max > 0.0) {
      const SpeedExcess s = speed_excess(x.knots[k + 1].p - x.knots[k].p, x.h, envelope.speed_max);
      const double a = s.e > 0.0 ? c : 0.0;
      const Matrix3 nn = a * (s.d_next * s.d_next.transpose() + s.e * s.pp * I);
      const Vector3 nh = a * (s.d_next * s.d_h + s.e * s.next_h);
      w.symmetric(v.p(k + 1), v.p(k + 1), nn);
      w.symmetric(v.p(k), v.p(k), nn);
      w.symmetric(v.p(k), v.p(k + 1), Matrix3(-nn));
      w.symmetric(v.p(k + 1), v.h(), nh);
      w.symmetric(v.p(k), v.h(), Vector3(-nh));
      w.symmetric(v.h(), v.h(), Eigen::Matrix<double, 1, 1>(a * (s.d_h * s.d_h + s.e * s.hh)));
    }
  }
  if (envelope.tilt_max > 0.0) {
    for (int k = 0; k <= P.N; ++k) {
      const TiltExcess t = tilt_excess(x.knots[k].R, envelope.tilt_max);
      const bool on = t.e > 0.0;
      w.symmetric(v.delta(k), v.delta(k),
                  on ? Matrix3(c * (t.d_delta * t.d_delta.transpose() + t.e * t.d2_delta))
                     : Matrix3::Zero());
    }
  }
}

}  // namespace dmoc::planner::detail
