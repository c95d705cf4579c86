// The global guide (section V: DMOC should refine "trajectories produced
// by discrete or sampling-based planners"): a collision-free route from the start to the
// goal, timed, as the initial guess of a full plan's coarsest level.
//
// The route is planned in R^3 by OMPL's RRT-Connect for a point whose clearance is what the
// problem's rows ask of the vehicle plus a margin: the terrain field against the body's
// bounding sphere and d_s, the sphere obstacles, the analytic floor, the ceiling and the
// corridor. Segments are checked by sphere tracing in that clearance. The route is then
// shortened (greedy: from each vertex to the farthest one it sees), its corners are cut
// where the cut stays clear, and it is timed rest to rest (a trapezoidal speed profile,
// InitialGuess::acceleration). Deterministic: OMPL samples from the guide's own seeded
// generator and nearest neighbours are found exhaustively, so the same problem and options
// give the same route, unless the wall-clock cap ends the search first (then: no_route).
//
// Not for the hot path: OMPL allocates. The daemon runs it once per goal, before the full
// plan; windows never do.
#pragma once

#include <cstdint>
#include <string>

#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::planner {

struct GuideOptions {
  /// Clearance of the route beyond what the rows ask (m): room for the first level's
  /// iterates, which cut corners.
  double margin = 1.0;
  /// Caps on the search: uniform draws (a clear sample takes one or more), and wall-clock (s).
  int max_samples = 100000;
  double time_limit = 0.2;
  /// RRT-Connect's longest extension (m); 0: OMPL's default, a fifth of the box diagonal.
  double range = 0.0;
  std::uint32_t seed = 1;
  /// Timing. cruise_speed 0: 0.7 speed_max when the problem bounds the speed, else 5 m/s.
  /// acceleration 0: g tan(tilt_max) / 4 when it bounds the tilt, else 2 m/s^2.
  double cruise_speed = 0.0;
  double acceleration = 0.0;
  /// A start or goal within the margin (a take-off from the ground) is joined to the route
  /// at the first clear point straight above it, at most this high (m).
  double lift_max = 10.0;
  /// Without a terrain field, routes are sought in the box around the start and the goal
  /// grown by this (m), or by half their distance when that is more.
  double box_margin = 10.0;

  /// Empty when every field is in range; else the first that is not, with its range.
  std::string validate() const;
};

enum class GuideStatus {
  direct,         ///< the straight line is clear (or the goal within 1 m): no waypoints
  routed,         ///< a route around what blocks the straight line
  start_blocked,  ///< no clear point within lift_max above the start
  goal_blocked,   ///< no clear point within lift_max above the goal
  no_route,       ///< none found within max_samples or time_limit
  invalid_input,  ///< a non-finite start or goal, or bad options
  not_run,        ///< (a result no guide was asked for)
};
const char* to_string(GuideStatus status);

struct GuideResult {
  GuideStatus status = GuideStatus::not_run;
  int waypoints = 0;          ///< written to the guess
  double length = 0.0;        ///< of start -> waypoints -> goal (m)
  double duration = 0.0;      ///< of the timed route (s)
  double lift = 0.0;          ///< how far the start and goal were lifted, summed (m)
  double clearance = 0.0;     ///< least clearance beyond the rows' along the route (m)
  int samples = 0;            ///< RRT-Connect samples drawn (0 when direct)
  double milliseconds = 0.0;  ///< wall-clock of the whole guide
  bool ok() const { return status == GuideStatus::direct || status == GuideStatus::routed; }
};

/// Plans problem.boundary.p_initial -> p_final and, when ok(), writes problem.guess:
/// waypoints, duration (within [N h_min, N h_max]; a fixed problem.duration is kept) and
/// acceleration. The guess is left as it was otherwise.
GuideResult plan_guide(ProblemDefinition& problem, const GuideOptions& options = {});

/// The clearance of point p beyond what the problem's rows ask of the vehicle there (the
/// guide's validity, m): negative inside an obstacle or outside the ceiling or corridor.
double guide_clearance(const ProblemDefinition& problem, const Vector3& p);

}  // namespace dmoc::planner
