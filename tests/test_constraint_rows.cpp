// The row description (constraint_rows.hpp): that it tiles the rows, that it is what
// the NLP writes (every Jacobian entry of a block lies on its knot's variables), that its
// signature is the structure check, and that multipliers resample by family.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/planner/refine/multiplier_resampling.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

const SignedDistanceField& flat_ground() {
  static const SignedDistanceField field = [] {
    GridGeometry g;
    g.resolution = 0.5;
    g.origin = Vector3(-4.0, -4.0, -4.0);
    g.nx = 34;
    g.ny = 24;
    g.nz = 20;
    std::vector<std::uint8_t> occupied(g.size());
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          occupied[g.index(i, j, k)] = g.origin.z() + g.resolution * k < -2.0;
    return SignedDistanceField::from_occupancy(g, occupied);
  }();
  return field;
}

// Scenario B with every family of rows.
ProblemDefinition every_family(int N) {
  ProblemDefinition P = dmoc::testing::scenario_b(N);
  P.vehicle.body.sphere_count = 2;
  P.vehicle.body.spheres[0] = {Vector3(0.15, 0.0, 0.0), 0.35};
  P.vehicle.body.spheres[1] = {Vector3(-0.35, 0.0, 0.0), 0.2};
  P.terrain.field = &flat_ground();
  P.ceiling = 6.0;
  P.corridor = {true, -2.0, 12.0, -3.0, 7.0};
  P.tilt_max = 0.6;
  P.Omega_max = 3.0;
  P.boundary.fix_initial_controls = true;
  P.boundary.u_initial = Vector2(P.vehicle.m * P.vehicle.g, 0.0);
  P.duration = 6.0;
  P.hold_duration = true;
  P.boundary.terminal_rotation = TerminalRotation::yaw_only;
  return P;
}

