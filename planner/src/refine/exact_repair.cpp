#include "dmoc/planner/refine/exact_repair.hpp"

namespace dmoc::planner {

RepairResult enforce_exact_clearance(InteriorPointSolver& solver, Trajectory& x,
                                     const SolveSummary& first, const octomap::OcTree& tree,
                                     const ExactCheckOptions& options, int max_repairs,
                                     double tolerance) {
  RepairResult result;
  result.summary = first;
  ProblemDefinition problem = solver.nlp().problem();
  const double nominal = problem.terrain.safety_distance;
  result.check = check_plan(x, problem.vehicle.body, tree, nominal, options);
  while (result.summary.status == SolveStatus::converged &&
         result.check.min_clearance < nominal - tolerance && result.repairs < max_repairs) {
    result.margin += (nominal - result.check.min_clearance) + tolerance;
    problem.terrain.safety_distance = nominal + result.margin;
    solver.update_problem(problem);
    const double previous_ms = result.summary.solve_ms;
    const int previous_iterations = result.summary.iterations;
    result.summary = solver.solve(x, true);
    result.summary.solve_ms += previous_ms;
    result.summary.iterations += previous_iterations;
    result.check = check_plan(x, problem.vehicle.body, tree, nominal, options);
    ++result.repairs;
  }
  problem.terrain.safety_distance = nominal;
  solver.update_problem(problem);
  // Within the tolerance of d_s counts as clear (the bisection itself is that coarse).
  result.check.ok = result.check.min_clearance >= nominal - tolerance;
  return result;
}

}  // namespace dmoc::planner
