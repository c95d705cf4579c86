#include "dmoc/planner/solver/kkt.hpp"

#include <algorithm>
#include <cmath>

extern "C" {
#include <suitesparse/amd.h>
#include <suitesparse/ldl.h>
}

namespace dmoc::planner {

namespace {

// An AMD ordering of the symmetric pattern (upper-triangle entries, deduplicated here);
// the natural order when AMD fails.
std::vector<int> amd_ordering(int size, const std::vector<Entry>& entries) {
  std::vector<std::vector<int>> columns(size);
  for (const Entry& e : entries) {
    columns[e.col].push_back(e.row);
    if (e.row != e.col) columns[e.row].push_back(e.col);
  }
  std::vector<int> Bp(size + 1, 0), Bi;
  for (int j = 0; j < size; ++j) {
    std::sort(columns[j].begin(), columns[j].end());
    columns[j].erase(std::unique(columns[j].begin(), columns[j].end()), columns[j].end());
    Bi.insert(Bi.end(), columns[j].begin(), columns[j].end());
    Bp[j + 1] = static_cast<int>(Bi.size());
  }
  std::vector<int> permutation(size, 0);
  double control[AMD_CONTROL];
  amd_defaults(control);
  if (amd_order(size, Bp.data(), Bi.data(), permutation.data(), control, nullptr) < AMD_OK) {
    for (int i = 0; i < size; ++i)
      permutation[i] = i;
  }
  return permutation;
}

}  // namespace

KktSystem::KktSystem(int n, int m, std::span<const Entry> hessian_pattern,
                     std::span<const Entry> jacobian_pattern)
    : n_(n), m_(m) {
  const int size = n + m;
  // All entries of the upper triangle in original numbering: Hessian, Jacobian (row i of
  // A sits at column n + i), then the full diagonal.
  std::vector<Entry> entries;
  entries.reserve(hessian_pattern.size() + jacobian_pattern.size() + size);
  for (const Entry& e : hessian_pattern)
    entries.push_back({std::min(e.row, e.col), std::max(e.row, e.col)});
  for (const Entry& e : jacobian_pattern)
    entries.push_back({e.col, n + e.row});
  for (int i = 0; i < size; ++i)
    entries.push_back({i, i});
  permutation_ = amd_ordering(size, entries);
  inverse_permutation_.assign(size, 0);
  for (int i = 0; i < size; ++i)
    inverse_permutation_[permutation_[i]] = i;
  const std::vector<int> position = permuted_pattern(entries);
  const std::size_t H = hessian_pattern.size(), J = jacobian_pattern.size();
  hessian_position_.assign(position.begin(), position.begin() + H);
  jacobian_position_.assign(position.begin() + H, position.begin() + H + J);
  diagonal_position_.assign(position.begin() + H + J, position.end());
  // The symbolic factorization, once: numeric ones then allocate nothing.
  Lp_.assign(size + 1, 0);
  Parent_.assign(size, 0);
  Lnz_.assign(size, 0);
  Flag_.assign(size, 0);
  Pattern_.assign(size, 0);
  ldl_symbolic(size, Ap_.data(), Ai_.data(), Lp_.data(), Parent_.data(), Lnz_.data(), Flag_.data(),
               nullptr, nullptr);
  Li_.assign(std::max(Lp_[size], 1), 0);
  Lx_.assign(std::max(Lp_[size], 1), 0.0);
  D_.assign(size, 0.0);
  Y_.assign(size, 0.0);
  work_.assign(size, 0.0);
  residual_.assign(size, 0.0);
  correction_.assign(size, 0.0);
}

std::vector<int> KktSystem::permuted_pattern(const std::vector<Entry>& entries) {
  // Upper triangle of P K P^T (Ap_, Ai_, Ax_), and the position of every input entry in it.
  const int size = n_ + m_;
  std::vector<std::vector<std::pair<int, int>>> permuted(size);  // (row, entry index)
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const int a = inverse_permutation_[entries[e].row], b = inverse_permutation_[entries[e].col];
    permuted[std::max(a, b)].push_back({std::min(a, b), static_cast<int>(e)});
  }
  std::vector<int> position(entries.size());
  Ap_.assign(size + 1, 0);
  for (int j = 0; j < size; ++j) {
    auto& column = permuted[j];
    std::sort(column.begin(), column.end());
    int last_row = -1;
    for (const auto& [row, e] : column) {
      if (row != last_row) {
        Ai_.push_back(row);
        last_row = row;
      }
      position[e] = static_cast<int>(Ai_.size()) - 1;
    }
    Ap_[j + 1] = static_cast<int>(Ai_.size());
  }
  Ax_.assign(Ai_.size(), 0.0);
  Ax_assembled_.assign(Ai_.size(), 0.0);
  return position;
}