TEST(ConstraintRows, BlocksTileTheRowsAndEachBlockIsWhereTheNlpWritesIt) {
  const ProblemDefinition P = every_family(6);
  const TrajectoryNlp nlp(P);
  const ConstraintRows& rows = nlp.rows();
  const int N = P.N;
  // Counted independently: start 12, dynamics 3 + 9 (N - 1), end 9 + yaw 1, held 5.
  EXPECT_EQ(nlp.equality_count(), 12 + 3 + 9 * (N - 1) + 10 + 5);
  const int body = 2, per_knot = 3 + 1 + 1 + body + 1 + 4, per_segment = 1 + body;
  // ... and the terminal heading (with the yaw row) once at the end.
  EXPECT_EQ(nlp.inequality_count(), (N + 1) * per_knot + N * per_segment + 1);
  EXPECT_EQ(rows.initial_rows(), 12);
  // The blocks tile both row ranges in order, with every family present at every knot
  // or segment it belongs to.
  for (bool inequality : {false, true}) {
    int next = 0;
    for (const RowBlock& b : inequality ? rows.inequalities() : rows.equalities()) {
      EXPECT_EQ(is_inequality(b.family), inequality);
      EXPECT_EQ(b.row, next) << to_string(b.family) << " " << b.index;
      EXPECT_EQ(rows.row(b.family, b.index), b.row);
      const int expected =
          b.family == RowFamily::dynamics && b.index == 0 ? 3 : rows.signature().rows_of(b.family);
      EXPECT_EQ(b.size, expected) << to_string(b.family);
      next += b.size;
    }
    EXPECT_EQ(next, inequality ? nlp.inequality_count() : nlp.equality_count());
  }
  for (int k = 0; k <= N; ++k) {
    for (RowFamily f : {RowFamily::spheres, RowFamily::floor, RowFamily::tilt, RowFamily::terrain,
                        RowFamily::ceiling, RowFamily::corridor})
      EXPECT_GE(rows.row(f, k), 0) << to_string(f) << " at knot " << k;
    if (k == N) continue;
    for (RowFamily f : {RowFamily::dynamics, RowFamily::rate, RowFamily::midpoint_terrain})
      EXPECT_GE(rows.row(f, k), 0) << to_string(f) << " at segment " << k;
  }
  EXPECT_EQ(rows.row(RowFamily::terminal_rotation), -1);  // yaw only
  EXPECT_EQ(rows.row(RowFamily::initial_velocity_average), -1);
  EXPECT_EQ(static_cast<int>(nlp.elastic_rows().size()), (N + 1) * body + N * body);

  // Every row has Jacobian entries, and each block's entries lie on the variables of its
  // own knots (a block written to another block's rows would show here): a knot block on
  // knot k, a segment block on knots k, k + 1, a stage on k - 1 .. k + 1, all with h.
  const VariableLayout& v = nlp.variables();
  std::vector<std::set<int>> columns(nlp.equality_count() + nlp.inequality_count());
  for (const Entry& e : nlp.jacobian_pattern())
    columns[e.row].insert(e.col);
  auto check = [&](const RowBlock& b, int offset) {
    int first = 0, last = N;
    switch (site(b.family)) {
      case RowSite::knot:
        first = last = b.index;
        break;
      case RowSite::segment:
        first = std::max(b.index - 1, 0);
        last = b.index + 1;
        break;
      case RowSite::start:
        last = 1;
        break;
      case RowSite::end:  // the held controls are those at knot 0
        first = b.family == RowFamily::held_controls ? 0 : N - 1;
        last = b.family == RowFamily::held_controls ? 0 : N;
        break;
    }
    for (int i = 0; i < b.size; ++i) {
      const std::set<int>& used = columns[offset + b.row + i];
      EXPECT_FALSE(used.empty()) << to_string(b.family) << " " << b.index << " row " << i;
      for (int column : used) {
        const bool own = column == v.h() || (column >= v.knot(first) && column < v.knot(last + 1));
        EXPECT_TRUE(own) << to_string(b.family) << " " << b.index << " writes column " << column;
      }
    }
  };
  for (const RowBlock& b : rows.equalities())
    check(b, 0);
  for (const RowBlock& b : rows.inequalities())
    check(b, nlp.equality_count());
}

TEST(ConstraintRows, TheSignatureIsTheStructureCheck) {
  const ProblemDefinition P = every_family(8);
  TrajectoryNlp nlp(P);
  ProblemDefinition moved = P;
  moved.boundary.p_final += Vector3(1.0, -1.0, 0.5);
  moved.spheres[1].radius = 1.5;
  moved.tilt_max = 0.5;
  EXPECT_EQ(nlp.update(moved), Status::ok);
  EXPECT_EQ(nlp.problem().spheres[1].radius, 1.5);
  auto changed = [&](auto&& change) {
    ProblemDefinition Q = P;
    change(Q);
    return nlp.update(Q);
  };
  EXPECT_EQ(changed([](ProblemDefinition& Q) { Q.sphere_count = 2; }), Status::invalid_size);
  EXPECT_EQ(changed([](ProblemDefinition& Q) { Q.tilt_max = 0.0; }), Status::invalid_size);
  EXPECT_EQ(changed([](ProblemDefinition& Q) { Q.N = 9; }), Status::invalid_size);
  EXPECT_EQ(changed([](ProblemDefinition& Q) { Q.boundary.exact_final_velocity = false; }),
            Status::invalid_size);
  EXPECT_EQ(changed([](ProblemDefinition& Q) { Q.hold_duration = false; }), Status::invalid_size);
  EXPECT_EQ(changed([](ProblemDefinition& Q) { Q.terrain.at_midpoints = false; }),
            Status::invalid_size);
  EXPECT_EQ(changed([](ProblemDefinition& Q) { Q.weights.w_du = 1.0; }), Status::invalid_size);
  // A rejected update changes nothing.
  EXPECT_EQ(nlp.problem().sphere_count, P.sphere_count);
  EXPECT_EQ(nlp.problem().spheres[1].radius, 1.5);
}

