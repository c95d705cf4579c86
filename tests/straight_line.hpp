// Solves from the straight line (the default guess, no guide): the baseline a guide-needing
// scenario fails from (test_guide, test_ridges).
#pragma once

#include "dmoc/planner/refine/coarse_to_fine.hpp"

namespace dmoc::testing {

/// Whether coarse-to-fine (or a cold solve) from the straight line converges.
inline bool converges_from_the_straight_line(const planner::ProblemDefinition& P,
                                             bool coarse_to_fine) {
  planner::Trajectory x(P.N);
  if (coarse_to_fine) {
    planner::CoarseToFineSolver solver(P);
    return solver.solve(x).final.status == planner::SolveStatus::converged;
  }
  planner::InteriorPointSolver solver(P);
  solver.nlp().initial_guess(x);
  return solver.solve(x).status == planner::SolveStatus::converged;
}

}  // namespace dmoc::testing
