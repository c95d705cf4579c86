// The dynamics twin of the exact clearance check: every segment of a plan flown by the
// continuous equations (3)-(8) (RK4 at 1 kHz, the simulated vehicle's integrator) from its
// knot's state, with the plan's controls as the vehicle applies them (linear between
// knots), and compared with the next knot. The knots' velocities are the discrete
// Legendre transform's (segment_velocities). DMOC's knots approximate the continuous
// motion at second order in h: fine plans fly as planned, coarse ones may not.
// Allocation-free; nothing here throws.
#pragma once

#include <string>

#include <cmath>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::planner {

struct DefectCheckOptions {
  double dt = 1e-3;                                ///< RK4 step bound (s)
  double position_tolerance = 0.05;                ///< m, per segment
  double attitude_tolerance = 2.0 * M_PI / 180.0;  ///< rad, per segment

  /// Empty when every field is in range; else the first that is not, with its range.
  std::string validate() const;
};

struct DefectCheckResult {
  Status status = Status::ok;  ///< not ok: a non-finite knot, control or integration
  bool ok = false;             ///< status ok and every segment within both tolerances
  double max_position = 0.0;   ///< m
  double max_attitude = 0.0;   ///< rad
  double max_velocity = 0.0;   ///< m/s
  double max_rate = 0.0;       ///< rad/s
  int worst_segment = -1;      ///< the segment of max_position
  int steps = 0;               ///< RK4 steps taken
};

/// The largest one-segment defects of plan x in the vehicle's model (external_force
/// included). Cayley DMOC: the knots' velocities from the discrete Legendre transform;
/// collocation (x.knot_velocities()): the knots' own.
DefectCheckResult check_defects(const HelicopterParameters& vehicle, const Trajectory& x,
                                const DefectCheckOptions& options = {});

struct ReplayResult {
  Status status = Status::ok;
  double end_position = 0.0;  ///< m, |p(T) - p_N|
  double end_attitude = 0.0;  ///< rad, angle between R(T) and R_N
  double max_position = 0.0;  ///< m, max over knots of |p(t_k) - p_k|
  double max_attitude = 0.0;  ///< rad, the same for R
  int steps = 0;
};

/// The whole plan flown open loop by the continuous equations (RK4, steps <= dt, the
/// controls linear between knots) from `initial` (the vehicle's state at t_0, e.g. at
/// rest), compared with the knots: how far a vehicle that applies the plan's controls
/// ends from the plan. Errors accumulate over segments, unlike check_defects. flown
/// (optional, capacity >= x.N): the flown path at the knot times, with the plan's
/// controls and the vehicle's velocities at the knots (as a collocation trajectory), e.g.
/// for its clearance.
ReplayResult replay_open_loop(const HelicopterParameters& vehicle, const Trajectory& x,
                              const ContinuousState& initial, double dt = 1e-3,
                              Trajectory* flown = nullptr);

}  // namespace dmoc::planner
