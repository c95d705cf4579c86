// Conversions between the planner's types and the LCM messages, with the checks every
// received message goes through: lengths against fixed maxima, finiteness, unit
// quaternions, time order. Decoding of raw bytes never trusts a length field.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/goal_t.hpp"
#include "dmoc/map_update_t.hpp"
#include "dmoc/plan_t.hpp"
#include "dmoc/planner/problem/neighbours.hpp"
#include "dmoc/planner/problem/problem.hpp"
#include "dmoc/planner_status_t.hpp"
#include "dmoc/traffic_t.hpp"
#include "dmoc/vehicle_state_t.hpp"

namespace dmoc::messages {

/// Empty when the message is acceptable, else the reason.
using Check = std::string;

/// Unit quaternions are accepted within this of norm 1 (and then normalized).
inline constexpr double kQuaternionTolerance = 1e-6;

/// A message's LCM bytes, as a transport would send them (allocates: not for the hot path;
/// tests, benchmarks and tools).
template <class Message>
std::vector<std::uint8_t> encode(const Message& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

Check check(const vehicle_state_t& message);
Check check(const goal_t& message);
Check check(const plan_t& message);
Check check(const traffic_t& message);

/// Decodes bytes into a message; false with a reason when they are not one (wrong hash,
/// truncated, lengths beyond the maxima).
bool decode(const void* data, int size, vehicle_state_t& message, Check& reason);
bool decode(const void* data, int size, goal_t& message, Check& reason);
bool decode(const void* data, int size, plan_t& message, Check& reason);
bool decode(const void* data, int size, map_update_t& message, Check& reason);
bool decode(const void* data, int size, traffic_t& message, Check& reason);

/// Whether bytes are a well-formed binary OcTree (octomap's .bt format: the header line,
/// "id OcTree", "size", "res", "data", then the tree), walked without recursion before
/// octomap reads it recursively: every node within the 16 levels of the tree, the node
/// count equal to the header's size, every byte used. Empty when it is, else the reason.
Check check_octomap_binary(const std::vector<std::uint8_t>& bytes);

/// Capacity for MAX_KNOTS knots, so that decoding and to_plan never allocate afterwards.
void reserve(plan_t& message);
/// Capacity for MAX_SAMPLES samples and MAX_HULL vertices (the same, for traffic).
void reserve(traffic_t& message);

/// R from (w, x, y, z) (normalized), and back.
Matrix3 rotation(const double q[4]);
void quaternion(const Matrix3& R, double q[4]);

/// State message <-> continuous state (R, p, world velocity, body Omega).
ContinuousState to_state(const vehicle_state_t& message);
void from_state(const ContinuousState& state, const ControlInput& applied, std::int64_t utime,
                vehicle_state_t& message, std::int8_t mode = vehicle_state_t::MODE_TRACKING);

/// A trajectory as a plan starting at start_utime (knots beyond MAX_KNOTS are dropped:
/// false). Omega of the last knot repeats Omega_{N-1}.
bool to_plan(const planner::Trajectory& x, std::int64_t utime, std::int64_t plan_id,
             std::int64_t start_utime, std::int32_t status, plan_t& message);

/// A checked plan back as a trajectory (x needs capacity n - 1; h from the first two knot
/// times). False when the capacity is short or the knots are not evenly spaced.
bool to_trajectory(const plan_t& plan, planner::Trajectory& x);

/// Max |residual| of (10), (16) and h (17) over a plan's interior knots, with the model's
/// external force set to the plan's disturbance estimate (x: a trajectory of capacity
/// >= n - 1 to decode into). +inf when the plan cannot be decoded or evaluated.
double plan_dynamics_residual(const HelicopterParameters& vehicle, const plan_t& plan,
                              planner::Trajectory& x);

/// What a vehicle flies, as traffic for its neighbours: x's knots when they fit
/// (N + 1 <= MAX_SAMPLES), else x resampled evenly on MAX_SAMPLES samples; velocities from
/// state_at; the vehicle's hull. With `then` (the plan x rejoins at its end, starting
/// then_offset s after x): x continued by it, MAX_SAMPLES samples over at most `horizon`
/// s, so that neighbours see the intent beyond the flown window. False when x or the hull
/// cannot be sent (no knots, no hull, more than MAX_HULL vertices). Allocation-free after
/// reserve().
bool to_traffic(const HelicopterParameters& vehicle, const planner::Trajectory& x, int vehicle_id,
                std::int64_t plan_id, std::int64_t sequence, std::int64_t utime,
                std::int64_t start_utime, std::int8_t state, traffic_t& message,
                const planner::Trajectory* then = nullptr, double then_offset = 0.0,
                double horizon = 10.0);

/// A checked traffic message as a neighbour's plan, its times in seconds after
/// utime_zero (the planner's clock).
void to_neighbour(const traffic_t& message, std::int64_t utime_zero, planner::NeighbourPlan& plan);

/// The controls of a plan at time t (s after start_utime), linearly interpolated between
/// knots and held beyond the ends.
ControlInput controls_at(const plan_t& plan, double t);

}  // namespace dmoc::messages
