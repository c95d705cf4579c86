// Helpers the receding-horizon planner's translation units share (not installed); defined
// in receding_horizon.cpp.
#pragma once

#include "dmoc/planner/horizon/receding_horizon.hpp"

namespace dmoc::planner::detail {

/// base at N knots as every full plan and window has it: Cayley DMOC, the clearance
/// margin added, a yaw-only terminal rotation, exact end velocities.
ProblemDefinition with_structure(ProblemDefinition base, int N, double clearance_margin);
/// A window: a fixed duration held by an equality row, the initial controls held at those
/// applied, rates damped.
ProblemDefinition window_structure(const ProblemDefinition& base,
                                   const RecedingHorizonOptions& options);
/// The rows that hold at every knot widened to contain a measured initial state that
/// violates them (ceiling, corridor, tilt).
void admit_initial_position(ProblemDefinition& problem);
/// The terrain clearance lowered at the start for a vehicle measured inside d_s.
void admit_initial_clearance(ProblemDefinition& problem);

}  // namespace dmoc::planner::detail
