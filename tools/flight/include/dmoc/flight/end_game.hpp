// How a flight ends against the plan it was given: arrival and settling against the full
// plan's arrival time, how far the flown path strays from the plan (at equal times and in
// space), how far it sinks below the goal and how far its heading swings off the plan's.
// Plain data in, numbers out: the flight report, the soak and the tests share it.
#pragma once

#include <vector>

#include "dmoc/core/so3.hpp"

namespace dmoc::flight {

/// A pose at a time: t (s, any common epoch), position, heading (rad, so3::heading).
struct TimedPose {
  double t = 0.0;
  Vector3 p = Vector3::Zero();
  double yaw = 0.0;
};

struct EndGameOptions {
  double settle_radius = 0.1;  ///< m: arrived and settled within this of the goal
  double near_goal = 3.0;      ///< m: the sink below the goal counts within this of it
};

struct EndGame {
  bool arrived = false;          ///< within settle_radius at some sample
  bool settled = false;          ///< within settle_radius from some sample to the last
  double planned_arrival = 0.0;  ///< s: the plan's last knot
  double arrival_delay = 0.0;    ///< s: first sample within settle_radius, after planned_arrival
  double settle_delay = 0.0;     ///< s: first sample from which it stays within, after it
  double max_distance_at_equal_times = 0.0;  ///< m: |p(t) - plan(t)|, plan held at its end
  double max_distance_in_space = 0.0;        ///< m: from the plan's path (its polyline)
  double max_sink = 0.0;                     ///< m: goal z - z within near_goal of the goal (>= 0)
  double max_heading_deviation = 0.0;        ///< rad: |yaw(t) - plan yaw(t)|, wrapped to [0, pi]
};

/// The plan's pose at time t: positions linear and headings along the shorter arc between
/// knots, held at the ends. plan must be sorted by t and non-empty.
TimedPose plan_pose(const std::vector<TimedPose>& plan, double t);

/// The end-game of `flown` (sorted by t) against `plan` and its goal. Empty inputs give
/// a default EndGame (not arrived).
EndGame end_game(const std::vector<TimedPose>& plan, const std::vector<TimedPose>& flown,
                 const Vector3& goal, const EndGameOptions& options = {});

}  // namespace dmoc::flight
