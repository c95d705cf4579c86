#include "dmoc/planner/verify/defect_check.hpp"

#include <algorithm>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/core/option_check.hpp"

namespace dmoc::planner {

std::string DefectCheckOptions::validate() const {
  return OptionCheck("DefectCheckOptions")
      .range("dt", dt, 1e-6, 1.0)
      .above("position_tolerance", position_tolerance, 0.0)
      .above("attitude_tolerance", attitude_tolerance, 0.0)
      .message();
}

namespace {

// The controls as the vehicle applies them over segment k, at fraction s of it: linear
// from knot k to knot k + 1; for Hermite-Simpson, the quadratic through the start,
// midpoint and end of the enclosing segment of 2h.
ControlInput applied_controls(const Trajectory& x, int k, double s) {
  ControlInput c;
  if (x.transcription == Transcription::hermite_simpson) {
    const int first = k - k % 2;
    const double t = 0.5 * (k % 2 + s);
    const double w[3] = {2.0 * (t - 0.5) * (t - 1.0), -4.0 * t * (t - 1.0), 2.0 * t * (t - 0.5)};
    c.u.setZero();
    c.alpha.setZero();
    for (int j = 0; j < 3; ++j) {
      c.u += w[j] * x.knots[first + j].u;
      c.alpha += w[j] * x.knots[first + j].alpha;
    }
    return c;
  }
  c.u = (1.0 - s) * x.knots[k].u + s * x.knots[k + 1].u;
  c.alpha = (1.0 - s) * x.knots[k].alpha + s * x.knots[k + 1].alpha;
  return c;
}

// Segment k flown by RK4 in `substeps` steps of dt with the applied controls (the
// external force is the model's, in vehicle.external_force).
Status fly_segment(const HelicopterParameters& vehicle, const Trajectory& x, int k, int substeps,
                   double dt, ContinuousState& state, int& steps) {
  for (int i = 0; i < substeps; ++i) {
    const double s0 = static_cast<double>(i) / substeps, s1 = static_cast<double>(i + 1) / substeps;
    const Status stepped = rk4_step(vehicle, state, applied_controls(x, k, s0),
                                    applied_controls(x, k, 0.5 * (s0 + s1)),
                                    applied_controls(x, k, s1), dt, true, state);
    ++steps;
    if (stepped != Status::ok) return stepped;
  }
  return Status::ok;
}

// Segment k flown from knot a with velocities (v, Omega), compared with knot b and the
// velocities (v_end, Omega_end) there; false (result.status set) when it cannot be.
bool record_segment(const HelicopterParameters& vehicle, const Trajectory& x, const Vector3& v,
                    const Vector3& Omega, const Vector3& v_end, const Vector3& Omega_end, int k,
                    int substeps, double dt, DefectCheckResult& result) {
  const Knot& a = x.knots[k];
  const Knot& b = x.knots[k + 1];
  ContinuousState state;
  state.R = a.R;
  state.p = a.p;
  state.v = v;
  state.Omega = Omega;
  const Status flown = fly_segment(vehicle, x, k, substeps, dt, state, result.steps);
  if (flown != Status::ok) {
    result.status = flown;
    return false;
  }
  const double position = (state.p - b.p).norm();
  const double attitude = so3::angle_between(state.R, b.R);
  const double velocity = (state.v - v_end).norm();
  const double rate = (state.Omega - Omega_end).norm();
  if (!std::isfinite(position + attitude + velocity + rate)) {
    result.status = Status::non_finite_result;
    return false;
  }
  if (position > result.max_position || result.worst_segment < 0) {
    result.max_position = position;
    result.worst_segment = k;
  }
  result.max_attitude = std::max(result.max_attitude, attitude);
  result.max_velocity = std::max(result.max_velocity, velocity);
  result.max_rate = std::max(result.max_rate, rate);
  return true;
}

// Collocation: the knots carry their velocities; each segment is flown from knot k's.
DefectCheckResult check_collocation_defects(const HelicopterParameters& vehicle,
                                            const Trajectory& x, const DefectCheckOptions& options,
                                            int substeps, double dt) {
  DefectCheckResult result;
  for (int k = 0; k < x.N; ++k) {
    if (!record_segment(vehicle, x, x.v[k], x.Omega[k], x.v[k + 1], x.Omega[k + 1], k, substeps, dt,
                        result))
      return result;
  }
  result.ok = result.max_position <= options.position_tolerance &&
              result.max_attitude <= options.attitude_tolerance;
  return result;
}

}  // namespace

namespace {

template <class Map>
DefectCheckResult dmoc_defects(const HelicopterParameters& vehicle, const Trajectory& x,
                               const DefectCheckOptions& options, int substeps, double dt) {
  DefectCheckResult result;
  // A knot's velocities are those its segments carry into it: from the segment before
  // (the start's from segment 0), compared at the end with the segment after (the last
  // knot's with the last segment). On the discrete equations (16), (17) the two agree, so
  // a segment's defect is how far the continuous motion leaves the discrete one; a knot
  // off those equations shows as a defect of the segments on both sides.
  SegmentVelocities current =
      segment_velocities<Map>(vehicle, x.knots[0], x.knots[1], x.Omega[0], x.h);
  Vector3 v_start = current.v_start, Omega_start = current.Omega_start;
  for (int k = 0; k < x.N; ++k) {
    const Knot& b = x.knots[k + 1];
    Vector3 v_end = current.v_end, Omega_end = current.Omega_end;
    SegmentVelocities next;
    if (k + 1 < x.N) {
      next = segment_velocities<Map>(vehicle, b, x.knots[k + 2], x.Omega[k + 1], x.h);
      v_end = next.v_start;
      Omega_end = next.Omega_start;
    }
    if (!record_segment(vehicle, x, v_start, Omega_start, v_end, Omega_end, k, substeps, dt,
                        result))
      return result;
    v_start = current.v_end;  // into knot k + 1, from segment k
    Omega_start = current.Omega_end;
    current = next;
  }
  result.ok = result.max_position <= options.position_tolerance &&
              result.max_attitude <= options.attitude_tolerance;
  return result;
}

}  // namespace

DefectCheckResult check_defects(const HelicopterParameters& vehicle, const Trajectory& x,
                                const DefectCheckOptions& options) {
  DefectCheckResult result;
  if (x.N < 1 || x.N > x.capacity() || !(x.h > 0.0) || !std::isfinite(x.h) || !(options.dt > 0.0)) {
    result.status = Status::invalid_size;
    return result;
  }
  const int substeps = std::max(1, static_cast<int>(std::ceil(x.h / options.dt - 1e-9)));
  const double dt = x.h / substeps;
  if (x.knot_velocities()) return check_collocation_defects(vehicle, x, options, substeps, dt);
  if (x.transcription == Transcription::exponential_dmoc)
    return dmoc_defects<Exponential>(vehicle, x, options, substeps, dt);
  return dmoc_defects<Cayley>(vehicle, x, options, substeps, dt);
}

ReplayResult replay_open_loop(const HelicopterParameters& vehicle, const Trajectory& x,
                              const ContinuousState& initial, double dt, Trajectory* flown) {
  ReplayResult result;
  if (x.N < 1 || x.N > x.capacity() || !(x.h > 0.0) || !std::isfinite(x.h) || !(dt > 0.0)) {
    result.status = Status::invalid_size;
    return result;
  }
  const int substeps = std::max(1, static_cast<int>(std::ceil(x.h / dt - 1e-9)));
  const double step = x.h / substeps;
  if (flown && flown->capacity() < x.N) {
    result.status = Status::invalid_size;
    return result;
  }
  ContinuousState state = initial;
  // The flown path at the knot times: the plan's controls, the vehicle's R, p, v, Omega.
  auto record = [&](int k) {
    if (!flown) return;
    flown->knots[k] = x.knots[k];
    flown->knots[k].R = state.R;
    flown->knots[k].p = state.p;
    flown->Omega[k] = state.Omega;
    flown->v[k] = state.v;
  };
  if (flown) {
    flown->N = x.N;
    flown->h = x.h;
    flown->transcription = Transcription::trapezoidal;  // velocities at the knots
  }
  record(0);
  for (int k = 0; k < x.N; ++k) {
    const Knot& b = x.knots[k + 1];
    const Status stepped = fly_segment(vehicle, x, k, substeps, step, state, result.steps);
    if (stepped != Status::ok) {
      result.status = stepped;
      return result;
    }
    record(k + 1);
    result.end_position = (state.p - b.p).norm();
    result.end_attitude = so3::angle_between(state.R, b.R);
    if (!std::isfinite(result.end_position + result.end_attitude)) {
      result.status = Status::non_finite_result;
      return result;
    }
    result.max_position = std::max(result.max_position, result.end_position);
    result.max_attitude = std::max(result.max_attitude, result.end_attitude);
  }
  return result;
}

}  // namespace dmoc::planner
