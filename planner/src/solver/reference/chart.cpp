#include "dmoc/planner/solver/reference/chart.hpp"

#include <map>
#include <tuple>

namespace dmoc::planner {

namespace {
// Knot of a delta variable, or -1.
int delta_knot(const VariableLayout& v, int index) {
  if (index >= v.h()) return -1;
  const int local = index % v.stride;
  return local < 3 ? index / v.stride : -1;
}
}  // namespace

Chart::Chart(const TrajectoryNlp& nlp) : nlp_(nlp), reference_(nlp.problem().N) {
  const VariableLayout& v = nlp.variables();
  {
    std::map<std::pair<int, int>, int> index;  // (row, knot) -> group
    const auto& pattern = nlp.jacobian_pattern();
    for (std::size_t e = 0; e < pattern.size(); ++e) {
      const int k = delta_knot(v, pattern[e].col);
      if (k < 0) continue;
      auto [it, inserted] =
          index.try_emplace({pattern[e].row, k}, static_cast<int>(jacobian_groups_.size()));
      if (inserted) jacobian_groups_.push_back({-1, k, {}, {}});
      Group& g = jacobian_groups_[it->second];
      g.entries.push_back(static_cast<int>(e));
      g.at.push_back({0, pattern[e].col - v.delta(k)});
    }
  }
  {
    // Key: (row block, column block); a block is a delta_k (3 wide) or a scalar variable.
    std::map<std::tuple<int, int, int, int>, int> index;
    const auto& pattern = nlp.hessian_pattern();
    for (std::size_t e = 0; e < pattern.size(); ++e) {
      const int kr = delta_knot(v, pattern[e].row), kc = delta_knot(v, pattern[e].col);
      if (kr < 0 && kc < 0) continue;
      const int row_key = kr >= 0 ? v.delta(kr) : pattern[e].row;
      const int col_key = kc >= 0 ? v.delta(kc) : pattern[e].col;
      auto [it, inserted] =
          index.try_emplace({row_key, col_key, kr, kc}, static_cast<int>(hessian_groups_.size()));
      if (inserted) hessian_groups_.push_back({kr, kc, {}, {}});
      Group& g = hessian_groups_[it->second];
      g.entries.push_back(static_cast<int>(e));
      g.at.push_back(
          {kr >= 0 ? pattern[e].row - row_key : 0, kc >= 0 ? pattern[e].col - col_key : 0});
    }
  }
}

void Chart::recenter(const Trajectory& x, std::span<double> coordinates) {
  reference_.assign(x);
  for (int i = 0; i < nlp_.variable_count(); ++i)
    coordinates[i] = nlp_.value(x, i);
}

void Chart::to_trajectory(std::span<const double> coordinates, Trajectory& x) const {
  const VariableLayout& v = nlp_.variables();
  const int N = reference_.N;
  x.N = N;
  x.transcription = nlp_.problem().transcription;
  for (int k = 0; k <= N; ++k) {
    Knot& knot = x.knots[k];
    const double* c = coordinates.data();
    knot.R = reference_.knots[k].R *
             so3::cay(Vector3(c[v.delta(k)], c[v.delta(k) + 1], c[v.delta(k) + 2]));
    knot.p = Vector3(c[v.p(k)], c[v.p(k) + 1], c[v.p(k) + 2]);
    knot.u = Vector2(c[v.u(k)], c[v.u(k) + 1]);
    knot.alpha = Vector2(c[v.alpha(k)], c[v.alpha(k) + 1]);
    if (k < N || x.knot_velocities())
      x.Omega[k] = Vector3(c[v.Omega(k)], c[v.Omega(k) + 1], c[v.Omega(k) + 2]);
    if (x.knot_velocities()) x.v[k] = Vector3(c[v.v(k)], c[v.v(k) + 1], c[v.v(k) + 2]);
  }
  x.h = coordinates[v.h()];
}

Matrix3 Chart::T(std::span<const double> coordinates, int k) const {
  const int d = nlp_.variables().delta(k);
  return so3::dcay(-Vector3(coordinates[d], coordinates[d + 1], coordinates[d + 2]));
}

void Chart::map_jacobian(std::span<const double> coordinates, std::span<double> values) const {
  for (const Group& g : jacobian_groups_) {
    Eigen::RowVector3d row = Eigen::RowVector3d::Zero();
    for (std::size_t i = 0; i < g.entries.size(); ++i)
      row[g.at[i].second] += values[g.entries[i]];
    const Eigen::RowVector3d mapped = row * T(coordinates, g.col_knot);
    bool written[3] = {false, false, false};
    for (std::size_t i = 0; i < g.entries.size(); ++i) {
      const int j = g.at[i].second;
      values[g.entries[i]] = written[j] ? 0.0 : mapped[j];
      written[j] = true;
    }
  }
}

void Chart::map_hessian(std::span<const double> coordinates, std::span<double> values) const {
  for (const Group& g : hessian_groups_) {
    const bool diagonal_block = g.row_knot >= 0 && g.row_knot == g.col_knot;
    Matrix3 block = Matrix3::Zero();
    for (std::size_t i = 0; i < g.entries.size(); ++i) {
      const auto [r, c] = g.at[i];
      block(r, c) += values[g.entries[i]];
      if (diagonal_block && r != c) block(c, r) += values[g.entries[i]];
    }
    const Matrix3 left = g.row_knot >= 0 ? T(coordinates, g.row_knot) : Matrix3::Identity();
    const Matrix3 right = g.col_knot >= 0 ? T(coordinates, g.col_knot) : Matrix3::Identity();
    const Matrix3 mapped = left.transpose() * block * right;
    bool written[3][3] = {};
    for (std::size_t i = 0; i < g.entries.size(); ++i) {
      const auto [r, c] = g.at[i];
      values[g.entries[i]] = written[r][c] ? 0.0 : mapped(r, c);
      written[r][c] = true;
    }
  }
}

}  // namespace dmoc::planner
