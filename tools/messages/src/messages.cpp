#include "dmoc/messages/messages.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dmoc::messages {

namespace {

bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

Check check_quaternion(const double q[4], const char* what) {
  if (!finite(q, 4)) return std::string(what) + ": quaternion is not finite";
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > kQuaternionTolerance) {
    return std::string(what) + ": quaternion is not unit (norm " + std::to_string(norm) + ")";
  }
  return {};
}

// Decodes with the generated code after the caller's length checks.
template <class Message>
bool decode_checked(const void* data, int size, Message& message, Check& reason) {
  if (data == nullptr || size < 8) {
    reason = "truncated message";
    return false;
  }
  const int used = message.decode(data, 0, size);
  if (used < 0) {
    reason = "bytes are not a valid message of this type";
    return false;
  }
  return true;
}

// The big-endian int32 at byte offset `at`.
std::int32_t read_int32(const void* data, int at) {
  const auto* b = static_cast<const std::uint8_t*>(data) + at;
  return static_cast<std::int32_t>((std::uint32_t(b[0]) << 24) | (std::uint32_t(b[1]) << 16) |
                                   (std::uint32_t(b[2]) << 8) | std::uint32_t(b[3]));
}

}  // namespace

Check check(const vehicle_state_t& m) {
  if (m.utime <= 0) return "vehicle state: utime must be positive";
  if (Check c = check_quaternion(m.q, "vehicle state"); !c.empty()) return c;
  if (!finite(m.p, 3) || !finite(m.Omega, 3) || !finite(m.velocity, 3) || !std::isfinite(m.u_c) ||
      !std::isfinite(m.u_psi) || !std::isfinite(m.alpha_p) || !std::isfinite(m.alpha_r)) {
    return "vehicle state: a field is NaN or inf";
  }
  if (m.mode < vehicle_state_t::MODE_TRACKING || m.mode > vehicle_state_t::MODE_OPEN_LOOP_HOVER) {
    return "vehicle state: unknown mode " + std::to_string(m.mode);
  }
  return {};
}

Check check(const goal_t& m) {
  if (m.utime <= 0) return "goal: utime must be positive";
  if (!finite(m.p, 3) || !std::isfinite(m.yaw)) return "goal: position or yaw is NaN or inf";
  if (m.has_arrival_time && !(std::isfinite(m.arrival_time) && m.arrival_time > 0.0)) {
    return "goal: arrival time must be positive and finite";
  }
  return {};
}

Check check(const plan_t& m) {
  if (m.n < 2 || m.n > plan_t::MAX_KNOTS) {
    return "plan: n = " + std::to_string(m.n) + " outside [2, " +
           std::to_string(plan_t::MAX_KNOTS) + "]";
  }
  if (static_cast<int>(m.knots.size()) != m.n) {
    return "plan: " + std::to_string(m.knots.size()) + " knots but n = " + std::to_string(m.n);
  }
  for (int k = 0; k < m.n; ++k) {
    const plan_knot_t& knot = m.knots[k];
    if (Check c = check_quaternion(knot.q, "plan knot"); !c.empty()) return c;
    if (!std::isfinite(knot.t) || !finite(knot.p, 3) || !finite(knot.Omega, 3) ||
        !std::isfinite(knot.u_c) || !std::isfinite(knot.u_psi) || !std::isfinite(knot.alpha_p) ||
        !std::isfinite(knot.alpha_r)) {
      return "plan: knot " + std::to_string(k) + " has NaN or inf";
    }
    if (k > 0 && !(knot.t > m.knots[k - 1].t)) return "plan: knot times must increase";
  }
  return {};
}

bool decode(const void* data, int size, vehicle_state_t& m, Check& reason) {
  return decode_checked(data, size, m, reason);
}
bool decode(const void* data, int size, goal_t& m, Check& reason) {
  return decode_checked(data, size, m, reason);
}
bool decode(const void* data, int size, plan_t& m, Check& reason) {
  // Layout: hash (8), utime, plan_id, start_utime (24), n (4), n knots, then fixed-size
  // fields. Check n and the size it implies before LCM sizes the knot array from it.
  static const int fixed_size = [] {
    plan_t empty{};
    empty.n = 0;
    return empty.getEncodedSize();
  }();
  static const int knot_size = plan_knot_t{}._getEncodedSizeNoHash();
  if (data == nullptr || size < fixed_size) {
    reason = "truncated message";
    return false;
  }
  const std::int32_t n = read_int32(data, 32);
  if (n < 2 || n > plan_t::MAX_KNOTS || size != fixed_size + n * knot_size) {
    reason = "plan: n = " + std::to_string(n) + " disagrees with the " + std::to_string(size) +
             " bytes received or is outside [2, " + std::to_string(plan_t::MAX_KNOTS) + "]";
    return false;
  }
  return decode_checked(data, size, m, reason);
}

