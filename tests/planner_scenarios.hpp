// Scenarios A and B built in code (the YAML files are tested to match).
#pragma once

#include <gtest/gtest.h>

#include "dmoc/planner/problem/problem.hpp"
#include "dmoc/planner/solver/solver.hpp"

namespace dmoc::testing {

inline planner::ProblemDefinition scenario_a(int N) {
  planner::ProblemDefinition P;
  P.N = N;
  P.boundary.p_final = Vector3(10, 5, 2);
  return P;
}

inline planner::ProblemDefinition scenario_b(int N) {
  planner::ProblemDefinition P = scenario_a(N);
  const Vector3 d = P.boundary.p_final - P.boundary.p_initial;
  const Vector3 n = Vector3(-d.y(), d.x(), 0).normalized();
  const double placement[3][2] = {{0.25, 0.3}, {0.5, -0.3}, {0.75, 0.3}};
  for (int j = 0; j < 3; ++j) {
    P.spheres[j].center = P.boundary.p_initial + placement[j][0] * d + placement[j][1] * n;
    P.spheres[j].radius = 2.0;  // |p_k - c_j| >= 2.0 (spheres of radius 1.5 plus margin)
  }
  P.sphere_count = 3;
  P.floor = {true, 0.5, 0.5, 0.4, -1.0};
  return P;
}

/// Scenario A at N knots, solved from its straight-line guess.
inline planner::Trajectory solved_a(int N) {
  planner::InteriorPointSolver solver(scenario_a(N));
  planner::Trajectory x(N);
  solver.nlp().initial_guess(x);
  EXPECT_EQ(solver.solve(x).status, planner::SolveStatus::converged);
  return x;
}

}  // namespace dmoc::testing
