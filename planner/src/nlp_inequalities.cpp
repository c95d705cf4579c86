// The inequality rows of problem (18) (nlp.hpp): values, Jacobian and Hessian, in one
// row order: per knot (spheres, floor, tilt, terrain per body sphere, ceiling, corridor),
// then per segment (|Omega|, terrain at the midpoint per body sphere).
#include <cmath>

#include "dmoc/core/discrete_hessians.hpp"
#include "dmoc/planner/clearance.hpp"
#include "dmoc/planner/nlp.hpp"
#include "nlp_detail.hpp"

namespace dmoc::planner {

using detail::floor_derivatives;
using detail::FloorDerivatives;
using detail::kE3;

void TrajectoryNlp::write_inequality_values(const Trajectory& x, std::span<double> g) const {
  const ProblemDefinition& P = problem_;
  const int N = P.N;
  const double h = x.h;
  int row = 0;
  const TerrainClearance& terrain = P.terrain;
  const BodyGeometry& body = P.vehicle.body;
  ClearanceDerivatives clearance;
  for (int k = 0; k <= N; ++k) {
    const Knot& knot = x.knots[k];
    for (int j = 0; j < P.sphere_count; ++j) {
      const SphereObstacle& sphere = P.spheres[j];
      g[row++] = (knot.p - sphere.center).norm() - sphere.radius;
    }
    if (P.floor.enabled) g[row++] = knot.p.z() - P.floor.height(knot.p.x(), knot.p.y());
    if (P.tilt_max > 0.0) g[row++] = knot.R(2, 2) - std::cos(P.tilt_max);
    if (terrain.enabled()) {
      for (int j = 0; j < body.sphere_count; ++j) {
        knot_clearance(*terrain.field, knot.R, knot.p, body.spheres[j].center,
                       body.spheres[j].radius, terrain.safety_at(k, N), false, clearance);
        g[row++] = clearance.value;
      }
    }
    if (std::isfinite(P.ceiling)) g[row++] = P.ceiling - knot.p.z();
    if (P.corridor.enabled) {
      g[row++] = knot.p.x() - P.corridor.x_min;
      g[row++] = P.corridor.x_max - knot.p.x();
      g[row++] = knot.p.y() - P.corridor.y_min;
      g[row++] = P.corridor.y_max - knot.p.y();
    }
  }
  for (int k = 0; k < N; ++k) {
    if (P.Omega_max > 0.0) g[row++] = P.Omega_max * P.Omega_max - x.Omega[k].squaredNorm();
    if (terrain.enabled() && terrain.at_midpoints) {
      for (int j = 0; j < body.sphere_count; ++j) {
        midpoint_clearance(*terrain.field, x.knots[k].R, x.knots[k].p, x.knots[k + 1].p, x.Omega[k],
                           h, body.spheres[j].center, body.spheres[j].radius,
                           terrain.safety_at(k + 0.5, N), false, clearance);
        g[row++] = clearance.value;
      }
    }
  }
}

void TrajectoryNlp::write_inequality_jacobian(const Trajectory& x, BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  const int N = P.N;
  const double h = x.h;
  int row = equality_count();
  const TerrainClearance& terrain = P.terrain;
  const BodyGeometry& body = P.vehicle.body;
  ClearanceDerivatives clearance;
  for (int k = 0; k <= N; ++k) {
    const Knot& knot = x.knots[k];
    for (int j = 0; j < P.sphere_count; ++j) {
      const Vector3 d = knot.p - P.spheres[j].center;
      const double distance = d.norm();
      w.block(row++, v.p(k),
              (distance > 0.0 ? Vector3(d / distance) : Vector3::UnitZ()).transpose());
    }
    if (P.floor.enabled) {
      const FloorDerivatives f = floor_derivatives(P.floor, knot.p.x(), knot.p.y());
      w.block(row++, v.p(k), Vector3(-f.gradient[0], -f.gradient[1], 1.0).transpose());
    }
    if (P.tilt_max > 0.0) {
      const Vector3 mu = knot.R.transpose() * kE3;
      w.block(row++, v.delta(k), kE3.cross(mu).transpose());
    }
    if (terrain.enabled()) {
      for (int j = 0; j < body.sphere_count; ++j) {
        knot_clearance(*terrain.field, knot.R, knot.p, body.spheres[j].center,
                       body.spheres[j].radius, terrain.safety_at(k, N), false, clearance);
        w.block(row, v.delta(k), clearance.gradient.segment<3>(0).transpose());
        w.block(row, v.p(k), clearance.gradient.segment<3>(3).transpose());
        ++row;
      }
    }
    if (std::isfinite(P.ceiling)) w.block(row++, v.p(k), Vector3(0.0, 0.0, -1.0).transpose());
    if (P.corridor.enabled) {
      w.scalar(row++, v.p(k), 1.0);
      w.scalar(row++, v.p(k), -1.0);
      w.scalar(row++, v.p(k) + 1, 1.0);
      w.scalar(row++, v.p(k) + 1, -1.0);
    }
  }
  for (int k = 0; k < N; ++k) {
    if (P.Omega_max > 0.0) w.block(row++, v.Omega(k), (-2.0 * x.Omega[k]).transpose());
    if (terrain.enabled() && terrain.at_midpoints) {
      for (int j = 0; j < body.sphere_count; ++j) {
        midpoint_clearance(*terrain.field, x.knots[k].R, x.knots[k].p, x.knots[k + 1].p, x.Omega[k],
                           h, body.spheres[j].center, body.spheres[j].radius,
                           terrain.safety_at(k + 0.5, N), false, clearance);
        const auto& gradient = clearance.gradient;
        w.block(row, v.delta(k), gradient.segment<3>(0).transpose());
        w.block(row, v.p(k), gradient.segment<3>(3).transpose());
        w.block(row, v.p(k + 1), gradient.segment<3>(6).transpose());
        w.block(row, v.Omega(k), gradient.segment<3>(9).transpose());
        w.scalar(row, v.h(), gradient[12]);
        ++row;
      }
    }
  }
}

void TrajectoryNlp::write_inequality_hessian(const Trajectory& x, std::span<const double> y,
                                             BlockWriter& w) const {
  const ProblemDefinition& P = problem_;
  const VariableLayout& v = variables_;
  const int N = P.N;
  const double h = x.h;
  int row = equality_count();
  const TerrainClearance& terrain = P.terrain;
  const BodyGeometry& body = P.vehicle.body;
  ClearanceDerivatives clearance;
  for (int k = 0; k <= N; ++k) {
    const Knot& knot = x.knots[k];
    for (int j = 0; j < P.sphere_count; ++j) {
      const Vector3 d = knot.p - P.spheres[j].center;
      const double distance = std::max(d.norm(), 1e-12);
      const Vector3 n = d / distance;
      w.symmetric(v.p(k), v.p(k),
                  (y[row++] / distance) * (Matrix3::Identity() - n * n.transpose()));
    }
    if (P.floor.enabled) {
      const FloorDerivatives f = floor_derivatives(P.floor, knot.p.x(), knot.p.y());
      w.symmetric(v.p(k), v.p(k), Eigen::Matrix2d(-y[row++] * f.hessian));
    }
    if (P.tilt_max > 0.0) {
      const Vector3 mu = knot.R.transpose() * kE3;
      w.symmetric(v.delta(k), v.delta(k), y[row++] * rotated_vector_hessian(mu, kE3));
    }
    if (terrain.enabled()) {
      for (int j = 0; j < body.sphere_count; ++j) {
        knot_clearance(*terrain.field, knot.R, knot.p, body.spheres[j].center,
                       body.spheres[j].radius, terrain.safety_at(k, N), true, clearance);
        const auto weighted = (y[row++] * clearance.hessian.topLeftCorner<6, 6>()).eval();
        w.symmetric(v.delta(k), v.delta(k), weighted.topLeftCorner<3, 3>());
        w.symmetric(v.delta(k), v.p(k), weighted.topRightCorner<3, 3>());
        w.symmetric(v.p(k), v.p(k), weighted.bottomRightCorner<3, 3>());
      }
    }
    if (std::isfinite(P.ceiling)) ++row;  // linear
    if (P.corridor.enabled) row += 4;     // linear
  }
  for (int k = 0; k < N; ++k) {
    if (P.Omega_max > 0.0) {
      w.symmetric(v.Omega(k), v.Omega(k), (-2.0 * y[row++]) * Matrix3::Identity());
    }
    if (terrain.enabled() && terrain.at_midpoints) {
      const std::array<int, 5> offset = {v.delta(k), v.p(k), v.p(k + 1), v.Omega(k), v.h()};
      const std::array<int, 5> start = {0, 3, 6, 9, 12}, size = {3, 3, 3, 3, 1};
      for (int j = 0; j < body.sphere_count; ++j) {
        midpoint_clearance(*terrain.field, x.knots[k].R, x.knots[k].p, x.knots[k + 1].p, x.Omega[k],
                           h, body.spheres[j].center, body.spheres[j].radius,
                           terrain.safety_at(k + 0.5, N), true, clearance);
        const Eigen::Matrix<double, 13, 13> weighted = y[row++] * clearance.hessian;
        for (int first = 0; first < 5; ++first) {
          for (int second = first; second < 5; ++second) {
            w.symmetric(offset[first], offset[second],
                        weighted.block(start[first], start[second], size[first], size[second]));
          }
        }
      }
    }
  }
}

}  // namespace dmoc::planner
