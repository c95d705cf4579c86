#include "dmoc/planner/coarse_to_fine.hpp"

#include <algorithm>
#include <chrono>

namespace dmoc::planner {

CoarseToFineSolver::CoarseToFineSolver(const ProblemDefinition& problem,
                                       const SolverOptions& options, int coarsest_N,
                                       double mu_refine) {
  std::vector<int> sizes;
  for (int N = problem.N; N >= 4; N /= 2) {
    sizes.push_back(N);
    if (N < 2 * std::max(coarsest_N, 4)) break;
  }
  std::reverse(sizes.begin(), sizes.end());
  for (int N : sizes) {
    ProblemDefinition level = problem;
    level.N = N;
    SolverOptions level_options = options;
    if (!levels_.empty()) level_options.mu_warm = mu_refine;
    levels_.push_back(std::make_unique<InteriorPointSolver>(level, level_options));
    solutions_.emplace_back(N);
  }
  summary_.level_N = sizes;
  summary_.level_iterations.assign(sizes.size(), 0);
  summary_.levels = static_cast<int>(sizes.size());
}

Status CoarseToFineSolver::update_problem(const ProblemDefinition& problem) {
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    ProblemDefinition level = problem;
    level.N = summary_.level_N[l];
    const Status status = levels_[l]->update_problem(level);
    if (status != Status::ok) return status;
  }
  return Status::ok;
}

void CoarseToFineSolver::set_iteration_callback(
    const std::function<void(const IterationInfo&)>& callback) {
  for (auto& level : levels_)
    level->set_iteration_callback(callback);
}

const CoarseToFineSummary& CoarseToFineSolver::solve(Trajectory& x) {
  const auto start = std::chrono::steady_clock::now();
  int total_iterations = 0;
  SolveSummary summary;
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    InteriorPointSolver& solver = *levels_[l];
    Trajectory& level_x = solutions_[l];
    if (l == 0) {
      solver.nlp().initial_guess(level_x);
      summary = solver.solve(level_x);
    } else {
      const Trajectory& coarse = solutions_[l - 1];
      const double T = coarse.duration();
      resample(coarse, 0.0, T, summary_.level_N[l], level_x);
      resample_multipliers(levels_[l - 1]->nlp(), levels_[l - 1]->multipliers(), coarse, 0.0, T,
                           solver.nlp(), solver.multipliers());
      summary = solver.solve(level_x, true);
    }
    summary_.level_iterations[l] = summary.iterations;
    total_iterations += summary.iterations;
  }
  x.assign(solutions_.back());
  summary.iterations = total_iterations;
  summary.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  summary_.final = summary;
  return summary_;
}

}  // namespace dmoc::planner
