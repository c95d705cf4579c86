// What a pilot sees in a plan: how far it tilts, how fast it flies and turns, how much it
// flies sideways, and whether its controls chatter (alternate from knot to knot), as
// coarse optima of (18) can.
// Allocation-free.
#pragma once

#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::planner {

struct PlanShape {
  double max_tilt = 0.0;      ///< rad, largest angle between body z and world z at a knot
  double max_sideslip = 0.0;  ///< m/s, largest |e2 . R_k^T (p_{k+1} - p_k)| / h
  double max_speed = 0.0;     ///< m/s, largest |p_{k+1} - p_k| / h
  double max_rate = 0.0;      ///< rad/s, largest |Omega_k| (k < N)
  /// Fractions of the control differences z_{k+1} - z_k whose neighbours on both sides
  /// have the other sign (a zig-zag; steps below 1e-3 of the bound count as none): 0 for
  /// controls smooth over the knot spacing, 1 for controls that alternate every knot.
  double u_psi_alternation = 0.0;
  double alpha_r_alternation = 0.0;
  double u_psi_at_bound = 0.0;  ///< fraction of knots with |u_psi| within 1 % of its bound
};

PlanShape plan_shape(const HelicopterParameters& vehicle, const Trajectory& x);

}  // namespace dmoc::planner
