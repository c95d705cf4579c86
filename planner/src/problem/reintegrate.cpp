#include "dmoc/planner/problem/reintegrate.hpp"

namespace dmoc::planner {

Status reintegrate(const ProblemDefinition& problem, Trajectory& x, SimulationReport* report) {
  if (x.N < 1 || x.capacity() < x.N) return Status::invalid_size;
  const BoundaryConditions& b = problem.boundary;
  x.knots[0].R = b.R_initial;
  x.knots[0].p = b.p_initial;
  StepResult first;
  const Status status =
      initial_step<Cayley>(problem.vehicle, x.knots[0], x.knots[1].u, x.knots[1].alpha,
                           b.Omega_initial, b.velocity_initial, x.h, NewtonOptions{}, first);
  if (status != Status::ok) return status;
  x.Omega[0] = first.Omega;
  x.knots[1].p = first.p_next;
  return simulate<Cayley>(problem.vehicle, std::span<Knot>(x.knots.data(), x.N + 1),
                          std::span<Vector3>(x.Omega.data(), x.N), x.h, NewtonOptions{}, report);
}

}  // namespace dmoc::planner