void reserve(plan_t& m) {
  m.knots.reserve(plan_t::MAX_KNOTS);
}
bool decode(const void* data, int size, map_update_t& m, Check& reason) {
  // Layout: hash (8), utime (8), map_id (8), size (4), data. Check the length field first.
  if (data == nullptr || size < 28) {
    reason = "truncated message";
    return false;
  }
  const std::int32_t blob = read_int32(data, 24);
  if (blob < 0 || blob > map_update_t::MAX_SIZE || blob != size - 28) {
    reason = "map update: size field " + std::to_string(blob) + " disagrees with the " +
             std::to_string(size - 28) + " bytes received";
    return false;
  }
  return decode_checked(data, size, m, reason);
}

namespace {

// The binary tree after the header: each node is 2 bytes of 2-bit child codes (octomap's
// readBinaryNode: bits (2i, 2i+1) = (1, 0) free leaf, (0, 1) occupied leaf, (1, 1) inner),
// inner children following depth first. Leaves sit at depth 16 at most.
Check check_octree_nodes(const std::uint8_t* data, std::size_t size, std::uint64_t& nodes) {
  constexpr int kTreeDepth = 16;
  struct Frame {
    unsigned inner = 0;  // bitmask of inner children still to read
    int next = 0;
  };
  Frame stack[kTreeDepth];
  std::size_t position = 0;
  auto read_node = [&](int depth, Check& reason) {
    if (position + 2 > size) {
      reason = "binary OcTree truncated inside its tree";
      return false;
    }
    const unsigned bytes[2] = {data[position], data[position + 1]};
    position += 2;
    unsigned inner = 0;
    for (int i = 0; i < 8; ++i) {
      const unsigned code = (bytes[i / 4] >> (2 * (i % 4))) & 3u;
      if (code != 0) ++nodes;
      if (code == 3) inner |= 1u << i;
    }
    if (inner != 0 && depth + 1 >= kTreeDepth) {
      reason = "binary OcTree deeper than the 16 levels of a tree";
      return false;
    }
    stack[depth] = Frame{inner, 0};
    return true;
  };
  Check reason;
  nodes = 1;
  if (!read_node(0, reason)) return reason;
  int depth = 0;
  while (depth >= 0) {
    Frame& frame = stack[depth];
    while (frame.next < 8 && !(frame.inner & (1u << frame.next)))
      ++frame.next;
    if (frame.next == 8) {
      --depth;
      continue;
    }
    ++frame.next;
    if (!read_node(++depth, reason)) return reason;
  }
  if (position != size) return "binary OcTree has bytes after its tree";
  return {};
}

}  // namespace

Check check_octomap_binary(const std::vector<std::uint8_t>& bytes) {
  // Header lines, as octomap's readBinary and readHeader read them.
  const std::string first = "# Octomap OcTree binary file";
  const std::size_t header_limit = std::min<std::size_t>(bytes.size(), 4096);
  const std::string head(bytes.begin(), bytes.begin() + static_cast<long>(header_limit));
  if (head.compare(0, first.size(), first) != 0) return "not a binary OctoMap (header line)";
  std::size_t line_start = head.find('\n');
  std::string id;
  long long size = -1;
  double resolution = 0.0;
  while (line_start != std::string::npos && line_start + 1 < head.size()) {
    const std::size_t line_end = head.find('\n', line_start + 1);
    if (line_end == std::string::npos) break;
    const std::string line = head.substr(line_start + 1, line_end - line_start - 1);
    line_start = line_end;
    if (line.empty() || line[0] == '#') continue;
    char key[16] = {}, value[64] = {};
    if (std::sscanf(line.c_str(), "%15s %63s", key, value) < 1) continue;
    const std::string name = key;
    if (name == "id") id = value;
    if (name == "size") size = std::strtoll(value, nullptr, 10);
    if (name == "res") resolution = std::strtod(value, nullptr);
    if (name != "data") continue;
    if (id != "OcTree") return "binary OctoMap of an unsupported type '" + id + "'";
    if (size < 0) return "binary OctoMap header without a size";
    if (!(resolution > 0.0 && resolution < 1e3)) return "binary OctoMap resolution out of range";
    if (size == 0) return line_end + 1 == bytes.size() ? Check{} : "bytes after an empty tree";
    std::uint64_t nodes = 0;
    const Check nodes_reason =
        check_octree_nodes(bytes.data() + line_end + 1, bytes.size() - line_end - 1, nodes);
    if (!nodes_reason.empty()) return nodes_reason;
    if (nodes != static_cast<std::uint64_t>(size)) {
      return "binary OctoMap has " + std::to_string(nodes) + " nodes, its header says " +
             std::to_string(size);
    }
    return {};
  }
  return "binary OctoMap header without a data line";
}

double plan_dynamics_residual(const HelicopterParameters& vehicle, const plan_t& plan,
                              planner::Trajectory& x) {
  if (!to_trajectory(plan, x)) return INFINITY;
  HelicopterParameters model = vehicle;
  model.external_force =
      Vector3(plan.external_force[0], plan.external_force[1], plan.external_force[2]);
  double worst = 0.0;
  StageResiduals r;
  for (int k = 1; k < x.N; ++k) {
    if (evaluate_stage<Cayley>(model, x.knots[k - 1], x.knots[k], x.knots[k + 1], x.Omega[k - 1],
                               x.Omega[k], x.h, r) != Status::ok)
      return INFINITY;
    worst = std::max({worst, r.reconstruction.cwiseAbs().maxCoeff(),
                      r.rotation.cwiseAbs().maxCoeff(), r.translation.cwiseAbs().maxCoeff()});
  }
  return worst;
}

