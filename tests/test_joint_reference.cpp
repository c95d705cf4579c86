// The centralized reference: the joint NLP's pair and link rows against finite
// differences, and two vehicles swapping head-on solved jointly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dmoc/planner/solver/reference/joint_reference.hpp"
#include "dmoc/planner/solver/reference/reference_solvers.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

// Vehicle 0 flies +x, vehicle 1 the other way along the same line.
std::vector<ProblemDefinition> head_on(int N) {
  std::vector<ProblemDefinition> problems(2, dmoc::testing::scenario_a(N));
  problems[0].boundary.p_initial = Vector3(0, 0, 2);
  problems[0].boundary.p_final = Vector3(12, 0, 2);
  problems[1].boundary.p_initial = Vector3(12, 0, 2);
  problems[1].boundary.p_final = Vector3(0, 0, 2);
  return problems;
}

// Each path moved to its right by up to `offset` (negative: left) mid-flight.
void deflect(Trajectory& t, double offset) {
  const Vector3 along = t.knots[t.N].p - t.knots[0].p;
  const Vector3 right = Vector3(along.y(), -along.x(), 0.0).normalized();
  for (int k = 0; k <= t.N; ++k)
    t.knots[k].p += offset * std::sin(M_PI * k / t.N) * right;
}

void deflect(std::vector<Trajectory>& x, double offset) {
  for (Trajectory& t : x)
    deflect(t, offset);
}

// Each vehicle alone, the least cost of three starts: the straight line, and bent to
// either side (a helicopter's least-effort path between two points is not the straight
// one: this one's bends 0.3 m sideways, and the straight solution is a saddle).
std::vector<Trajectory> solo(const std::vector<ProblemDefinition>& problems,
                             std::vector<double>& costs) {
  std::vector<Trajectory> x;
  for (const ProblemDefinition& P : problems) {
    double best = std::numeric_limits<double>::infinity();
    x.emplace_back(P.N);
    for (double offset : {0.0, 1.5, -1.5}) {
      Trajectory t(P.N);
      TrajectoryNlp(P).initial_guess(t);
      deflect(t, offset);
      const SolveSummary s = solve_with_ipopt(P, t, SolverOptions{});
      EXPECT_EQ(s.status, SolveStatus::converged);
      if (s.cost < best) {
        best = s.cost;
        x.back().assign(t);
      }
    }
    costs.push_back(best);
  }
  return x;
}

