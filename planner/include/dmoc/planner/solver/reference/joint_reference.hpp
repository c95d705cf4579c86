// The centralized reference for a fleet: K vehicles' problems (18) as one NLP, with
// pairwise separation rows between them, solved by IPOPT. It is what the decentralized
// planners (each against its neighbours' broadcast plans) are measured against: the
// least total cost of plans that keep every pair apart.
//
// The vehicles share N and h, so their knots are simultaneous and a pair row compares
// knot k with knot k (and points between, on the segments' chords): h_a = h_0 is a row.
// Different flight lengths then share one duration, which makes the reference's cost
// an upper bound on the joint optimum with free durations; for fleets of equal
// distances (the circle swap) it is the natural choice.
//
// Pair row at instant (k, s), d = (1 - s)(p_a,k - p_b,k) + s (p_a,k+1 - p_b,k+1):
//   g = (|S d|^2 - D^2) / (2 D) >= 0,  S = diag(1, 1, 1 / vertical_scale),
// which is |S d| - D to first order near the boundary, smooth everywhere (also at d = 0).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dmoc/planner/solver/solver.hpp"

namespace dmoc::planner {

struct JointSeparation {
  double distance = 2.4;  ///< D: what |S (p_a - p_b)| must reach (m), d_v plus both hulls
  double vertical_scale = 2.0;
  int between = 3;  ///< rows at this many evenly spaced points inside each segment
};

/// The joint NLP over right-trivialized variables, vehicle after vehicle: vehicle a's
/// variables at variable_offset(a) in its own layout, its rows at row_offset(a) (its
/// equalities, then its inequalities), then K - 1 rows h_a - h_0 = 0, then the pair rows
/// (pairs a < b in order, instants in time order). Allocates at construction only.
class JointNlp {
 public:
  /// Every problem must have the same N and transcription (is_valid each); K >= 2.
  JointNlp(std::span<const ProblemDefinition> problems, const JointSeparation& separation);
  ~JointNlp();

  /// Why the problems cannot be joined; empty when they can (then the rest is usable).
  const std::string& error() const { return error_; }
  int vehicles() const { return static_cast<int>(nlps_.size()); }
  const TrajectoryNlp& vehicle(int a) const { return *nlps_[static_cast<std::size_t>(a)]; }
  int variable_offset(int a) const { return variable_offset_[static_cast<std::size_t>(a)]; }
  int row_offset(int a) const { return row_offset_[static_cast<std::size_t>(a)]; }
  int variable_count() const { return variable_count_; }
  int row_count() const { return row_count_; }
  int link_row(int a) const { return link_row_ + a - 1; }  ///< h_a - h_0, a >= 1
  int pair_row_count() const { return pair_rows_; }
  int instants() const { return instants_; }  ///< pair rows per pair
  /// The instant i of a pair: knot k and fraction s of segment k.
  void instant(int i, int& k, double& s) const;

  /// Row bounds: 0 <= row <= 0 for equalities, 0 <= row for inequalities.
  bool is_equality(int row) const { return row_is_equality_[static_cast<std::size_t>(row)]; }
  const std::vector<Entry>& jacobian_pattern() const { return jacobian_pattern_; }
  /// Upper triangle, duplicates summed.
  const std::vector<Entry>& hessian_pattern() const { return hessian_pattern_; }
  /// Where vehicle a's own entries start in the Jacobian / Hessian values (contiguous).
  int jacobian_offset(int a) const { return jacobian_offset_[static_cast<std::size_t>(a)]; }
  int hessian_offset(int a) const { return hessian_offset_[static_cast<std::size_t>(a)]; }

  double cost(std::span<const Trajectory> x) const;
  void cost_gradient(std::span<const Trajectory> x, std::span<double> gradient) const;
  Status evaluate_rows(std::span<const Trajectory> x, std::span<double> rows) const;
  Status evaluate_jacobian(std::span<const Trajectory> x, std::span<double> values) const;
  /// sigma * Hessian(cost) + sum y_i Hessian(row_i).
  Status evaluate_hessian(std::span<const Trajectory> x, double sigma, std::span<const double> y,
                          std::span<double> values) const;
  /// The least |S d| over every pair and instant, and which pair.
  double closest(std::span<const Trajectory> x, int* a = nullptr, int* b = nullptr) const;

 private:
  // The instant's chord coefficients on p_a,k, p_a,k+1, p_b,k, p_b,k+1.
  void coefficients(int i, int& k, double c[4]) const;
  Vector3 chord(std::span<const Trajectory> x, int a, int b, int i) const;
  /// f(a, b, i, row) for every pair a < b and instant i, in row order.
  template <class F>
  void for_each_pair_instant(F&& f) const {
    int row = pair_row_;
    for (int a = 0; a < vehicles(); ++a)
      for (int b = a + 1; b < vehicles(); ++b)
        for (int i = 0; i < instants_; ++i, ++row)
          f(a, b, i, row);
  }
  Vector3 downwash_squared() const;  ///< S^2's diagonal
  double pair_distance() const;      ///< D, kept above 0

  std::string error_;
  JointSeparation separation_;
  std::vector<std::unique_ptr<TrajectoryNlp>> nlps_;
  std::vector<int> variable_offset_, row_offset_, jacobian_offset_, hessian_offset_;
  std::vector<char> row_is_equality_;
  std::vector<Entry> jacobian_pattern_, hessian_pattern_;
  int variable_count_ = 0, row_count_ = 0, link_row_ = 0, pair_row_ = 0, pair_rows_ = 0;
  int instants_ = 0;
};

struct JointSolveSummary {
  SolveSummary summary;       ///< the joint NLP's: status, IPOPT iterations, total cost
  std::vector<double> costs;  ///< each vehicle's cost (18) at the solution
  double closest = 0.0;       ///< the least |S d| over pairs and instants (m)
  int closest_a = -1, closest_b = -1;
};

/// Solves the joint NLP from x (one trajectory per problem, the same N; in: the initial
/// guess, out: the solution) with IPOPT, exact Hessian, tolerances from options, rounds
/// re-centring the charts as solve_with_ipopt does. Allocates: not for the real-time path.
JointSolveSummary solve_jointly_with_ipopt(std::span<const ProblemDefinition> problems,
                                           std::span<Trajectory> x,
                                           const JointSeparation& separation,
                                           const SolverOptions& options);

}  // namespace dmoc::planner
