// Multipliers carried between time grids with the trajectory that resample() moves, so a
// refined or shifted solve starts warm in its duals as well as its primal variables.
#pragma once

#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/solver/solver.hpp"

namespace dmoc::planner {

/// Multipliers of `from_nlp` at solution `x`, carried to `to_nlp` on the grid that
/// resample(x, t_start, duration, to_nlp N) produces: each row takes the multiplier of the
/// nearest row of the same kind in time; per-knot quantities (inequality and bound
/// multipliers) scale with the step ratio h_new / h. Allocation-free.
void resample_multipliers(const TrajectoryNlp& from_nlp, const Multipliers& from,
                          const Trajectory& x, double t_start, double duration,
                          const TrajectoryNlp& to_nlp, Multipliers& to);

}  // namespace dmoc::planner
