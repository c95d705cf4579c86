#include "dmoc/planner/problem/trajectory_sampling.hpp"

#include <algorithm>
#include <cmath>

#include "dmoc/core/forward_simulation.hpp"

namespace dmoc::planner {

namespace {

// Segment index and fraction of time t on x's grid.
std::pair<int, double> locate(const Trajectory& x, double t) {
  const double position = std::clamp(t / x.h, 0.0, static_cast<double>(x.N));
  const int k = std::min(static_cast<int>(std::floor(position)), x.N - 1);
  return {k, position - k};
}

}  // namespace

Knot sample(const Trajectory& x, double t) {
  const auto [k, s] = locate(x, t);
  const Knot& a = x.knots[k];
  const Knot& b = x.knots[k + 1];
  Knot out;
  out.R = so3::interpolate(a.R, b.R, s);
  // p by cubic Hermite interpolation with central-difference tangents, so that the
  // second differences of (17) keep the curvature of the coarse path.
  const Vector3 tangent_a = k > 0 ? Vector3(0.5 * (b.p - x.knots[k - 1].p)) : Vector3(b.p - a.p);
  const Vector3 tangent_b =
      k + 2 <= x.N ? Vector3(0.5 * (x.knots[k + 2].p - a.p)) : Vector3(b.p - a.p);
  const double s2 = s * s, s3 = s2 * s;
  out.p = (2 * s3 - 3 * s2 + 1) * a.p + (s3 - 2 * s2 + s) * tangent_a + (-2 * s3 + 3 * s2) * b.p +
          (s3 - s2) * tangent_b;
  out.u = (1.0 - s) * a.u + s * b.u;
  out.alpha = (1.0 - s) * a.alpha + s * b.alpha;
  return out;
}

ContinuousState state_at(const HelicopterParameters& vehicle, const Trajectory& x, double t) {
  const auto [k, s] = locate(x, t);
  const Knot now = sample(x, t);
  if (x.knot_velocities()) {  // collocation: linear between the knots' velocities
    ContinuousState state;
    state.R = now.R;
    state.p = now.p;
    state.v = (1.0 - s) * x.v[k] + s * x.v[k + 1];
    state.Omega = (1.0 - s) * x.Omega[k] + s * x.Omega[k + 1];
    return state;
  }
  const SegmentVelocities ends =
      x.transcription == Transcription::exponential_dmoc
          ? segment_velocities<Exponential>(vehicle, x.knots[k], x.knots[k + 1], x.Omega[k], x.h)
          : segment_velocities<Cayley>(vehicle, x.knots[k], x.knots[k + 1], x.Omega[k], x.h);
  ContinuousState state;
  state.R = now.R;
  state.p = now.p;
  state.v = (1.0 - s) * ends.v_start + s * ends.v_end;
  state.Omega = (1.0 - s) * ends.Omega_start + s * ends.Omega_end;
  return state;
}

void resample(const Trajectory& x, double t_start, double duration, int N_new, Trajectory& to) {
  to.N = N_new;
  to.h = duration / N_new;
  for (int j = 0; j <= N_new; ++j)
    to.knots[j] = sample(x, t_start + j * to.h);
  to.transcription = x.transcription;
  if (x.knot_velocities()) {
    for (int j = 0; j <= N_new; ++j) {
      const auto [k, s] = locate(x, t_start + j * to.h);
      to.Omega[j] = (1.0 - s) * x.Omega[k] + s * x.Omega[k + 1];
      to.v[j] = (1.0 - s) * x.v[k] + s * x.v[k + 1];
    }
    return;
  }
  for (int j = 0; j < N_new; ++j) {
    const Matrix3 Q = to.knots[j].R.transpose() * to.knots[j + 1].R;  // (10) exactly
    to.Omega[j] =
        (x.transcription == Transcription::exponential_dmoc ? so3::log(Q) : so3::cay_inverse(Q)) /
        to.h;
  }
}

}  // namespace dmoc::planner