Matrix3 rotation(const double q[4]) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

void quaternion(const Matrix3& R, double q[4]) {
  Eigen::Quaterniond e(R);
  e.normalize();
  if (e.w() < 0.0) e.coeffs() = -e.coeffs();
  q[0] = e.w();
  q[1] = e.x();
  q[2] = e.y();
  q[3] = e.z();
}

ContinuousState to_state(const vehicle_state_t& m) {
  ContinuousState s;
  s.R = rotation(m.q);
  s.p = Vector3(m.p[0], m.p[1], m.p[2]);
  s.v = Vector3(m.velocity[0], m.velocity[1], m.velocity[2]);
  s.Omega = Vector3(m.Omega[0], m.Omega[1], m.Omega[2]);
  return s;
}

void from_state(const ContinuousState& s, const ControlInput& applied, std::int64_t utime,
                vehicle_state_t& m, std::int8_t mode) {
  m.utime = utime;
  m.mode = mode;
  quaternion(s.R, m.q);
  for (int i = 0; i < 3; ++i) {
    m.p[i] = s.p[i];
    m.Omega[i] = s.Omega[i];
    m.velocity[i] = s.v[i];
  }
  m.u_c = applied.u[0];
  m.u_psi = applied.u[1];
  m.alpha_p = applied.alpha[0];
  m.alpha_r = applied.alpha[1];
}

bool to_plan(const planner::Trajectory& x, std::int64_t utime, std::int64_t plan_id,
             std::int64_t start_utime, std::int32_t status, plan_t& m) {
  m.utime = utime;
  m.plan_id = plan_id;
  m.start_utime = start_utime;
  m.status = status;
  for (double& f : m.external_force)
    f = 0.0;  // the caller sets its disturbance estimate, if any
  const int n = std::min(x.N + 1, static_cast<int>(plan_t::MAX_KNOTS));
  m.n = n;
  m.knots.resize(static_cast<std::size_t>(n));  // no allocation after reserve(m)
  for (int k = 0; k < n; ++k) {
    plan_knot_t& knot = m.knots[k];
    knot.t = k * x.h;
    quaternion(x.knots[k].R, knot.q);
    const Vector3 Omega = x.Omega[std::min(k, x.N - 1)];
    for (int i = 0; i < 3; ++i) {
      knot.p[i] = x.knots[k].p[i];
      knot.Omega[i] = Omega[i];
    }
    knot.u_c = x.knots[k].u[0];
    knot.u_psi = x.knots[k].u[1];
    knot.alpha_p = x.knots[k].alpha[0];
    knot.alpha_r = x.knots[k].alpha[1];
  }
  return n == x.N + 1;
}

bool to_trajectory(const plan_t& m, planner::Trajectory& x) {
  const int N = m.n - 1;
  if (N < 1 || x.capacity() < N) return false;
  x.N = N;
  x.h = m.knots[1].t - m.knots[0].t;
  for (int k = 0; k <= N; ++k) {
    const plan_knot_t& knot = m.knots[k];
    if (std::abs(knot.t - k * x.h) > 1e-9 * std::max(1.0, knot.t)) return false;
    Knot& out = x.knots[k];
    out.R = rotation(knot.q);
    out.p = Vector3(knot.p[0], knot.p[1], knot.p[2]);
    out.u = Vector2(knot.u_c, knot.u_psi);
    out.alpha = Vector2(knot.alpha_p, knot.alpha_r);
    if (k < N) x.Omega[k] = Vector3(knot.Omega[0], knot.Omega[1], knot.Omega[2]);
  }
  return true;
}

ControlInput controls_at(const plan_t& plan, double t) {
  ControlInput c;
  const int n = plan.n;
  auto from = [](const plan_knot_t& k, ControlInput& out) {
    out.u = Vector2(k.u_c, k.u_psi);
    out.alpha = Vector2(k.alpha_p, k.alpha_r);
  };
  if (t <= plan.knots[0].t) {
    from(plan.knots[0], c);
    return c;
  }
  if (t >= plan.knots[n - 1].t) {
    from(plan.knots[n - 1], c);
    return c;
  }
  int k = 0;
  while (k + 1 < n && plan.knots[k + 1].t <= t)
    ++k;
  const plan_knot_t& a = plan.knots[k];
  const plan_knot_t& b = plan.knots[k + 1];
  const double s = (t - a.t) / (b.t - a.t);
  ControlInput ca, cb;
  from(a, ca);
  from(b, cb);
  c.u = (1 - s) * ca.u + s * cb.u;
  c.alpha = (1 - s) * ca.alpha + s * cb.alpha;
  return c;
}

}  // namespace dmoc::messages
