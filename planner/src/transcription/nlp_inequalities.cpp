// The inequality rows of problem (18) (nlp.hpp): one walk over the inequality blocks of
// the row description (constraint_rows.hpp), each family's value, Jacobian and Hessian
// written side by side.
#include <cmath>

#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/problem/neighbours.hpp"
#include "dmoc/planner/transcription/clearance.hpp"
#include "dmoc/planner/transcription/nlp.hpp"
#include "nlp_detail.hpp"

namespace dmoc::planner {

using detail::floor_derivatives;
using detail::FloorDerivatives;
using detail::kE3;

namespace {

enum class Pass { values, jacobian, hessian };

// One pass over the inequality rows: g (values), the Jacobian's rows (offset by the
// equality count) or the Hessian weighted by their multipliers y (offset likewise).
struct InequalityPass {
  Pass pass;
  const ProblemDefinition& P;
  const VariableLayout& v;
  const Trajectory& x;
  std::span<double> g;
  BlockWriter* w;
  std::span<const double> y;
  int offset;  // equality count
  double multiplier(int row) const { return y[offset + row]; }
};

void sphere_rows(const RowBlock& b, InequalityPass& e) {
  const Vector3& p = e.x.knots[b.index].p;
  for (int j = 0; j < b.size; ++j) {
    const SphereObstacle& sphere = e.P.spheres[j];
    const Vector3 d = p - sphere.center;
    const int row = b.row + j;
    if (e.pass == Pass::values) {
      e.g[row] = d.norm() - sphere.radius;
    } else if (e.pass == Pass::jacobian) {
      const double distance = d.norm();
      e.w->block(e.offset + row, e.v.p(b.index),
                 (distance > 0.0 ? Vector3(d / distance) : Vector3::UnitZ()).transpose());
    } else {
      const double distance = std::max(d.norm(), 1e-12);
      const Vector3 n = d / distance;
      e.w->symmetric(e.v.p(b.index), e.v.p(b.index),
                     (e.multiplier(row) / distance) * (Matrix3::Identity() - n * n.transpose()));
    }
  }
}

void floor_row(const RowBlock& b, InequalityPass& e) {
  const Vector3& p = e.x.knots[b.index].p;
  if (e.pass == Pass::values) {
    const AnalyticFloor& f = e.P.floor;
    e.g[b.row] = p.z() - f.height(p.x(), p.y()) +
                 recovery_allowance(f.shortfall, f.recovery_fraction, b.index, e.x.N);
    return;
  }
  const FloorDerivatives f = floor_derivatives(e.P.floor, p.x(), p.y());
  if (e.pass == Pass::jacobian) {
    e.w->block(e.offset + b.row, e.v.p(b.index),
               Vector3(-f.gradient[0], -f.gradient[1], 1.0).transpose());
  } else {
    e.w->symmetric(e.v.p(b.index), e.v.p(b.index),
                   Eigen::Matrix2d(-e.multiplier(b.row) * f.hessian));
  }
}

void tilt_row(const RowBlock& b, InequalityPass& e) {
  const Matrix3& R = e.x.knots[b.index].R;
  if (e.pass == Pass::values) {
    e.g[b.row] = R(2, 2) - std::cos(e.P.tilt_max);
    return;
  }
  const Vector3 mu = R.transpose() * kE3;
  if (e.pass == Pass::jacobian) {
    e.w->block(e.offset + b.row, e.v.delta(b.index), kE3.cross(mu).transpose());
  } else {
    e.w->symmetric(e.v.delta(b.index), e.v.delta(b.index),
                   e.multiplier(b.row) * rotated_vector_hessian(mu, kE3));
  }
}

void terrain_rows(const RowBlock& b, InequalityPass& e) {
  const TerrainClearance& terrain = e.P.terrain;
  const BodyGeometry& body = e.P.vehicle.body;
  const Knot& knot = e.x.knots[b.index];
  const int k = b.index;
  ClearanceDerivatives clearance;
  for (int j = 0; j < b.size; ++j) {
    const int row = b.row + j;
    knot_clearance(*terrain.field, knot.R, knot.p, body.spheres[j].center, body.spheres[j].radius,
                   terrain.safety_at(k, e.P.N), e.pass == Pass::hessian, clearance);
    if (e.pass == Pass::values) {
      e.g[row] = clearance.value;
    } else if (e.pass == Pass::jacobian) {
      e.w->block(e.offset + row, e.v.delta(k), clearance.gradient.segment<3>(0).transpose());
      e.w->block(e.offset + row, e.v.p(k), clearance.gradient.segment<3>(3).transpose());
    } else {
      const auto weighted = (e.multiplier(row) * clearance.hessian.topLeftCorner<6, 6>()).eval();
      e.w->symmetric(e.v.delta(k), e.v.delta(k), weighted.topLeftCorner<3, 3>());
      e.w->symmetric(e.v.delta(k), e.v.p(k), weighted.topRightCorner<3, 3>());
      e.w->symmetric(e.v.p(k), e.v.p(k), weighted.bottomRightCorner<3, 3>());
    }
  }
}

void ceiling_row(const RowBlock& b, InequalityPass& e) {
  if (e.pass == Pass::values) {
    e.g[b.row] = e.P.ceiling - e.x.knots[b.index].p.z();
  } else if (e.pass == Pass::jacobian) {
    e.w->block(e.offset + b.row, e.v.p(b.index), Vector3(0.0, 0.0, -1.0).transpose());
  }  // linear: no Hessian
}

void corridor_rows(const RowBlock& b, InequalityPass& e) {
  const auto& c = e.P.corridor;
  const Vector3& p = e.x.knots[b.index].p;
  if (e.pass == Pass::values) {
    e.g[b.row] = p.x() - c.x_min;
    e.g[b.row + 1] = c.x_max - p.x();
    e.g[b.row + 2] = p.y() - c.y_min;
    e.g[b.row + 3] = c.y_max - p.y();
  } else if (e.pass == Pass::jacobian) {
    const int row = e.offset + b.row, column = e.v.p(b.index);
    e.w->scalar(row, column, 1.0);
    e.w->scalar(row + 1, column, -1.0);
    e.w->scalar(row + 2, column + 1, 1.0);
    e.w->scalar(row + 3, column + 1, -1.0);
  }  // linear: no Hessian
}

void rate_row(const RowBlock& b, InequalityPass& e) {
  const Vector3& Omega = e.x.Omega[b.index];
  if (e.pass == Pass::values) {
    e.g[b.row] = e.P.Omega_max * e.P.Omega_max - Omega.squaredNorm();
  } else if (e.pass == Pass::jacobian) {
    e.w->block(e.offset + b.row, e.v.Omega(b.index), (-2.0 * Omega).transpose());
  } else {
    e.w->symmetric(e.v.Omega(b.index), e.v.Omega(b.index),
                   (-2.0 * e.multiplier(b.row)) * Matrix3::Identity());
  }
}

void speed_row(const RowBlock& b, InequalityPass& e) {
  const int k = b.index;
  const Vector3 d = e.x.knots[k + 1].p - e.x.knots[k].p;
  const double v2 = e.P.speed_max * e.P.speed_max;
  if (e.pass == Pass::values) {
    e.g[b.row] = v2 * e.x.h * e.x.h - d.squaredNorm();
  } else if (e.pass == Pass::jacobian) {
    const int row = e.offset + b.row;
    e.w->block(row, e.v.p(k + 1), (-2.0 * d).transpose());
    e.w->block(row, e.v.p(k), (2.0 * d).transpose());
    e.w->scalar(row, e.v.h(), 2.0 * v2 * e.x.h);
  } else {
    const double y = e.multiplier(b.row);
    const Matrix3 I = Matrix3::Identity();
    e.w->symmetric(e.v.p(k), e.v.p(k), Matrix3(-2.0 * y * I));
    e.w->symmetric(e.v.p(k + 1), e.v.p(k + 1), Matrix3(-2.0 * y * I));
    e.w->symmetric(e.v.p(k), e.v.p(k + 1), Matrix3(2.0 * y * I));
    e.w->symmetric(e.v.h(), e.v.h(), Eigen::Matrix<double, 1, 1>(2.0 * y * v2));
  }
}

void midpoint_terrain_rows(const RowBlock& b, InequalityPass& e) {
  const TerrainClearance& terrain = e.P.terrain;
  const BodyGeometry& body = e.P.vehicle.body;
  const VariableLayout& v = e.v;
  const int k = b.index;
  const Knot& a = e.x.knots[k];
  const Knot& next = e.x.knots[k + 1];
  ClearanceDerivatives clearance;
  for (int j = 0; j < b.size; ++j) {
    const int row = b.row + j;
    midpoint_clearance(*terrain.field, a.R, a.p, next.p, e.x.Omega[k], e.x.h,
                       body.spheres[j].center, body.spheres[j].radius,
                       terrain.safety_at(k + 0.5, e.P.N), e.pass == Pass::hessian, clearance);
    if (e.pass == Pass::values) {
      e.g[row] = clearance.value;
    } else if (e.pass == Pass::jacobian) {
      const auto& gradient = clearance.gradient;
      const int r = e.offset + row;
      e.w->block(r, v.delta(k), gradient.segment<3>(0).transpose());
      e.w->block(r, v.p(k), gradient.segment<3>(3).transpose());
      e.w->block(r, v.p(k + 1), gradient.segment<3>(6).transpose());
      e.w->block(r, v.Omega(k), gradient.segment<3>(9).transpose());
      e.w->scalar(r, v.h(), gradient[12]);
    } else {
      const std::array<int, 5> offset = {v.delta(k), v.p(k), v.p(k + 1), v.Omega(k), v.h()};
      const std::array<int, 5> start = {0, 3, 6, 9, 12}, size = {3, 3, 3, 3, 1};
      const Eigen::Matrix<double, 13, 13> weighted = e.multiplier(row) * clearance.hessian;
      for (int first = 0; first < 5; ++first) {
        for (int second = first; second < 5; ++second) {
          e.w->symmetric(offset[first], offset[second],
                         weighted.block(start[first], start[second], size[first], size[second]));
        }
      }
    }
  }
}

// The nose's part along the goal heading at knot N, d . R_N e1 >= 0, d = (cos, sin, 0) of
// yaw_final: with the terminal_yaw row, the nose points along the goal heading, not away.
void terminal_heading_row(const RowBlock& b, InequalityPass& e) {
  const int N = e.P.N;
  const double yaw = e.P.boundary.yaw_final;
  const Vector3 mu = e.x.knots[N].R.transpose() * Vector3(std::cos(yaw), std::sin(yaw), 0.0);
  const Vector3 e1 = Vector3::UnitX();
  if (e.pass == Pass::values) {
    e.g[b.row] = mu.dot(e1);
  } else if (e.pass == Pass::jacobian) {
    e.w->block(e.offset + b.row, e.v.delta(N), e1.cross(mu).transpose());
  } else {
    e.w->symmetric(e.v.delta(N), e.v.delta(N),
                   e.multiplier(b.row) * rotated_vector_hessian(mu, e1));
  }
}

// Separation from neighbour i at knot k: g = |S d| - (R_i(t_k) + w), d = p_k - q_i(t_k) - b_i,
// R_i = distance + r_i + A_i + |S b_i| + sweep_i (Separation::required), each row times
// Separation::scale; t_k = start_time + k h, S = diag(1, 1, 1/vertical_scale). With
// u = S^T S d / |S d|, H_d = (S^T S - u u^T) / |S d|: dg/dp_k = u, dg/dh = -k (u . q' + R'),
// and the Hessian's pp = H_d, ph = -k H_d q', hh = k^2 (q'^T H_d q' - u . q'' - R'').
// With a segment sweep, w = |S e|_eps / 2, e = sigma (p_k - p_o) - h q'(t_k), o = k + 1
// (sigma = -1) or, at k = N, k - 1 (sigma = 1): de/dp_k = sigma I, de/dp_o = -sigma I,
// de/dh = eta = -q' - k h q'', d2e/dh2 = -2 k q'' - k^2 h q'''; w's derivatives are u_e / 2
// and H_e / 2 (u_e, H_e as u, H_d, for e) chained through these; for k < N the row also
// keeps the allowance's growth over the half segment ahead. Every slot writes the same
// blocks (zero when vacant), so the pattern is fixed.
struct SeparationRow {
  double value = 1.0;
  Vector3 dp = Vector3::Zero(), dp_other = Vector3::Zero();
  double dh = 0.0;
  Matrix3 pp = Matrix3::Zero(), pp_other = Matrix3::Zero(), other_other = Matrix3::Zero();
  Vector3 ph = Vector3::Zero(), other_h = Vector3::Zero();
  double hh = 0.0;
};

// The neighbour's plan at t_k, evaluated once per row, and its allowance's rate A' and
// curvature A''.
struct NeighbourMotion {
  Vector3 q_dot, q_ddot;
  double rate = 0.0, curvature = 0.0;
};

void separation_segment(const Separation& separation, const NeighbourPlan& neighbour, int k,
                        double t, double h, const NeighbourMotion& motion, const Vector3& p,
                        const Vector3& p_other, double sigma, SeparationRow& r) {
  constexpr double eps = 0.05;  // m: the smoothing of |S e| at no relative motion
  const Vector3 s = separation.downwash();
  const Vector3 &q_dot = motion.q_dot, &q_ddot = motion.q_ddot;
  const Vector3 a = s.cwiseProduct(sigma * (p - p_other) - h * q_dot);
  const double norm = std::sqrt(a.squaredNorm() + eps * eps);
  const Vector3 u = s.cwiseProduct(a) / norm;
  const Matrix3 H = (Matrix3(s.cwiseProduct(s).asDiagonal()) - u * u.transpose()) / norm;
  const Vector3 eta = -q_dot - k * h * q_ddot;
  const Vector3 e_hh = -2.0 * k * q_ddot - k * k * h * neighbour.jerk(t);
  r.value -= 0.5 * norm;
  r.dp -= 0.5 * sigma * u;
  r.dp_other += 0.5 * sigma * u;
  r.dh -= 0.5 * u.dot(eta);
  r.pp -= 0.5 * H;
  r.pp_other += 0.5 * H;
  r.other_other -= 0.5 * H;
  r.ph -= 0.5 * sigma * H * eta;
  r.other_h += 0.5 * sigma * H * eta;
  r.hh -= 0.5 * (eta.dot(H * eta) + u.dot(e_hh));
  // The allowance's growth over the first half of the segment ahead (the row at k + 1
  // holds the second half, A being increasing): g = h A'/2 + h^2 A''/8 at t_k, A''' = 0.
  if (sigma < 0.0) {
    r.value -= 0.5 * h * motion.rate + 0.125 * h * h * motion.curvature;
    r.dh -= 0.5 * motion.rate + (0.5 * k + 0.25) * h * motion.curvature;
    r.hh -= (k + 0.25) * motion.curvature;
  }
}

void separation_row(const Separation& separation, int j, int k, double h, const Vector3& p,
                    const Vector3& p_other, double sigma, SeparationRow& r) {
  const NeighbourPlan& neighbour = (*separation.neighbours)[j];
  const double t = separation.start_time + k * h;
  const Vector3 s = separation.downwash();
  const Vector3 a = s.cwiseProduct(p - (neighbour.position(t) + separation.offset[j]));
  const double distance = std::max(a.norm(), 1e-9);
  double rate = 0.0, curvature = 0.0;
  r.value = a.norm() - separation.required(j, t, &rate, &curvature);
  const Vector3 u = s.cwiseProduct(a) / distance;
  const Matrix3 H_d = (Matrix3(s.cwiseProduct(s).asDiagonal()) - u * u.transpose()) / distance;
  const NeighbourMotion motion{neighbour.velocity(t), neighbour.acceleration(t), rate, curvature};
  const Vector3& q_dot = motion.q_dot;
  r.dp = u;
  r.dh = -k * (u.dot(q_dot) + rate);
  r.pp = H_d;
  r.ph = -k * H_d * q_dot;
  r.hh = k * k * (q_dot.dot(H_d * q_dot) - u.dot(motion.q_ddot) - curvature);
  if (separation.segment_sweep)
    separation_segment(separation, neighbour, k, t, h, motion, p, p_other, sigma, r);
}

void separation_rows(const RowBlock& b, InequalityPass& e) {
  const Separation& separation = e.P.separation;
  const int k = b.index, N = e.x.N;
  const int other = k < N ? k + 1 : k - 1;  // the segment's other knot
  const double sigma = k < N ? -1.0 : 1.0;
  const Vector3& p = e.x.knots[k].p;
  const int held = separation.neighbours ? separation.neighbours->size() : 0;
  for (int j = 0; j < b.size; ++j) {
    const int row = b.row + j;
    SeparationRow r;
    if (j < held && !separation.ignored[j])
      separation_row(separation, j, k, e.x.h, p, e.x.knots[other].p, sigma, r);
    const double c = separation.scale;
    if (e.pass == Pass::values) {
      e.g[row] = c * r.value;
    } else if (e.pass == Pass::jacobian) {
      e.w->block(e.offset + row, e.v.p(k), c * r.dp.transpose());
      e.w->block(e.offset + row, e.v.p(other), c * r.dp_other.transpose());
      e.w->scalar(e.offset + row, e.v.h(), c * r.dh);
    } else {
      const double y = c * e.multiplier(row);
      e.w->symmetric(e.v.p(k), e.v.p(k), Matrix3(y * r.pp));
      e.w->symmetric(e.v.p(k), e.v.p(other), Matrix3(y * r.pp_other));
      e.w->symmetric(e.v.p(other), e.v.p(other), Matrix3(y * r.other_other));
      e.w->symmetric(e.v.p(k), e.v.h(), Vector3(y * r.ph));
      e.w->symmetric(e.v.p(other), e.v.h(), Vector3(y * r.other_h));
      e.w->symmetric(e.v.h(), e.v.h(), Eigen::Matrix<double, 1, 1>(y * r.hh));
    }
  }
}

void walk(const ConstraintRows& rows, InequalityPass& e, SolveProfile* profile) {
  const ProfileScope timed(profile, ProfileCategory::other_rows);
  for (const RowBlock& b : rows.inequalities()) {
    if (profile && (b.family == RowFamily::terrain || b.family == RowFamily::midpoint_terrain)) {
      const ProfileScope terrain(profile, ProfileCategory::terrain_rows);
      if (b.family == RowFamily::terrain)
        terrain_rows(b, e);
      else
        midpoint_terrain_rows(b, e);
      continue;
    }
    switch (b.family) {
      case RowFamily::spheres:
        sphere_rows(b, e);
        break;
      case RowFamily::floor:
        floor_row(b, e);
        break;
      case RowFamily::tilt:
        tilt_row(b, e);
        break;
      case RowFamily::terrain:
        terrain_rows(b, e);
        break;
      case RowFamily::ceiling:
        ceiling_row(b, e);
        break;
      case RowFamily::corridor:
        corridor_rows(b, e);
        break;
      case RowFamily::rate:
        rate_row(b, e);
        break;
      case RowFamily::speed:
        speed_row(b, e);
        break;
      case RowFamily::midpoint_terrain:
        midpoint_terrain_rows(b, e);
        break;
      case RowFamily::terminal_heading:
        terminal_heading_row(b, e);
        break;
      case RowFamily::separation:
        separation_rows(b, e);
        break;
      default:
        break;  // equality families are not in this list
    }
  }
}

}  // namespace

void TrajectoryNlp::write_inequality_values(const Trajectory& x, std::span<double> g) const {
  InequalityPass e{Pass::values, problem_, variables_, x, g, nullptr, {}, 0};
  walk(rows_, e, profile_);
}

void TrajectoryNlp::write_inequality_jacobian(const Trajectory& x, BlockWriter& w) const {
  InequalityPass e{Pass::jacobian, problem_, variables_, x, {}, &w, {}, equality_count()};
  walk(rows_, e, profile_);
}

void TrajectoryNlp::write_inequality_hessian(const Trajectory& x, std::span<const double> y,
                                             BlockWriter& w) const {
  InequalityPass e{Pass::hessian, problem_, variables_, x, {}, &w, y, equality_count()};
  walk(rows_, e, profile_);
}

}  // namespace dmoc::planner
