// The repair loop that closes the gap between the optimizer's clearance rows (a sampled
// distance field) and the exact check of the hull against the map (section V).
#pragma once

#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/planner/verify/exact_check.hpp"

namespace dmoc::planner {

/// Checks the solver's solution x exactly; while it violates d_s by more than
/// `tolerance`, raises the optimizer's safety distance by the shortfall (plus the
/// tolerance) and re-solves warm, up to max_repairs times. The field and the sampled
/// constraints approximate the exact geometry; this closes the gap. The problem's
/// nominal d_s is restored in the solver afterwards.
struct RepairResult {
  SolveSummary summary;
  ExactCheckResult check;
  int repairs = 0;
  double margin = 0.0;  ///< added to d_s in the last solve
};
RepairResult enforce_exact_clearance(InteriorPointSolver& solver, Trajectory& x,
                                     const SolveSummary& first, const octomap::OcTree& tree,
                                     const ExactCheckOptions& options = {}, int max_repairs = 3,
                                     double tolerance = 0.01);

}  // namespace dmoc::planner
