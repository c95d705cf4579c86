// The rows of problem (18), described once. The description is an ordered list of row
// blocks (a family at one knot or segment, or once at an end); the values, Jacobian and
// Hessian, the counts, multiplier resampling and the structure check all read it, so a
// new constraint or transcription is one family here and its rows in the NLP.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::planner {

/// Families of rows in their order. Equalities: the start (once), the dynamics (per
/// segment), the end (once), the held values (once). Inequalities g >= 0: per knot, then
/// per segment.
enum class RowFamily : std::uint8_t {
  initial_rotation,          ///< cay^-1(R_initial^T R_0): 3
  initial_position,          ///< p_0 - p_initial: 3
  initial_velocity_average,  ///< Omega_0, (p_1 - p_0)/h given, as in (18): 6
  initial_velocity_exact,    ///< the discrete Legendre transform f_0^- (section IV): 6
  initial_velocity_state,    ///< collocation: Omega_0, v_0 given: 6
  dynamics,                  ///< segment k's: the transcription's rows (below)
  final_position,            ///< p_N - p_final: 3
  final_velocity_average,    ///< Omega_{N-1}, (p_N - p_{N-1})/h given: 6
  final_velocity_exact,      ///< f_{N-1}^+: 6
  final_velocity_state,      ///< collocation: Omega_N, v_N given: 6
  terminal_rotation,         ///< cay^-1(R_final^T R_N): 3
  terminal_yaw,              ///< the heading of the body x axis: 1
  held_controls,             ///< u_0, alpha_0 at the applied controls: 4
  held_duration,             ///< h at duration / N: 1
  spheres,                   ///< per knot, one row per sphere obstacle
  floor,                     ///< per knot: 1
  tilt,                      ///< per knot: cos of the tilt: 1
  terrain,                   ///< per knot, one row per body sphere
  ceiling,                   ///< per knot: 1
  corridor,                  ///< per knot: x_min, x_max, y_min, y_max: 4
  rate,                      ///< per segment: Omega_max^2 - |Omega_k|^2: 1
  speed,                     ///< per segment: speed_max^2 h^2 - |p_{k+1} - p_k|^2: 1
  midpoint_terrain,          ///< per segment, one row per body sphere
  /// With terminal_yaw: the nose's part along the goal heading, >= 0 (the yaw row alone
  /// holds at psi and at psi + pi, nose first or tail first): 1
  terminal_heading,
  separation,  ///< per knot, one row per neighbour slot (Separation::capacity)
};
inline constexpr int kRowFamilyCount = static_cast<int>(RowFamily::separation) + 1;

/// Where a family's blocks sit in time: the start (once), each knot, each segment, the
/// end (once, including the held values).
enum class RowSite : std::uint8_t { start, knot, segment, end };

RowSite site(RowFamily family);
bool is_inequality(RowFamily family);
const char* to_string(RowFamily family);

/// Rows of the dynamics block of segment k. Cayley DMOC: the reconstruction (10) at rows
/// 0..2; for k >= 1 the rotation (16) at 3..5 and h times the translation (17) at 6..8,
/// both of knot k (segment 0 has 3 rows).
inline constexpr int kDynamicsReconstruction = 0, kDynamicsRotation = 3, kDynamicsTranslation = 6;
/// Trapezoidal collocation (12 rows, all of the segment): R, p, I Omega, m v.
inline constexpr int kCollocationAttitude = 0, kCollocationPosition = 3, kCollocationRate = 6,
                     kCollocationVelocity = 9;

/// The structure of a problem's rows without allocating: N, the transcription and the
/// rows of one block of each family (0: absent). Two problems with equal signatures have
/// the same rows.
struct RowSignature {
  int N = 0;
  Transcription transcription = Transcription::cayley_dmoc;
  std::array<int, kRowFamilyCount> rows{};
  int rows_of(RowFamily family) const { return rows[static_cast<int>(family)]; }
  bool has(RowFamily family) const { return rows_of(family) > 0; }
  bool operator==(const RowSignature&) const = default;
};
RowSignature row_signature(const ProblemDefinition& problem);

/// One block of rows. Inequality rows count from 0 among the inequalities (g), as the
/// backends see them after the equalities.
struct RowBlock {
  RowFamily family;
  int index;  ///< knot or segment; 0 for the blocks of the start and the end
  int row;    ///< first row
  int size;
};

class ConstraintRows {
 public:
  ConstraintRows() = default;
  /// Allocates (construction time).
  explicit ConstraintRows(const RowSignature& signature);

  const RowSignature& signature() const { return signature_; }
  int N() const { return signature_.N; }
  int equality_count() const { return equality_count_; }
  int inequality_count() const { return inequality_count_; }
  std::span<const RowBlock> equalities() const { return {blocks_.data(), equality_blocks_}; }
  std::span<const RowBlock> inequalities() const {
    return {blocks_.data() + equality_blocks_, blocks_.size() - equality_blocks_};
  }
  bool has(RowFamily family) const { return signature_.has(family); }
  /// First row of family's block at index (0 for the start and end families); -1 when the
  /// problem has no such block.
  int row(RowFamily family, int index = 0) const;
  /// Rows of the start's blocks (R_0, p_0 and the initial velocities): what a new measured
  /// state changes. They come first.
  int initial_rows() const { return initial_rows_; }
  /// The rows of the dynamics: row(dynamics, 0) up to the first row of the end.
  int dynamics_end() const { return dynamics_end_; }

 private:
  void append(RowFamily family, int index);

  RowSignature signature_;
  std::vector<RowBlock> blocks_;
  std::size_t equality_blocks_ = 0;
  // First row per family and index (sites knot/segment: N + 1 entries; start/end: 1).
  std::array<std::vector<int>, kRowFamilyCount> first_row_;
  int equality_count_ = 0;
  int inequality_count_ = 0;
  int initial_rows_ = 0;
  int dynamics_end_ = 0;
};

}  // namespace dmoc::planner
