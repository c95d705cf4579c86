// What the IPOPT backends share: the application set up from SolverOptions, and its
// return codes as SolveStatus.
#pragma once

#include <IpIpoptApplication.hpp>
#include <cmath>

#include "dmoc/planner/solver/solver.hpp"

namespace dmoc::planner::detail {

/// Quiet, exact equalities (no bound relaxation), tolerances and caps from options; null
/// when IPOPT fails to initialize.
inline Ipopt::SmartPtr<Ipopt::IpoptApplication> ipopt_application(const SolverOptions& options) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", options.primal_tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", options.primal_tolerance);
  app->Options()->SetNumericValue("dual_inf_tol", options.dual_tolerance);
  app->Options()->SetNumericValue("compl_inf_tol", options.complementarity_tolerance);
  app->Options()->SetNumericValue("acceptable_tol", options.primal_tolerance);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);  // equalities exactly, not +-1e-8
  app->Options()->SetNumericValue("warm_start_bound_push", 1e-9);
  app->Options()->SetNumericValue("warm_start_slack_bound_push", 1e-9);
  app->Options()->SetNumericValue("warm_start_mult_bound_push", 1e-9);
  if (std::isfinite(options.deadline_seconds))
    app->Options()->SetNumericValue("max_cpu_time", options.deadline_seconds);
  if (app->Initialize() != Ipopt::Solve_Succeeded) return nullptr;
  return app;
}

/// From here on, solves start at the given point and multipliers, with a small barrier.
inline void ipopt_warm_start(Ipopt::IpoptApplication& app) {
  app.Options()->SetStringValue("warm_start_init_point", "yes");
  app.Options()->SetNumericValue("mu_init", 1e-9);
}

inline SolveStatus solve_status(Ipopt::SolverReturn status) {
  switch (status) {
    case Ipopt::SUCCESS:
      return SolveStatus::converged;
    case Ipopt::MAXITER_EXCEEDED:
      return SolveStatus::iteration_limit;
    case Ipopt::CPUTIME_EXCEEDED:
      return SolveStatus::deadline;
    case Ipopt::LOCAL_INFEASIBILITY:
      return SolveStatus::locally_infeasible;
    default:
      return SolveStatus::numerical_failure;
  }
}

}  // namespace dmoc::planner::detail
