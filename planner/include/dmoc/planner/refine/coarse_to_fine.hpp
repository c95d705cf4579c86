// Coarse-to-fine solves: a cold solve at a small N, then repeated refinement (resample
// on the group, Omega consistent with (10), multipliers carried) and warm re-solves up to
// the target N. One InteriorPointSolver per level, all allocated at construction.
#pragma once

#include <memory>
#include <vector>

#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/solver/solver.hpp"

namespace dmoc::planner {

struct CoarseToFineSummary {
  SolveSummary final;  ///< of the target level; iterations and time are totals
  int levels = 0;
  std::vector<int> level_N;  ///< filled at construction
  std::vector<int> level_iterations;
};

class CoarseToFineSolver {
 public:
  /// Levels N, N/2, N/4, ... down to the first below 2 * coarsest_N (at least 4);
  /// Hermite-Simpson stops before an odd level. The levels share the duration range
  /// [N h_min, N h_max] of the target, not its h range.
  /// Refined levels start their barrier at mu_refine: the resampled point is close to
  /// but not on the finer solution, so the warm mu of a re-solve would be too small.
  /// refinement: also a level at 2 N with half the h range (the same durations), solved
  /// only by refine().
  CoarseToFineSolver(const ProblemDefinition& problem, const SolverOptions& options = {},
                     int coarsest_N = 16, double mu_refine = 1e-2, bool refinement = false);

  /// Same structure, new data (goal, start, obstacles) for every level.
  Status update_problem(const ProblemDefinition& problem);
  /// Solves from the straight-line guess at the coarsest level; x (capacity >= N) receives
  /// the target-level solution. deadline_seconds >= 0: the wall-clock budget of all levels
  /// together (status deadline when it runs out); < 0: each level the solver options'.
  const CoarseToFineSummary& solve(Trajectory& x, double deadline_seconds = -1.0);
  /// The remedy for a plan above the continuous-time defect tolerance: the refinement
  /// level solved warm from the last solve's solution and multipliers, resampled. On
  /// convergence x (capacity >= 2 N) receives it; otherwise x is left as it was. Without
  /// a refinement level, or before a solve: status invalid_input. deadline_seconds < 0:
  /// the solver options' deadline. No allocation.
  SolveSummary refine(Trajectory& x, double deadline_seconds = -1.0);
  bool has_refinement() const { return refinement_ != nullptr; }
  int refinement_N() const { return has_refinement() ? refinement_->nlp().problem().N : 0; }

  InteriorPointSolver& finest() { return *levels_.back(); }
  InteriorPointSolver& level(int i) { return *levels_[i]; }
  int level_count() const { return static_cast<int>(levels_.size()); }
  /// The level whose solution the last solve() or successful refine() delivered (its
  /// multipliers belong to that plan).
  const InteriorPointSolver& plan_solver() const {
    return refined_ ? *refinement_ : *levels_.back();
  }
  void set_iteration_callback(const std::function<void(const IterationInfo&)>& callback);

 private:
  static ProblemDefinition level_problem(ProblemDefinition problem, int N);
  static ProblemDefinition refinement_problem(ProblemDefinition problem);

  std::vector<std::unique_ptr<InteriorPointSolver>> levels_;
  std::vector<Trajectory> solutions_;
  CoarseToFineSummary summary_;
  std::unique_ptr<InteriorPointSolver> refinement_;
  Trajectory refined_solution_;
  bool solved_ = false;   // a solve() has delivered a finest-level solution
  bool refined_ = false;  // the last delivered plan is the refinement level's
};

}  // namespace dmoc::planner
