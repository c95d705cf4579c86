// The KKT matrix K = [W + Sigma_x + delta_w I, A^T; A, -D - delta_c I] in a pattern fixed
// at construction, ordered once by AMD and factorized by SuiteSparse LDL (no pivoting:
// K is made quasi-definite by the inertia correction delta_w and the regularization
// delta_c), with iterative refinement that removes delta_c from the solution.
#pragma once

#include <span>
#include <vector>

#include "dmoc/planner/transcription/nlp.hpp"
#include "dmoc/planner/transcription/solve_profile.hpp"

namespace dmoc::planner {

struct FactorizationResult {
  bool ok = false;   ///< no zero pivot
  int positive = 0;  ///< pivots > 0 (inertia: want n)
  int negative = 0;  ///< pivots < 0 (inertia: want m)
};

class KktSystem {
 public:
  /// n primal, m dual rows; patterns as produced by TrajectoryNlp. Allocates.
  KktSystem(int n, int m, std::span<const Entry> hessian_pattern,
            std::span<const Entry> jacobian_pattern);

  int primal_size() const { return n_; }
  int dual_size() const { return m_; }
  int dimension() const { return n_ + m_; }
  /// Nonzeros of L after the symbolic analysis (fill).
  int factor_nonzeros() const { return static_cast<int>(Li_.size()); }

  /// Assembles K (without delta_w, delta_c) from values in pattern order, the primal
  /// diagonal (n) added to W and the dual diagonal (m) entered as -D.
  void assemble(std::span<const double> hessian_values, std::span<const double> jacobian_values,
                std::span<const double> primal_diagonal, std::span<const double> dual_diagonal);

  /// Factorizes K + diag((delta_w + epsilon_w) I, -delta_c I). delta_w is the inertia
  /// correction (part of the system solved); epsilon_w and delta_c are numerical
  /// regularizations that make K quasi-definite and are removed by refinement.
  FactorizationResult factorize(double delta_w, double epsilon_w, double delta_c);

  /// Solves (K + diag(delta_w I, 0)) x = b with the factor of the regularized matrix and
  /// up to refinement_steps refinements. Returns the final relative residual.
  double solve(std::span<const double> b, std::span<double> x, int refinement_steps);

  /// Assembly, factorizations and solves add their time to `profile` (null: none).
  void set_profile(SolveProfile* profile) { profile_ = profile; }

  /// y = (K + diag(delta_w, -delta_c_applied)) x with delta_c_applied chosen by caller.
  void multiply(std::span<const double> x, std::span<double> y, double delta_w,
                double delta_c) const;

 private:
  /// Fills the permuted upper triangle (Ap_, Ai_) of the entries; returns each entry's
  /// position in it.
  std::vector<int> permuted_pattern(const std::vector<Entry>& entries);

  int n_ = 0, m_ = 0;
  // Permuted upper-triangle CSC of K: column j of P K P^T holds rows <= j.
  std::vector<int> Ap_, Ai_;
  std::vector<double> Ax_, Ax_assembled_;
  std::vector<int> permutation_, inverse_permutation_;
  std::vector<int> hessian_position_, jacobian_position_, diagonal_position_;
  // LDL workspace.
  std::vector<int> Lp_, Parent_, Lnz_, Flag_, Pattern_, Li_;
  std::vector<double> Lx_, D_, Y_;
  std::vector<double> work_, residual_, correction_;
  double delta_w_ = 0.0, epsilon_w_ = 0.0, delta_c_ = 0.0;
  SolveProfile* profile_ = nullptr;  // not owned
};

}  // namespace dmoc::planner