void KktSystem::assemble(std::span<const double> hessian_values,
                         std::span<const double> jacobian_values,
                         std::span<const double> primal_diagonal,
                         std::span<const double> dual_diagonal) {
  const ProfileScope timed(profile_, ProfileCategory::assembly);
  std::fill(Ax_assembled_.begin(), Ax_assembled_.end(), 0.0);
  for (std::size_t i = 0; i < hessian_position_.size(); ++i) {
    Ax_assembled_[hessian_position_[i]] += hessian_values[i];
  }
  for (std::size_t i = 0; i < jacobian_position_.size(); ++i) {
    Ax_assembled_[jacobian_position_[i]] += jacobian_values[i];
  }
  for (int i = 0; i < n_; ++i)
    Ax_assembled_[diagonal_position_[i]] += primal_diagonal[i];
  for (int i = 0; i < m_; ++i)
    Ax_assembled_[diagonal_position_[n_ + i]] -= dual_diagonal[i];
}

FactorizationResult KktSystem::factorize(double delta_w, double epsilon_w, double delta_c) {
  const ProfileScope timed(profile_, ProfileCategory::factorization);
  delta_w_ = delta_w;
  epsilon_w_ = epsilon_w;
  delta_c_ = delta_c;
  std::copy(Ax_assembled_.begin(), Ax_assembled_.end(), Ax_.begin());
  for (int i = 0; i < n_; ++i)
    Ax_[diagonal_position_[i]] += delta_w + epsilon_w;
  for (int i = 0; i < m_; ++i)
    Ax_[diagonal_position_[n_ + i]] -= delta_c;
  const int size = n_ + m_;
  const int done = ldl_numeric(size, Ap_.data(), Ai_.data(), Ax_.data(), Lp_.data(), Parent_.data(),
                               Lnz_.data(), Li_.data(), Lx_.data(), D_.data(), Y_.data(),
                               Pattern_.data(), Flag_.data(), nullptr, nullptr);
  FactorizationResult result;
  result.ok = done == size;
  if (!result.ok) return result;
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(D_[i])) {
      result.ok = false;
      return result;
    }
    if (D_[i] > 0.0)
      ++result.positive;
    else if (D_[i] < 0.0)
      ++result.negative;
  }
  return result;
}

void KktSystem::multiply(std::span<const double> x, std::span<double> y, double delta_w,
                         double delta_c) const {
  const int size = n_ + m_;
  std::fill(y.begin(), y.end(), 0.0);
  // Ax_assembled_ is in permuted coordinates: K_p(i, j) with i <= j.
  for (int j = 0; j < size; ++j) {
    const int original_j = permutation_[j];
    for (int p = Ap_[j]; p < Ap_[j + 1]; ++p) {
      const int i = Ai_[p];
      const int original_i = permutation_[i];
      const double value = Ax_assembled_[p];
      y[original_i] += value * x[original_j];
      if (i != j) y[original_j] += value * x[original_i];
    }
  }
  for (int i = 0; i < n_; ++i)
    y[i] += delta_w * x[i];
  for (int i = 0; i < m_; ++i)
    y[n_ + i] -= delta_c * x[n_ + i];
}

double KktSystem::solve(std::span<const double> b, std::span<double> x, int refinement_steps) {
  const ProfileScope timed(profile_, ProfileCategory::solves);
  const int size = n_ + m_;
  auto factor_solve = [&](std::span<const double> rhs, std::span<double> out) {
    for (int i = 0; i < size; ++i)
      work_[inverse_permutation_[i]] = rhs[i];
    ldl_lsolve(size, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
    ldl_dsolve(size, work_.data(), D_.data());
    ldl_ltsolve(size, work_.data(), Lp_.data(), Li_.data(), Lx_.data());
    for (int i = 0; i < size; ++i)
      out[i] = work_[inverse_permutation_[i]];
  };
  factor_solve(b, x);
  double b_norm = 0.0;
  for (double v : b)
    b_norm = std::max(b_norm, std::abs(v));
  if (b_norm == 0.0) return 0.0;
  double relative = 0.0;
  for (int step = 0; step <= refinement_steps; ++step) {
    // Residual against the matrix with delta_w but without delta_c.
    multiply(x, residual_, delta_w_, 0.0);
    double r_norm = 0.0;
    for (int i = 0; i < size; ++i) {
      residual_[i] = b[i] - residual_[i];
      r_norm = std::max(r_norm, std::abs(residual_[i]));
    }
    relative = r_norm / b_norm;
    if (step == refinement_steps || relative < 1e-14) break;
    factor_solve(residual_, correction_);
    for (int i = 0; i < size; ++i)
      x[i] += correction_[i];
  }
  return relative;
}

}  // namespace dmoc::planner
