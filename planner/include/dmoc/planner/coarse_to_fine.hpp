// Coarse-to-fine solves: a cold solve at a small N, then repeated refinement (resample
// on the group, Omega consistent with (10), multipliers carried) and warm re-solves up to
// the target N. One InteriorPointSolver per level, all allocated at construction.
#pragma once

#include <memory>
#include <vector>

#include "dmoc/planner/resolution.hpp"

namespace dmoc::planner {

struct CoarseToFineSummary {
  SolveSummary final;  ///< of the target level; iterations and time are totals
  int levels = 0;
  std::vector<int> level_N;  ///< filled at construction
  std::vector<int> level_iterations;
};

class CoarseToFineSolver {
 public:
  /// Levels N, N/2, N/4, ... down to the first below 2 * coarsest_N (at least 4).
  /// Refined levels start their barrier at mu_refine: the resampled point is close to
  /// but not on the finer solution, so the warm mu of a re-solve would be too small.
  CoarseToFineSolver(const ProblemDefinition& problem, const SolverOptions& options = {},
                     int coarsest_N = 16, double mu_refine = 1e-2);

  /// Same structure, new data (goal, start, obstacles) for every level.
  Status update_problem(const ProblemDefinition& problem);
  /// Solves from the straight-line guess at the coarsest level; x (capacity >= N) receives
  /// the target-level solution.
  const CoarseToFineSummary& solve(Trajectory& x);

  InteriorPointSolver& finest() { return *levels_.back(); }
  void set_iteration_callback(const std::function<void(const IterationInfo&)>& callback);

 private:
  std::vector<std::unique_ptr<InteriorPointSolver>> levels_;
  std::vector<Trajectory> solutions_;
  CoarseToFineSummary summary_;
};

}  // namespace dmoc::planner
