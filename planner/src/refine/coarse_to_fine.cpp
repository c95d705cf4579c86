#include "dmoc/planner/refine/coarse_to_fine.hpp"

#include "dmoc/planner/refine/multiplier_resampling.hpp"

#include <algorithm>
#include <chrono>

namespace dmoc::planner {

CoarseToFineSolver::CoarseToFineSolver(const ProblemDefinition& problem,
                                       const SolverOptions& options, int coarsest_N,
                                       double mu_refine, bool refinement) {
  std::vector<int> sizes;
  for (int N = problem.N; N >= 4; N /= 2) {
    sizes.push_back(N);
    if (N < 2 * std::max(coarsest_N, 4)) break;
    // Hermite-Simpson's levels pair their knots: no odd level.
    if (problem.transcription == Transcription::hermite_simpson && (N / 2) % 2 != 0) break;
  }
  std::reverse(sizes.begin(), sizes.end());
  for (int N : sizes) {
    const ProblemDefinition level = level_problem(problem, N);
    SolverOptions level_options = options;
    if (!levels_.empty()) level_options.mu_warm = mu_refine;
    levels_.push_back(std::make_unique<InteriorPointSolver>(level, level_options));
    solutions_.emplace_back(N);
  }
  summary_.level_N = sizes;
  summary_.level_iterations.assign(sizes.size(), 0);
  summary_.levels = static_cast<int>(sizes.size());
  if (refinement) {
    SolverOptions level_options = options;
    level_options.mu_warm = mu_refine;
    const ProblemDefinition level = refinement_problem(problem);
    refinement_ = std::make_unique<InteriorPointSolver>(level, level_options);
    refined_solution_ = Trajectory(level.N);
  }
}

ProblemDefinition CoarseToFineSolver::level_problem(ProblemDefinition problem, int N) {
  // The levels share the target's duration range [N h_min, N h_max], not its h range: a
  // coarse level with the target's h_max could not last as long as the target may.
  const double scale = static_cast<double>(problem.N) / N;
  problem.h_min *= scale;
  problem.h_max *= scale;
  problem.N = N;
  return problem;
}

ProblemDefinition CoarseToFineSolver::refinement_problem(ProblemDefinition problem) {
  problem.N *= 2;
  problem.h_min *= 0.5;
  problem.h_max *= 0.5;
  return problem;
}

SolveSummary CoarseToFineSolver::refine(Trajectory& x, double deadline_seconds) {
  SolveSummary summary;
  if (!refinement_ || !solved_ || x.capacity() < refinement_N()) {
    summary.status = SolveStatus::invalid_input;
    return summary;
  }
  const Trajectory& fine = solutions_.back();
  const double T = fine.duration();
  resample(fine, 0.0, T, refinement_N(), refined_solution_);
  resample_multipliers(levels_.back()->nlp(), levels_.back()->multipliers(), fine, 0.0, T,
                       refinement_->nlp(), refinement_->multipliers());
  summary = refinement_->solve(refined_solution_,
                               WarmStart{refinement_->options().mu_warm, deadline_seconds});
  if (summary.status == SolveStatus::converged) {
    x.assign(refined_solution_);
    refined_ = true;
  }
  return summary;
}

Status CoarseToFineSolver::update_problem(const ProblemDefinition& problem) {
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    const Status status = levels_[l]->update_problem(level_problem(problem, summary_.level_N[l]));
    if (status != Status::ok) return status;
  }
  if (refinement_) return refinement_->update_problem(refinement_problem(problem));
  return Status::ok;
}

void CoarseToFineSolver::set_iteration_callback(
    const std::function<void(const IterationInfo&)>& callback) {
  for (auto& level : levels_)
    level->set_iteration_callback(callback);
}

const CoarseToFineSummary& CoarseToFineSolver::solve(Trajectory& x, double deadline_seconds) {
  const auto start = std::chrono::steady_clock::now();
  int total_iterations = 0;
  SolveSummary summary;
  SolveProfile profile;    // summed over the levels, as the iterations and the time
  std::size_t solved = 0;  // levels solved (the deadline may stop before the target)
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    InteriorPointSolver& solver = *levels_[l];
    Trajectory& level_x = solutions_[l];
    double left = -1.0;  // this level's deadline
    if (deadline_seconds >= 0.0) {
      left = deadline_seconds -
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (left <= 0.0 && l > 0) {
        summary.status = SolveStatus::deadline;
        std::fill(summary_.level_iterations.begin() + static_cast<std::ptrdiff_t>(l),
                  summary_.level_iterations.end(), 0);
        break;
      }
      left = std::max(left, 0.0);
    }
    if (l == 0) {
      solver.nlp().initial_guess(level_x);
      summary = solver.solve_cold(level_x, left);
    } else {
      const Trajectory& coarse = solutions_[l - 1];
      const double T = coarse.duration();
      resample(coarse, 0.0, T, summary_.level_N[l], level_x);
      resample_multipliers(levels_[l - 1]->nlp(), levels_[l - 1]->multipliers(), coarse, 0.0, T,
                           solver.nlp(), solver.multipliers());
      summary = solver.solve(level_x, WarmStart{solver.options().mu_warm, left});
    }
    summary_.level_iterations[l] = summary.iterations;
    total_iterations += summary.iterations;
    for (int c = 0; c < kProfileCategories; ++c)
      profile.seconds[c] += summary.profile.seconds[c];
    solved = l + 1;
  }
  x.assign(solutions_[solved - 1]);
  solved_ = true;
  refined_ = false;
  summary.iterations = total_iterations;
  summary.profile = profile;
  summary.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  summary_.final = summary;
  return summary_;
}

}  // namespace dmoc::planner
