// Exact re-integration of a plan: its controls, h and the measured initial state give
// every R_k, p_k and Omega_k through the discrete equations themselves (the Legendre
// initial step of section IV, then (16), (10), (17)), so a real-time iterate that holds
// the dynamics only to first order becomes a plan that holds them to round-off.
#pragma once

#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::planner {

/// Recomputes x's states from x's u, alpha, h and the problem's initial state
/// (R_initial, p_initial and, as the instantaneous velocities at t_0, Omega_initial and
/// velocity_initial) with the problem's vehicle model. Allocation-free. On error x's
/// states are left partly recomputed.
Status reintegrate(const ProblemDefinition& problem, Trajectory& x,
                   SimulationReport* report = nullptr);

}  // namespace dmoc::planner
