// The chart R_k = R_ref,k cay(delta_k) in which the reference solvers (IPOPT, NLopt) see
// problem (18) as an NLP over R^n. Derivatives in the chart follow from the
// right-trivialized ones through T_k = dcay(-delta_k) (R_ref cay(delta + e) =
// R cay(dcay(-delta) e)). The Hessian is mapped as T^T H T; the terms with first
// derivatives times the curvature of the chart are dropped, which is exact at a KKT
// point (the Lagrangian gradient vanishes there), so Newton convergence is kept.
// The chart is re-centred (R_ref <- R, delta <- 0) between solves.
#pragma once

#include <span>
#include <vector>

#include "dmoc/planner/transcription/nlp.hpp"

namespace dmoc::planner {

class Chart {
 public:
  explicit Chart(const TrajectoryNlp& nlp);

  /// Sets the reference to x (delta = 0) and writes the chart coordinates of x.
  void recenter(const Trajectory& x, std::span<double> coordinates);
  /// The trajectory at chart coordinates.
  void to_trajectory(std::span<const double> coordinates, Trajectory& x) const;

  /// Right-trivialized Jacobian values (nlp pattern order) -> chart values, in place.
  void map_jacobian(std::span<const double> coordinates, std::span<double> values) const;
  /// Right-trivialized Hessian values (nlp pattern order) -> chart values, in place.
  void map_hessian(std::span<const double> coordinates, std::span<double> values) const;

 private:
  // Entries of one row (Jacobian) or one block pair (Hessian) over delta_k columns.
  struct Group {
    int row_knot = -1;                    // Hessian: knot of the delta rows, -1 for a scalar row
    int col_knot = -1;                    // knot of the delta columns, -1 for a scalar column
    std::vector<int> entries;             // positions in the value array
    std::vector<std::pair<int, int>> at;  // (i, j) inside the small dense block
  };
  Matrix3 T(std::span<const double> coordinates, int k) const;
  const TrajectoryNlp& nlp_;
  Trajectory reference_;
  std::vector<Group> jacobian_groups_, hessian_groups_;
};

}  // namespace dmoc::planner
