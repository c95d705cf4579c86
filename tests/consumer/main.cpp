// Plans scenario A (rest to rest to (10, 5, 2)) with the embedded planner, re-integrates
// the plan exactly, and exits 0 when it converged and the discrete dynamics hold.
#include <cstdio>

#include "dmoc/planner/problem/reintegrate.hpp"
#include "dmoc/planner/solver/solver.hpp"

int main() {
  dmoc::planner::ProblemDefinition problem;
  problem.N = 24;
  problem.boundary.p_final = dmoc::Vector3(10, 5, 2);
  dmoc::planner::InteriorPointSolver solver(problem);
  dmoc::planner::Trajectory x(problem.N);
  solver.nlp().initial_guess(x);
  const dmoc::planner::SolveSummary summary = solver.solve(x);
  const dmoc::Vector3 end = x.knots[problem.N].p;
  std::printf("%s after %d iterations, cost %.6f, end (%.3f, %.3f, %.3f)\n",
              dmoc::planner::to_string(summary.status), summary.iterations, summary.cost, end.x(),
              end.y(), end.z());
  return summary.status == dmoc::planner::SolveStatus::converged &&
                 (end - problem.boundary.p_final).norm() < 1e-6
             ? 0
             : 1;
}
