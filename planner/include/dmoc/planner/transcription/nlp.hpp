// The NLP of problem (18) over tangent variables: cost, constraints, sparse Jacobian and
// exact Hessian of the Lagrangian, each with a pattern fixed at configuration. All
// backends (the SQP, IPOPT, NLopt) evaluate through this class.
#pragma once

#include <span>
#include <vector>

#include "dmoc/core/status.hpp"
#include "dmoc/planner/problem/constraint_rows.hpp"
#include "dmoc/planner/problem/problem.hpp"
#include "dmoc/planner/transcription/solve_profile.hpp"

namespace dmoc::planner {

struct Entry {
  int row;
  int col;
};

/// Writes dense blocks either as (row, col) pattern entries or as values, in one order,
/// so that the pattern and the values can never disagree.
class BlockWriter {
 public:
  explicit BlockWriter(std::vector<Entry>* pattern) : pattern_(pattern) {}
  explicit BlockWriter(std::span<double> values) : values_(values) {}

  template <class M>
  void block(int row, int col, const M& m) {
    for (int j = 0; j < m.cols(); ++j)
      for (int i = 0; i < m.rows(); ++i)
        put(row + i, col + j, m(i, j));
  }
  void diagonal(int row, int col, double value, int count) {
    for (int i = 0; i < count; ++i)
      put(row + i, col + i, value);
  }
  void scalar(int row, int col, double value) { put(row, col, value); }
  /// Hessian block at variable offsets (row, col), kept in the upper triangle: a block
  /// with row == col writes its upper part, row > col is written transposed.
  template <class M>
  void symmetric(int row, int col, const M& m) {
    for (int j = 0; j < m.cols(); ++j) {
      for (int i = 0; i < m.rows(); ++i) {
        const int r = row + i, c = col + j;
        if (row == col && r > c) continue;
        if (r <= c)
          put(r, c, m(i, j));
        else
          put(c, r, m(i, j));
      }
    }
  }
  std::size_t size() const { return cursor_; }

 private:
  void put(int row, int col, double value) {
    if (pattern_)
      pattern_->push_back({row, col});
    else
      values_[cursor_] = value;
    ++cursor_;
  }
  std::vector<Entry>* pattern_ = nullptr;
  std::span<double> values_;
  std::size_t cursor_ = 0;
};

class TrajectoryNlp {
 public:
  /// Sizes the pattern for problem.N; allocates (construction time, not the hot path).
  explicit TrajectoryNlp(const ProblemDefinition& problem);

  const ProblemDefinition& problem() const { return problem_; }
  /// Replaces boundary conditions, weights, obstacles and bound values for the same N and
  /// the same constraint set (same counts); returns invalid_size otherwise. No allocation.
  Status update(const ProblemDefinition& problem);
  /// Replaces only the initial state (R_initial, p_initial, Omega_initial,
  /// velocity_initial), as a measured state does between the two phases of a real-time
  /// iteration. No allocation.
  void set_initial_state(const BoundaryConditions& measured);

  const VariableLayout& variables() const { return variables_; }
  /// The rows, described once (constraint_rows.hpp).
  const ConstraintRows& rows() const { return rows_; }
  int variable_count() const { return variables_.size(); }
  int equality_count() const { return rows_.equality_count(); }
  int inequality_count() const { return rows_.inequality_count(); }
  /// Jacobian pattern: equality rows first, then inequality rows offset by equality_count().
  const std::vector<Entry>& jacobian_pattern() const { return jacobian_pattern_; }
  /// Upper-triangle Hessian pattern (duplicates allowed; values are summed).
  const std::vector<Entry>& hessian_pattern() const { return hessian_pattern_; }
  /// Bounds on tangent variables (+-inf where unbounded); only u, alpha, h are bounded.
  std::span<const double> lower_bounds() const { return lower_; }
  std::span<const double> upper_bounds() const { return upper_; }
  /// Indices of bounded variables, and which side.
  std::span<const int> lower_bounded() const { return lower_bounded_; }
  std::span<const int> upper_bounded() const { return upper_bounded_; }
  /// Inequality rows (0-based among the inequalities) of terrain clearance, at knots and
  /// midpoints, and of separation from other vehicles: the rows a window solve makes
  /// elastic (the exact checks decide what is flown).
  std::span<const int> elastic_rows() const { return elastic_rows_; }

  /// Euclidean value of variable i (delta slots read as 0: they are steps from R_k).
  double value(const Trajectory& x, int i) const;
  /// to = from (+) step * dx: R_k cay(step delta_k), others added. Allocation-free.
  void retract(const Trajectory& from, std::span<const double> dx, double step,
               Trajectory& to) const;

