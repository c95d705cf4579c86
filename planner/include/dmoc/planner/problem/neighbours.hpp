// Other vehicles' plans as one vehicle's planner sees them: the fleet's traffic (decoded
// and checked by the tools layer), on the planner's clock. Fixed capacity: updating and
// reading never allocate.
#pragma once

#include <array>
#include <cstdint>

#include "dmoc/core/helicopter.hpp"

namespace dmoc::planner {

inline constexpr int kMaxNeighbours = 15;
inline constexpr int kMaxNeighbourSamples = 41;

enum class NeighbourState { flying, holding, lost };

/// How much farther than its plan says a neighbour may be, as a radius added to its hull:
/// past its plan's end (it flies on at its end velocity), what turning or braking at
/// `end_acceleration` adds, 1/2 a (t - end)^2 (none for a neighbour that holds: it stays
/// until it sends a plan); what a plan change since its message was sent (age tau, not
/// heard yet: the delay) moves it by, 1/2 a tau^2 at end_acceleration, up to stale_after;
/// its top speed times `clock_skew` (timing); and once its last message is older than
/// `stale_after`, what it could have flown at `stale_speed` since, the same at every t,
/// until it is `lost`.
/// A lost neighbour grows no more: a dmoc vehicle that hears nobody holds (the service),
/// so one whose link is down both ways brakes to rest within stale_after plus its stop's
/// time from stale_speed (at the stop's 4 m/s^2, 3.75 s, and 0.25 s of its onset), and
/// stays there. One that hears but cannot send flies on unseen: nothing on the bus tells
/// it from one at rest.
struct NeighbourAllowance {
  double end_acceleration = 7.0;  ///< m/s^2: the envelope's tilt limit, ~g tan(35 deg)
  double stale_after = 0.5;       ///< s: ten missed messages at 20 Hz
  double stale_speed = 15.0;      ///< m/s
  double lost_after = 4.5;        ///< s: stale_after + the stop's time from stale_speed
  /// A plan whose last sample is this slow (m/s) ends at rest: its vehicle holds there
  /// (every dmoc plan to a goal or a hold does) until it sends another plan, so it does
  /// not grow past its end. A plan cut at the traffic horizon in flight does.
  double rest_speed = 0.1;
  /// s: the clocks of any two vehicles agree to this. A neighbour's plan is read at this
  /// vehicle's time, so a skew of it puts the neighbour up to its top speed times it away
  /// from where its plan says: every neighbour grows by that (speed_bound * clock_skew).
  double clock_skew = 0.01;
};
const char* to_string(NeighbourState state);

/// One neighbour's latest plan: n samples evenly spaced by dt from `start` (s, the
/// planner's clock), with velocities for cubic Hermite interpolation, and its hull.
struct NeighbourPlan {
  int vehicle_id = 0;
  std::int64_t plan_id = 0;
  std::int64_t sequence = 0;
  NeighbourState state = NeighbourState::flying;
  double sent = 0.0;  ///< when its message was sent (s, the planner's clock)
  double start = 0.0;
  double dt = 0.1;
  int n = 0;
  std::array<Vector3, kMaxNeighbourSamples> p{}, v{};
  std::array<Matrix3, kMaxNeighbourSamples> R{};
  std::array<Vector3, kMaxHullVertices> hull{};  ///< body frame
  int hull_count = 0;
  /// The fastest of its samples (m/s): set by Neighbours::update.
  double speed_bound = 0.0;

  double end() const { return start + (n - 1) * dt; }
  /// Position at time t: cubic Hermite between samples (their positions and velocities);
  /// before the start and after the end, straight on at the end sample's velocity.
  Vector3 position(double t) const;
  /// The path's first and second time derivatives at t.
  Vector3 velocity(double t) const;
  Vector3 acceleration(double t) const;
  /// The third derivative (constant between samples; zero beyond the ends).
  Vector3 jerk(double t) const;
  /// The allowance (m) at time t for a planner at time `now`, and its first and second
  /// derivatives in t when asked for.
  double allowance(double t, double now, const NeighbourAllowance& policy, double* rate = nullptr,
                   double* curvature = nullptr) const;
  /// Its last message is older than stale_after (it may be flying another plan).
  bool silent(double now, const NeighbourAllowance& policy) const {
    return now - sent > policy.stale_after;
  }
  /// Older than lost_after: at rest where its hull has grown to.
  bool lost(double now, const NeighbourAllowance& policy) const {
    return now - sent > policy.lost_after;
  }
  /// It stays at its plan's end: it holds, or its plan ends at rest.
  bool stays_at_end(const NeighbourAllowance& policy) const;
  /// Attitude at t: the geodesic between samples; held beyond the ends.
  Matrix3 attitude(double t) const;
  /// The hull's largest distance from the body origin (m).
  double radius() const;
};

/// At most kMaxNeighbours plans, one per vehicle.
class Neighbours {
 public:
  /// Keeps `plan` as its vehicle's latest. Refused (false, nothing changes) when the plan
  /// held for that vehicle was sent later, or at the same time with a sequence at least as
  /// high (a duplicate, or a datagram overtaken), or when the set is full of other
  /// vehicles. Sent times order a sender's messages: its sequence starts over when it
  /// restarts.
  bool update(const NeighbourPlan& plan);
  /// Drops a vehicle's plan (it left the fleet); false when none is held.
  bool forget(int vehicle_id);
  void clear() { count_ = 0; }

  int size() const { return count_; }
  const NeighbourPlan& operator[](int i) const { return plans_[i]; }
  /// The plan held for a vehicle, or nullptr.
  const NeighbourPlan* find(int vehicle_id) const;

 private:
  std::array<NeighbourPlan, kMaxNeighbours> plans_{};
  int count_ = 0;
};

}  // namespace dmoc::planner
