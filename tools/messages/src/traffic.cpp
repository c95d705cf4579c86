// The fleet's traffic message (traffic_t): what a vehicle flies, for its neighbours.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"

namespace dmoc::messages {

namespace {

constexpr double kQuaternionScale = 32767.0;
constexpr double kMaxPosition = 1e5;  // m: floats keep ~1 cm there
constexpr double kMaxSpeed = 200.0;   // m/s
constexpr double kMaxHullExtent = 20.0;
constexpr double kMaxSampleSpacing = 2.0;  // s: a full plan of 128 knots of 0.5 s, resampled
constexpr int kMaxVehicleId = 9999;

// Layout: hash (8), utime (8), vehicle_id (4), plan_id (8), sequence (8), start_utime (8),
// dt (4), state (1), hull_count (1), n (2), then the arrays.
constexpr int kHullCountAt = 49, kSamplesCountAt = 50, kFixedSize = 52;

bool finite(const float* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

double norm3(const float* v) {
  return std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
}

}  // namespace

Check check(const traffic_t& m) {
  if (m.utime <= 0 || m.start_utime <= 0) return "traffic: utime and start_utime must be positive";
  if (m.vehicle_id < 0 || m.vehicle_id > kMaxVehicleId)
    return "traffic: vehicle id " + std::to_string(m.vehicle_id) + " outside [0, 9999]";
  if (m.plan_id < 0 || m.sequence < 1) return "traffic: negative plan id or sequence below 1";
  if (!(m.dt > 0.0f && m.dt <= kMaxSampleSpacing)) return "traffic: dt must be in (0, 2] s";
  if (m.state < traffic_t::STATE_FLYING || m.state > traffic_t::STATE_LOST)
    return "traffic: unknown state " + std::to_string(m.state);
  if (m.n < 2 || m.n > traffic_t::MAX_SAMPLES || static_cast<int>(m.samples.size()) != m.n)
    return "traffic: n = " + std::to_string(m.n) + " outside [2, 41] or not the samples held";
  if (m.hull_count < 1 || m.hull_count > traffic_t::MAX_HULL ||
      static_cast<int>(m.hull.size()) != m.hull_count)
    return "traffic: hull_count = " + std::to_string(m.hull_count) +
           " outside [1, 32] or not the vertices held";
  for (const auto& vertex : m.hull)
    if (!finite(vertex.p, 3) || norm3(vertex.p) > kMaxHullExtent)
      return "traffic: a hull vertex is not finite or is more than 20 m from the body origin";
  for (int k = 0; k < m.n; ++k) {
    const traffic_sample_t& s = m.samples[k];
    if (!finite(s.p, 3) || !finite(s.v, 3))
      return "traffic: sample " + std::to_string(k) + " has NaN or inf";
    if (std::max({std::abs(s.p[0]), std::abs(s.p[1]), std::abs(s.p[2])}) > kMaxPosition ||
        norm3(s.v) > kMaxSpeed)
      return "traffic: sample " + std::to_string(k) + " beyond 100 km or faster than 200 m/s";
    double q_norm = 0.0;
    for (const std::int16_t c : s.q)
      q_norm += (c / kQuaternionScale) * (c / kQuaternionScale);
    if (std::abs(std::sqrt(q_norm) - 1.0) > 1e-3)
      return "traffic: sample " + std::to_string(k) + " has no unit quaternion";
  }
  return {};
}

bool decode(const void* data, int size, traffic_t& m, Check& reason) {
  if (data == nullptr || size < kFixedSize) {
    reason = "truncated message";
    return false;
  }
  const auto* b = static_cast<const std::uint8_t*>(data);
  const int hull_count = static_cast<std::int8_t>(b[kHullCountAt]);
  const int n = static_cast<std::int16_t>((b[kSamplesCountAt] << 8) | b[kSamplesCountAt + 1]);
  static const int sample_size = traffic_sample_t{}._getEncodedSizeNoHash();
  if (hull_count < 1 || hull_count > traffic_t::MAX_HULL || n < 2 || n > traffic_t::MAX_SAMPLES ||
      size != kFixedSize + hull_count * 12 + n * sample_size) {
    reason = "traffic: hull_count " + std::to_string(hull_count) + " and n " + std::to_string(n) +
             " disagree with the " + std::to_string(size) + " bytes received or are out of range";
    return false;
  }
  if (m.decode(data, 0, size) < 0) {
    reason = "bytes are not a valid message of this type";
    return false;
  }
  return true;
}

void reserve(traffic_t& m) {
  m.samples.reserve(traffic_t::MAX_SAMPLES);
  m.hull.reserve(traffic_t::MAX_HULL);
}

bool to_traffic(const HelicopterParameters& vehicle, const planner::Trajectory& x, int vehicle_id,
                std::int64_t plan_id, std::int64_t sequence, std::int64_t utime,
                std::int64_t start_utime, std::int8_t state, traffic_t& m,
                const planner::Trajectory* then, double then_offset, double horizon) {
  const BodyGeometry& body = vehicle.body;
  if (x.N < 1 || body.hull_vertex_count < 1 || body.hull_vertex_count > traffic_t::MAX_HULL)
    return false;
  m.utime = utime;
  m.vehicle_id = vehicle_id;
  m.plan_id = plan_id;
  m.sequence = sequence;
  m.start_utime = start_utime;
  m.state = state;
  m.hull_count = static_cast<std::int8_t>(body.hull_vertex_count);
  m.hull.resize(body.hull_vertex_count);
  for (int i = 0; i < body.hull_vertex_count; ++i)
    for (int j = 0; j < 3; ++j)
      m.hull[i].p[j] = static_cast<float>(body.hull_vertices[i][j]);
  const bool continued =
      then && then->N >= 1 && then_offset + then->duration() > x.duration() && horizon > 0.0;
  const int n = continued ? traffic_t::MAX_SAMPLES
                          : std::min(x.N + 1, static_cast<int>(traffic_t::MAX_SAMPLES));
  const double span =
      continued ? std::min(then_offset + then->duration(), std::max(horizon, x.duration()))
                : x.duration();
  const double dt = span / (n - 1);
  m.n = static_cast<std::int16_t>(n);
  m.dt = static_cast<float>(dt);
  m.samples.resize(n);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const ContinuousState s = continued && t > x.duration()
                                  ? planner::state_at(vehicle, *then, t - then_offset)
                                  : planner::state_at(vehicle, x, t);
    Eigen::Quaterniond q(s.R);
    q.normalize();
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    traffic_sample_t& out = m.samples[k];
    const double components[4] = {q.w(), q.x(), q.y(), q.z()};
    for (int j = 0; j < 4; ++j)
      out.q[j] = static_cast<std::int16_t>(std::lround(components[j] * kQuaternionScale));
    for (int j = 0; j < 3; ++j) {
      out.p[j] = static_cast<float>(s.p[j]);
      out.v[j] = static_cast<float>(s.v[j]);
    }
  }
  return true;
}

void to_neighbour(const traffic_t& m, std::int64_t utime_zero, planner::NeighbourPlan& plan) {
  plan.vehicle_id = m.vehicle_id;
  plan.plan_id = m.plan_id;
  plan.sequence = m.sequence;
  plan.state = m.state == traffic_t::STATE_HOLDING ? planner::NeighbourState::holding
               : m.state == traffic_t::STATE_LOST  ? planner::NeighbourState::lost
                                                   : planner::NeighbourState::flying;
  plan.sent = 1e-6 * static_cast<double>(m.utime - utime_zero);
  plan.start = 1e-6 * static_cast<double>(m.start_utime - utime_zero);
  plan.dt = m.dt;
  plan.n = std::min<int>(m.n, planner::kMaxNeighbourSamples);
  for (int k = 0; k < plan.n; ++k) {
    const traffic_sample_t& s = m.samples[k];
    plan.p[k] = Vector3(s.p[0], s.p[1], s.p[2]);
    plan.v[k] = Vector3(s.v[0], s.v[1], s.v[2]);
    plan.R[k] = Eigen::Quaterniond(s.q[0], s.q[1], s.q[2], s.q[3]).normalized().toRotationMatrix();
  }
  plan.hull_count = std::min<int>(m.hull_count, kMaxHullVertices);
  for (int i = 0; i < plan.hull_count; ++i)
    plan.hull[i] = Vector3(m.hull[i].p[0], m.hull[i].p[1], m.hull[i].p[2]);
}

}  // namespace dmoc::messages