  double cost(const Trajectory& x) const;
  void cost_gradient(const Trajectory& x, std::span<double> gradient) const;
  /// c: equality residuals, g: inequality values (feasible when g >= 0).
  Status evaluate_constraints(const Trajectory& x, std::span<double> c, std::span<double> g) const;
  /// Only the initial rows of c (rows().initial_rows(): R_0, p_0 and the initial
  /// velocities): what a new measured state changes. Allocation-free.
  Status evaluate_initial_rows(const Trajectory& x, std::span<double> c) const;
  Status evaluate_jacobian(const Trajectory& x, std::span<double> values) const;
  /// sigma * Hessian(f) + sum y_i Hessian(c_i) + sum y_j Hessian(g_j), y = [y_c; y_g].
  Status evaluate_hessian(const Trajectory& x, double sigma, std::span<const double> y,
                          std::span<double> values) const;

  /// max(|c|_inf, max(-g)) at x using the given buffers; +inf when evaluation fails.
  double max_violation(const Trajectory& x, std::span<double> c, std::span<double> g) const;

  /// The straight-line initial guess of the scenarios.
  void initial_guess(Trajectory& x) const;

  /// Evaluations add their time to `profile` by category (null: none, no clock read).
  void set_profile(SolveProfile* profile) { profile_ = profile; }
  SolveProfile* profile() const { return profile_; }

 private:
  void write_jacobian(const Trajectory& x, BlockWriter& writer, Status& status) const;
  // The dynamics rows of each transcription: DMOC with tau = Map (nlp.cpp), trapezoidal
  // collocation (nlp_collocation.cpp).
  template <class Map>
  Status write_dmoc_values(const Trajectory& x, std::span<double> c) const;
  template <class Map>
  void write_dmoc_jacobian(const Trajectory& x, BlockWriter& writer, Status& status) const;
  template <class Map>
  void write_dmoc_hessian(const Trajectory& x, std::span<const double> y,
                          BlockWriter& writer) const;
  Status write_collocation_values(const Trajectory& x, std::span<double> c) const;
  void write_collocation_jacobian(const Trajectory& x, BlockWriter& writer, Status& status) const;
  void write_collocation_hessian(const Trajectory& x, std::span<const double> y,
                                 BlockWriter& writer) const;
  // Hermite-Simpson (nlp_hermite_simpson.cpp).
  Status write_hermite_simpson_values(const Trajectory& x, std::span<double> c) const;
  void write_hermite_simpson_jacobian(const Trajectory& x, BlockWriter& writer,
                                      Status& status) const;
  void write_hermite_simpson_hessian(const Trajectory& x, std::span<const double> y,
                                     BlockWriter& writer) const;
  void write_hessian(const Trajectory& x, double sigma, std::span<const double> y,
                     BlockWriter& writer) const;
  // sigma * Hessian(f) (nlp_cost.cpp).
  void write_cost_hessian(const Trajectory& x, double sigma, BlockWriter& writer) const;
  // The inequality rows (nlp_inequalities.cpp), in one order for all three.
  void write_inequality_values(const Trajectory& x, std::span<double> g) const;
  void write_inequality_jacobian(const Trajectory& x, BlockWriter& writer) const;
  void write_inequality_hessian(const Trajectory& x, std::span<const double> y,
                                BlockWriter& writer) const;
  // The rows initial_velocity_exact (final = false) or final_velocity_exact (final = true)
  // (nlp_boundary.cpp).
  void write_end_velocity_values(const Trajectory& x, bool final, std::span<double> c) const;
  void write_end_velocity_jacobian(const Trajectory& x, bool final, BlockWriter& writer) const;
  void write_end_velocity_hessian(const Trajectory& x, bool final, std::span<const double> y,
                                  BlockWriter& writer) const;
  void set_bounds();
  // The held rows: u_0, alpha_0 (held_controls), h (held_duration) (nlp_boundary.cpp).
  void held_values(double values[5]) const;
  void write_held_values(const Trajectory& x, std::span<double> c) const;
  void write_held_jacobian(BlockWriter& writer) const;

  ProblemDefinition problem_;
  VariableLayout variables_;
  ConstraintRows rows_;
  std::vector<Entry> jacobian_pattern_;
  std::vector<Entry> hessian_pattern_;
  std::vector<double> lower_, upper_;
  std::vector<int> lower_bounded_, upper_bounded_;
  std::vector<int> elastic_rows_;
  SolveProfile* profile_ = nullptr;  // not owned
};

}  // namespace dmoc::planner
