// Helpers shared by the NLP's translation units (not installed).
#pragma once

#include <cmath>

#include "dmoc/planner/problem.hpp"

namespace dmoc::planner::detail {

inline const Vector3 kE3 = Vector3::UnitZ();

// Gradient and Hessian of the floor height a sin(fx x) cos(fy y) + offset.
struct FloorDerivatives {
  Vector2 gradient;
  Eigen::Matrix2d hessian;
};
inline FloorDerivatives floor_derivatives(const AnalyticFloor& floor, double x, double y) {
  const double a = floor.amplitude, fx = floor.frequency_x, fy = floor.frequency_y;
  const double sx = std::sin(fx * x), cx = std::cos(fx * x);
  const double sy = std::sin(fy * y), cy = std::cos(fy * y);
  FloorDerivatives d;
  d.gradient = Vector2(a * fx * cx * cy, -a * fy * sx * sy);
  d.hessian << -a * fx * fx * sx * cy, -a * fx * fy * cx * sy, -a * fx * fy * cx * sy,
      -a * fy * fy * sx * cy;
  return d;
}

}  // namespace dmoc::planner::detail