TEST(ConstraintRows, MultipliersResampleByFamilyAcrossStructures) {
  // From a plan of scenario B (spheres, floor; no held rows, no tilt) to a problem on
  // half the grid that holds its controls and duration and bounds the tilt: rows of a
  // family the first problem has take its multipliers, the others start at zero.
  ProblemDefinition from_problem = dmoc::testing::scenario_b(16);
  InteriorPointSolver solver(from_problem);
  Trajectory x(16);
  solver.nlp().initial_guess(x);
  ASSERT_EQ(solver.solve(x).status, SolveStatus::converged);
  ProblemDefinition to_problem = from_problem;
  to_problem.N = 8;
  to_problem.tilt_max = 1.0;
  to_problem.boundary.fix_initial_controls = true;
  to_problem.duration = x.duration();
  to_problem.hold_duration = true;
  const TrajectoryNlp to_nlp(to_problem);
  Multipliers to;
  to.resize(to_nlp.variable_count(), to_nlp.equality_count(), to_nlp.inequality_count());
  std::fill(to.y.begin(), to.y.end(), 7.0);  // to see what is written
  std::fill(to.v.begin(), to.v.end(), 7.0);
  resample_multipliers(solver.nlp(), solver.multipliers(), x, 0.0, x.duration(), to_nlp, to);

  const ConstraintRows& a = solver.nlp().rows();
  const ConstraintRows& b = to_nlp.rows();
  const Multipliers& from = solver.multipliers();
  for (RowFamily f : {RowFamily::initial_rotation, RowFamily::final_velocity_exact})
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(to.y[b.row(f) + i], from.y[a.row(f) + i]) << to_string(f);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(to.y[b.row(RowFamily::held_controls) + i], 0.0);
  EXPECT_EQ(to.y[b.row(RowFamily::held_duration)], 0.0);
  // Knot j of the new grid is knot 2 j of the old; inequality multipliers scale with the
  // step ratio 2.
  const int ma = solver.nlp().equality_count(), mb = to_nlp.equality_count();
  for (int j = 0; j <= 8; ++j) {
    for (int i = 0; i < 3; ++i) {
      const int g = b.row(RowFamily::spheres, j) + i, f = a.row(RowFamily::spheres, 2 * j) + i;
      EXPECT_DOUBLE_EQ(to.y[mb + g], 2.0 * from.y[ma + f]);
      EXPECT_DOUBLE_EQ(to.v[g], 2.0 * from.v[f]);
      EXPECT_EQ(to.slack[g], from.slack[f]);
    }
    EXPECT_DOUBLE_EQ(to.y[mb + b.row(RowFamily::floor, j)],
                     2.0 * from.y[ma + a.row(RowFamily::floor, 2 * j)]);
    EXPECT_EQ(to.y[mb + b.row(RowFamily::tilt, j)], 0.0);
    EXPECT_EQ(to.v[b.row(RowFamily::tilt, j)], 0.0);
  }
  // The dynamics: the reconstruction of new segment j lies at old time 2 j + 1, midway
  // between old segments 2 j and 2 j + 1.
  for (int j = 0; j < 8; ++j) {
    const int r = b.row(RowFamily::dynamics, j) + kDynamicsReconstruction;
    const int r0 = a.row(RowFamily::dynamics, 2 * j), r1 = a.row(RowFamily::dynamics, 2 * j + 1);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(to.y[r + i], 0.5 * (from.y[r0 + i] + from.y[r1 + i]), 1e-12);
  }
  // A warm start from these converges (the zeros are replaced by central values).
  InteriorPointSolver warm(to_problem);
  warm.multipliers().copy_from(to);
  Trajectory coarse(8);
  resample(x, 0.0, x.duration(), 8, coarse);
  const SolveSummary summary = warm.solve(coarse, true);
  EXPECT_EQ(summary.status, SolveStatus::converged);
}

}  // namespace
