// The NLP evaluated densely for finite-difference checks of its derivatives.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "dmoc/core/so3.hpp"
#include "dmoc/planner/transcription/nlp.hpp"

namespace dmoc::testing {

using planner::Trajectory;
using planner::TrajectoryNlp;

// A point near the straight-line guess with every variable disturbed, so no term is zero.
inline Trajectory disturbed_guess(const TrajectoryNlp& nlp, std::mt19937& random) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Trajectory x(nlp.problem().N);
  nlp.initial_guess(x);
  for (int k = 0; k <= x.N; ++k) {
    Knot& knot = x.knots[k];
    knot.R = knot.R * so3::cay(0.3 * Vector3(uniform(random), uniform(random), uniform(random)));
    knot.p += 0.3 * Vector3(uniform(random), uniform(random), uniform(random));
    knot.u += Vector2(2.0 * uniform(random), 0.5 * uniform(random));
    knot.alpha += 0.2 * Vector2(uniform(random), uniform(random));
    if (k < x.N || x.knot_velocities())
      x.Omega[k] = Vector3(uniform(random), uniform(random), uniform(random));
    if (x.knot_velocities()) x.v[k] += Vector3(uniform(random), uniform(random), uniform(random));
  }
  return x;
}

inline Eigen::MatrixXd dense_jacobian(const TrajectoryNlp& nlp, const Trajectory& x) {
  std::vector<double> values(nlp.jacobian_pattern().size());
  EXPECT_EQ(nlp.evaluate_jacobian(x, values), Status::ok);
  Eigen::MatrixXd J =
      Eigen::MatrixXd::Zero(nlp.equality_count() + nlp.inequality_count(), nlp.variable_count());
  for (std::size_t e = 0; e < values.size(); ++e) {
    J(nlp.jacobian_pattern()[e].row, nlp.jacobian_pattern()[e].col) += values[e];
  }
  return J;
}

inline Eigen::VectorXd all_constraints(const TrajectoryNlp& nlp, const Trajectory& x) {
  std::vector<double> c(nlp.equality_count()), g(nlp.inequality_count());
  EXPECT_EQ(nlp.evaluate_constraints(x, c, g), Status::ok);
  Eigen::VectorXd out(c.size() + g.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    out[i] = c[i];
  for (std::size_t i = 0; i < g.size(); ++i)
    out[c.size() + i] = g[i];
  return out;
}

// The Hessian of sigma f + y^T [c; g] from its sparse pattern, both triangles.
inline Eigen::MatrixXd dense_hessian(const TrajectoryNlp& nlp, const Trajectory& x, double sigma,
                                     const std::vector<double>& y) {
  const int n = nlp.variable_count();
  std::vector<double> values(nlp.hessian_pattern().size());
  EXPECT_EQ(nlp.evaluate_hessian(x, sigma, y, values), Status::ok);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t e = 0; e < values.size(); ++e) {
    const planner::Entry entry = nlp.hessian_pattern()[e];
    EXPECT_LE(entry.row, entry.col);
    H(entry.row, entry.col) += values[e];
    if (entry.row != entry.col) H(entry.col, entry.row) += values[e];
  }
  return H;
}

// The same by central differences (step e) of the Lagrangian's gradient in tangent
// coordinates, symmetrized.
inline Eigen::MatrixXd numeric_hessian(const TrajectoryNlp& nlp, const Trajectory& x, double sigma,
                                       const std::vector<double>& y, double e = 1e-5) {
  const int n = nlp.variable_count(), m = nlp.equality_count() + nlp.inequality_count();
  auto lagrangian_gradient = [&](const Trajectory& point) {
    std::vector<double> g(n);
    nlp.cost_gradient(point, g);
    Eigen::VectorXd out = sigma * Eigen::Map<Eigen::VectorXd>(g.data(), n);
    out += dense_jacobian(nlp, point).transpose() * Eigen::Map<const Eigen::VectorXd>(y.data(), m);
    return out;
  };
  Eigen::MatrixXd numeric(n, n);
  Trajectory plus(x.N), minus(x.N);
  std::vector<double> direction(n, 0.0);
  for (int i = 0; i < n; ++i) {
    direction[i] = 1.0;
    nlp.retract(x, direction, e, plus);
    nlp.retract(x, direction, -e, minus);
    direction[i] = 0.0;
    numeric.col(i) = (lagrangian_gradient(plus) - lagrangian_gradient(minus)) / (2 * e);
  }
  return 0.5 * (numeric + numeric.transpose());
}

// The Jacobian of [c; g] by central differences (step e).
inline Eigen::MatrixXd numeric_jacobian(const TrajectoryNlp& nlp, const Trajectory& x,
                                        double e = 1e-6) {
  const int n = nlp.variable_count();
  Eigen::MatrixXd numeric(nlp.equality_count() + nlp.inequality_count(), n);
  Trajectory plus(x.N), minus(x.N);
  std::vector<double> direction(n, 0.0);
  for (int i = 0; i < n; ++i) {
    direction[i] = 1.0;
    nlp.retract(x, direction, e, plus);
    nlp.retract(x, direction, -e, minus);
    direction[i] = 0.0;
    numeric.col(i) = (all_constraints(nlp, plus) - all_constraints(nlp, minus)) / (2 * e);
  }
  return numeric;
}

}  // namespace dmoc::testing
