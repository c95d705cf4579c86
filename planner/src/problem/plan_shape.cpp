#include "dmoc/planner/problem/plan_shape.hpp"

#include <algorithm>
#include <cmath>

namespace dmoc::planner {

namespace {

// Fraction of the differences d_k = z_{k+1} - z_k (k = 1..N-2) whose neighbours on both
// sides have the other sign: a zig-zag over four knots, which a control smooth over the
// knot spacing never makes (its extrema are single sign changes). Steps below `floor`
// count as no sign.
template <class Value>
double alternation(const Trajectory& x, Value value, double floor) {
  if (x.N < 3) return 0.0;
  auto sign = [&](int k) {
    const double d = value(x.knots[k + 1]) - value(x.knots[k]);
    return std::abs(d) <= floor ? 0 : (d > 0.0 ? 1 : -1);
  };
  int count = 0;
  for (int k = 1; k + 1 < x.N; ++k) {
    const int s = sign(k);
    if (s != 0 && sign(k - 1) == -s && sign(k + 1) == -s) ++count;
  }
  return static_cast<double>(count) / (x.N - 2);
}

}  // namespace

PlanShape plan_shape(const HelicopterParameters& vehicle, const Trajectory& x) {
  PlanShape shape;
  if (x.N < 1 || x.N > x.capacity() || !(x.h > 0.0)) return shape;
  const ControlBounds& bounds = vehicle.bounds;
  int at_bound = 0;
  for (int k = 0; k <= x.N; ++k) {
    const Knot& knot = x.knots[k];
    shape.max_tilt = std::max(shape.max_tilt, std::acos(std::clamp(knot.R(2, 2), -1.0, 1.0)));
    if (std::abs(knot.u.y()) >= 0.99 * bounds.u_psi_max) ++at_bound;
    if (k < x.N) {
      const Vector3 d = knot.R.transpose() * (x.knots[k + 1].p - knot.p);
      shape.max_sideslip = std::max(shape.max_sideslip, std::abs(d.y()) / x.h);
      shape.max_speed = std::max(shape.max_speed, d.norm() / x.h);
      shape.max_rate = std::max(shape.max_rate, x.Omega[k].norm());
    }
  }
  shape.u_psi_at_bound = static_cast<double>(at_bound) / (x.N + 1);
  shape.u_psi_alternation = alternation(
      x, [](const Knot& k) { return k.u.y(); }, 1e-3 * bounds.u_psi_max);
  shape.alpha_r_alternation = alternation(
      x, [](const Knot& k) { return k.alpha.y(); }, 1e-3 * bounds.alpha_r_max);
  return shape;
}

}  // namespace dmoc::planner