TEST(JointReference, PairAndLinkRowsMatchFiniteDifferences) {
  const std::vector<ProblemDefinition> problems = head_on(6);
  JointSeparation separation;
  separation.distance = 2.0;
  separation.between = 2;
  const JointNlp nlp(problems, separation);
  ASSERT_TRUE(nlp.error().empty()) << nlp.error();
  std::vector<double> costs;
  std::vector<Trajectory> x = solo(problems, costs);
  deflect(x, 0.7);
  x[0].knots[3].p.z() += 0.4;  // vertical offsets, scaled by the downwash metric
  x[1].h *= 1.1;               // the link row away from 0
  const int n = nlp.variable_count(), m = nlp.row_count();
  const int first = nlp.link_row(1);  // the link and pair rows, after the vehicles'
  std::vector<double> values(nlp.jacobian_pattern().size());
  ASSERT_EQ(nlp.evaluate_jacobian(x, values), Status::ok);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  for (std::size_t e = 0; e < values.size(); ++e)
    J(nlp.jacobian_pattern()[e].row, nlp.jacobian_pattern()[e].col) += values[e];
  std::vector<double> y(static_cast<std::size_t>(m), 0.0);
  for (int i = first; i < m; ++i)
    y[static_cast<std::size_t>(i)] = std::cos(0.7 * i);
  std::vector<double> hessian(nlp.hessian_pattern().size());
  ASSERT_EQ(nlp.evaluate_hessian(x, 0.0, y, hessian), Status::ok);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t e = 0; e < hessian.size(); ++e) {
    const Entry& entry = nlp.hessian_pattern()[e];
    H(entry.row, entry.col) += hessian[e];
    if (entry.row != entry.col) H(entry.col, entry.row) += hessian[e];
  }
  // Central differences over every Euclidean p and h of both vehicles.
  std::vector<double> plus(static_cast<std::size_t>(m)), minus(static_cast<std::size_t>(m));
  std::vector<double> grad_plus(values.size()), grad_minus(values.size());
  const double eps = 1e-6;
  double worst_jacobian = 0.0, worst_hessian = 0.0;
  int checked = 0;
  for (int a = 0; a < 2; ++a) {
    const VariableLayout& v = nlp.vehicle(a).variables();
    for (int k = 0; k <= v.N + 1; ++k) {
      for (int j = 0; j < (k <= v.N ? 3 : 1); ++j) {
        double* value = k <= v.N ? &x[a].knots[k].p[j] : &x[a].h;
        const int column = nlp.variable_offset(a) + (k <= v.N ? v.p(k) + j : v.h());
        const double saved = *value;
        *value = saved + eps;
        ASSERT_EQ(nlp.evaluate_rows(x, plus), Status::ok);
        ASSERT_EQ(nlp.evaluate_jacobian(x, grad_plus), Status::ok);
        *value = saved - eps;
        ASSERT_EQ(nlp.evaluate_rows(x, minus), Status::ok);
        ASSERT_EQ(nlp.evaluate_jacobian(x, grad_minus), Status::ok);
        *value = saved;
        Eigen::VectorXd lagrangian_change = Eigen::VectorXd::Zero(n);
        for (std::size_t e = 0; e < values.size(); ++e) {
          const Entry& entry = nlp.jacobian_pattern()[e];
          lagrangian_change(entry.col) +=
              y[static_cast<std::size_t>(entry.row)] * (grad_plus[e] - grad_minus[e]) / (2 * eps);
        }
        for (int i = first; i < m; ++i) {
          const double fd = (plus[i] - minus[i]) / (2 * eps);
          worst_jacobian = std::max(worst_jacobian, std::abs(fd - J(i, column)));
        }
        // Only the p and h columns: the rows' Hessian lives there.
        for (int b = 0; b < 2; ++b) {
          const VariableLayout& w = nlp.vehicle(b).variables();
          for (int l = 0; l <= w.N; ++l)
            for (int i = 0; i < 3; ++i) {
              const int row = nlp.variable_offset(b) + w.p(l) + i;
              worst_hessian =
                  std::max(worst_hessian, std::abs(lagrangian_change(row) - H(row, column)));
            }
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 2 * (3 * 7 + 1));
  EXPECT_LT(worst_jacobian, 1e-7);
  EXPECT_LT(worst_hessian, 1e-6);
  // The pair rows are nonzero where the vehicles are: the check is not of zeros.
  EXPECT_GT(J.bottomRows(nlp.pair_row_count()).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_GT(H.cwiseAbs().maxCoeff(), 0.1);
}

TEST(JointReference, TwoVehiclesHeadOnPassAtTheDistanceAndPayForIt) {
  const std::vector<ProblemDefinition> problems = head_on(16);
  JointSeparation separation;
  separation.distance = 2.4;
  std::vector<double> solo_costs;
  std::vector<Trajectory> x = solo(problems, solo_costs);
  const JointNlp nlp(problems, separation);
  ASSERT_TRUE(nlp.error().empty());
  ASSERT_LT(nlp.closest(x), 1.0);  // alone, they pass closer than the distance
  deflect(x, 1.5);
  const JointSolveSummary joint =
      solve_jointly_with_ipopt(problems, x, separation, SolverOptions{});
  ASSERT_EQ(joint.summary.status, SolveStatus::converged);
  EXPECT_LT(joint.summary.max_violation, 1e-7);  // dynamics, links and pairs
  EXPECT_NEAR(x[0].h, x[1].h, 1e-9);
  // The pair rows bind: the closest instant is at the distance, not beyond it.
  EXPECT_GT(joint.closest, separation.distance - 1e-6);
  EXPECT_LT(joint.closest, separation.distance + 1e-3);
  EXPECT_EQ(joint.closest_a, 0);
  EXPECT_EQ(joint.closest_b, 1);
  ASSERT_EQ(joint.costs.size(), 2u);
  EXPECT_NEAR(joint.costs[0] + joint.costs[1], joint.summary.cost, 1e-9 * joint.summary.cost);
  // Passing costs more than flying alone, and by a fraction, not a multiple.
  const double solo_total = solo_costs[0] + solo_costs[1];
  EXPECT_GT(joint.summary.cost, solo_total);
  EXPECT_LT(joint.summary.cost, 1.5 * solo_total);
  // By symmetry each pays the same.
  EXPECT_NEAR(joint.costs[0], joint.costs[1], 1e-4 * joint.costs[0]);
}

TEST(JointReference, RefusesProblemsThatCannotBeJoined) {
  std::vector<ProblemDefinition> problems = head_on(8);
  problems[1].N = 10;
  EXPECT_FALSE(JointNlp(problems, {}).error().empty());
  EXPECT_FALSE(JointNlp(std::span(problems).first(1), {}).error().empty());
  problems[1].N = 8;
  EXPECT_TRUE(JointNlp(problems, {}).error().empty());
  std::vector<Trajectory> x(2, Trajectory(8));
  x[1].N = 7;
  EXPECT_EQ(solve_jointly_with_ipopt(problems, x, {}, {}).summary.status,
            SolveStatus::invalid_input);
}

}  // namespace
