// Trajectories sampled between their knots and resampled onto new time grids (the
// coarse-to-fine refinement and the receding-horizon shifts use both): R on the group
// (so3::interpolate, R_k exp(s log(R_k^T R_{k+1}))), p by cubic Hermite, u and alpha
// linearly, and Omega from (10) so the reconstruction constraints hold on the new grid.
#pragma once

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/planner/problem/problem.hpp"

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

}  // namespace dmoc::planner
