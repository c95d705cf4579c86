// Moving solutions between time grids: coarse-to-fine refinement (section VI of the
// paper: "provably correct coarse-to-fine discretization") and receding-horizon shifts.
// Both resample a trajectory over a time window: R on the group (geodesic
// interpolation R_k exp(s log(R_k^T R_{k+1}))), p by cubic Hermite, u and alpha linearly, and Omega
// from (10) so the reconstruction constraints hold exactly on the new grid.
#pragma once

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/planner/solver.hpp"

namespace dmoc::planner {

/// The state of trajectory x at time t (0 <= t <= N h; clamped): R, p, u, alpha.
Knot sample(const Trajectory& x, double t);

/// The continuous state of trajectory x at time t (clamped to [0, N h]) for a vehicle
/// (with the external force x was planned with): R and p as sample() has them, the
/// velocities linear between the segment's ends, which are exact there (the discrete
/// Legendre transform, segment_velocities). Allocation-free.
ContinuousState state_at(const HelicopterParameters& vehicle, const Trajectory& x, double t);

/// to = x resampled on N_new segments over [t_start, t_start + duration]; times past the
/// end hold the final knot. to must have capacity >= N_new. Allocation-free.
void resample(const Trajectory& x, double t_start, double duration, int N_new, Trajectory& to);

/// Multipliers of `from_nlp` at solution `x`, carried to `to_nlp` on the grid that
/// resample(x, t_start, duration, to_nlp N) produces: each row takes the multiplier of the
/// nearest row of the same kind in time; per-knot quantities (inequality and bound
/// multipliers) scale with the step ratio h_new / h. Allocation-free.
void resample_multipliers(const TrajectoryNlp& from_nlp, const Multipliers& from,
                          const Trajectory& x, double t_start, double duration,
                          const TrajectoryNlp& to_nlp, Multipliers& to);

}  // namespace dmoc::planner
