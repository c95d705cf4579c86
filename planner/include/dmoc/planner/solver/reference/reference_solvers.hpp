// Reference backends on the same NLP (same functions, same sparse derivatives): IPOPT
// through its TNLP interface and NLopt's SLSQP (dense, small N only). Both work in the
// chart R = R_ref cay(delta) of chart.hpp, re-centred between rounds. They allocate and
// are meant for cross-checks and benchmarks, not for the real-time path.
#pragma once

#include <functional>

#include "dmoc/planner/solver/solver.hpp"

namespace dmoc::planner {

enum class Backend { sqp, ipopt, nlopt };
const char* to_string(Backend backend);

/// IPOPT with the exact Hessian of the Lagrangian; tolerances from options
/// (primal, dual, complementarity), its own iteration count reported. Rounds: solves
/// in the chart, re-centres, and solves again (warm) until the chart step is below 1e-9.
/// multipliers: when given and sized for the problem (Multipliers::resize), they warm
/// start IPOPT (with x as the primal point) and receive the solution's multipliers.
SolveSummary solve_with_ipopt(const ProblemDefinition& problem, Trajectory& x,
                              const SolverOptions& options,
                              const std::function<void(const IterationInfo&)>& callback = {},
                              Multipliers* multipliers = nullptr);

/// NLopt LD_SLSQP (quasi-Newton, dense). Converged when its stopping test passes and the
/// result meets the primal tolerance.
SolveSummary solve_with_nlopt(const ProblemDefinition& problem, Trajectory& x,
                              const SolverOptions& options);

/// Any backend behind one call; the SQP one here builds a solver per call (use
/// InteriorPointSolver directly for allocation-free re-solves).
SolveSummary solve_with(Backend backend, const ProblemDefinition& problem, Trajectory& x,
                        const SolverOptions& options,
                        const std::function<void(const IterationInfo&)>& callback = {});

}  // namespace dmoc::planner
