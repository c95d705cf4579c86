#include "dmoc/planner/refine/multiplier_resampling.hpp"

#include <algorithm>
#include <cmath>

namespace dmoc::planner {

namespace {

// The segment (or knot) nearest time t on a grid of step h, within [first, last].
int nearest_segment(double t, double h, int first, int last) {
  return std::clamp(static_cast<int>(std::lround(t / h)), first, last);
}

// One resampling: the source and target multipliers, and the two time grids.
struct Resampling {
  const TrajectoryNlp& from_nlp;
  const Multipliers& from;
  const TrajectoryNlp& to_nlp;
  Multipliers& to;
  int N, N_new;
  double t_start, h, h_new, ratio;

  const ConstraintRows& a() const { return from_nlp.rows(); }
  const ConstraintRows& b() const { return to_nlp.rows(); }
  bool same_size(RowFamily family) const {
    return a().signature().rows_of(family) == b().signature().rows_of(family);
  }

  // Rows of the dynamics: linear in time between the two nearest rows of the same kind
  // (piecewise-constant multipliers would put their jumps into the second differences of
  // the p-stationarity and show as a large dual residual). Block `stride * k + offset`
  // holds the k-th row of a kind (Hermite-Simpson alternates two kinds).
  void interpolate3(int part, double position, int first, int last, int to_row, int stride = 1,
                    int offset = 0) const {
    const double q = std::clamp(position, static_cast<double>(first), static_cast<double>(last));
    const int k0 = std::min(static_cast<int>(std::floor(q)), last);
    const int k1 = std::min(k0 + 1, last);
    const double s = q - k0;
    const int row0 = a().row(RowFamily::dynamics, stride * k0 + offset) + part;
    const int row1 = a().row(RowFamily::dynamics, stride * k1 + offset) + part;
    for (int i = 0; i < 3; ++i)
      to.y[to_row + i] = (1.0 - s) * from.y[row0 + i] + s * from.y[row1 + i];
  }

  void dynamics_block(const RowBlock& block) const {
    const Transcription transcription = b().signature().transcription;
    if (a().signature().transcription != transcription) {
      for (int i = 0; i < block.size; ++i)
        to.y[block.row + i] = 0.0;
    } else if (transcription == Transcription::hermite_simpson) {
      // Each kind (Simpson, midpoint) from its own rows, at the segments' centres.
      const double centre = (t_start + (block.index / 2 * 2 + 1) * h_new) / (2.0 * h) - 0.5;
      for (int part = 0; part < block.size; part += 3)
        interpolate3(part, centre, 0, N / 2 - 1, block.row + part, 2, block.index % 2);
    } else if (transcription == Transcription::trapezoidal) {
      // Collocation: every row is the segment's, at its midpoint.
      const double midpoint = (t_start + (block.index + 0.5) * h_new) / h - 0.5;
      for (int part = 0; part < block.size; part += 3)
        interpolate3(part, midpoint, 0, N - 1, block.row + part);
    } else {
      const int j = block.index;
      const double midpoint = (t_start + (j + 0.5) * h_new) / h - 0.5;
      interpolate3(kDynamicsReconstruction, midpoint, 0, N - 1, block.row);
      if (j == 0) return;
      const double knot = (t_start + j * h_new) / h;
      interpolate3(kDynamicsRotation, knot, 1, N - 1, block.row + kDynamicsRotation);
      interpolate3(kDynamicsTranslation, knot, 1, N - 1, block.row + kDynamicsTranslation);
    }
  }

  void equalities() const {
    for (const RowBlock& block : b().equalities()) {
      if (block.family == RowFamily::dynamics) {
        dynamics_block(block);
        continue;
      }
      // The ends and held values: the same rows, or none before.
      const int source = same_size(block.family) ? a().row(block.family) : -1;
      for (int i = 0; i < block.size; ++i)
        to.y[block.row + i] = source >= 0 ? from.y[source + i] : 0.0;
    }
  }

  // Inequalities, slacks and their multipliers: the nearest knot or segment's (none
  // before: zero, which a warm start replaces by central values).
  void inequalities() const {
    const int from_inequality = from_nlp.equality_count(), to_inequality = to_nlp.equality_count();
    for (const RowBlock& block : b().inequalities()) {
      const int j = block.index;
      const RowSite where = site(block.family);
      const int k = where == RowSite::end ? 0
                    : where == RowSite::knot
                        ? nearest_segment(t_start + j * h_new, h, 0, N)
                        : nearest_segment(t_start + (j + 0.5) * h_new - 0.5 * h, h, 0, N - 1);
      const int source = same_size(block.family) ? a().row(block.family, k) : -1;
      for (int i = 0; i < block.size; ++i) {
        const int f = source + i, g = block.row + i;
        const bool known = source >= 0;
        to.y[to_inequality + g] = known ? ratio * from.y[from_inequality + f] : 0.0;
        to.slack[g] = known ? from.slack[f] : 0.0;
        to.v[g] = known ? ratio * from.v[f] : 0.0;
        to.elastic[g] = known ? from.elastic[f] : 0.0;
        to.w[g] = known ? from.w[f] : 0.0;
      }
    }
  }

  // Bound multipliers of u and alpha per knot; h's are reset (its scale changed).
  void bounds() const {
    const VariableLayout& va = from_nlp.variables();
    const VariableLayout& vb = to_nlp.variables();
    for (int j = 0; j <= N_new; ++j) {
      const int k = nearest_segment(t_start + j * h_new, h, 0, N);
      for (int i = 0; i < 4; ++i) {
        to.z_lower[vb.u(j) + i] = ratio * from.z_lower[va.u(k) + i];
        to.z_upper[vb.u(j) + i] = ratio * from.z_upper[va.u(k) + i];
      }
    }
    to.z_lower[vb.h()] = 0.0;
    to.z_upper[vb.h()] = 0.0;
  }
};

}  // namespace

void resample_multipliers(const TrajectoryNlp& from_nlp, const Multipliers& from,
                          const Trajectory& x, double t_start, double duration,
                          const TrajectoryNlp& to_nlp, Multipliers& to) {
  const int N_new = to_nlp.problem().N;
  const double h_new = duration / N_new;
  const Resampling resampling{from_nlp, from,    to_nlp, to,    x.N,
                              N_new,    t_start, x.h,    h_new, h_new / x.h};
  resampling.equalities();
  resampling.inequalities();
  resampling.bounds();
}

}  // namespace dmoc::planner
