// The signed distance field: exact distances on simple shapes, signs, and derivatives of
// the interpolant against finite differences.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <random>

#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/planner/transcription/clearance.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

// Ground below z = 0 (cells with centre z < 0 occupied) in a 4 x 4 x 12 m box.
SignedDistanceField half_space(double resolution) {
  GridGeometry g;
  g.resolution = resolution;
  g.nx = static_cast<int>(4.0 / resolution);
  g.ny = g.nx;
  g.nz = static_cast<int>(12.0 / resolution);
  g.origin = Vector3(0.5 * resolution, 0.5 * resolution, -5.0 + 0.5 * resolution);
  std::vector<std::uint8_t> occupied(g.size());
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        occupied[g.index(i, j, k)] = g.origin.z() + k * resolution < 0.0 ? 1 : 0;
  return SignedDistanceField::from_occupancy(g, occupied);
}

TEST(DistanceField, HalfSpaceDistanceIsHeightAboveGround) {
  const SignedDistanceField field = half_space(0.25);
  // Mirror boundaries bend the linear field near the box faces; the error decays by
  // |sqrt(3) - 2| = 0.27 per voxel, so points 2 m (8 voxels) inside are exact to ~1e-5.
  for (double z : {-1.3, -0.4, 0.1, 0.6, 1.7, 3.1}) {
    Vector3 gradient;
    const double d = field.distance(Vector3(2.0, 2.1, z), &gradient);
    EXPECT_NEAR(d, z, 1e-4) << z;
    EXPECT_NEAR(gradient.z(), 1.0, 1e-4);
    EXPECT_NEAR(gradient.head<2>().norm(), 0.0, 1e-6);
  }
}

TEST(DistanceField, SphereObstacleDistances) {
  GridGeometry g;
  g.resolution = 0.1;
  g.nx = g.ny = g.nz = 60;
  g.origin = Vector3::Constant(-3.0 + 0.05);
  std::vector<std::uint8_t> occupied(g.size());
  const double radius = 1.0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vector3 c = g.origin + g.resolution * Vector3(i, j, k);
        occupied[g.index(i, j, k)] = c.norm() < radius ? 1 : 0;
      }
  const SignedDistanceField field = SignedDistanceField::from_occupancy(g, occupied);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Vector3 direction(uniform(random), uniform(random), uniform(random));
    direction.normalize();
    const double r = 0.3 + 1.9 * (0.5 + 0.5 * uniform(random));
    const double d = field.distance(r * direction);
    EXPECT_NEAR(d, r - radius, 0.75 * g.resolution) << r;  // voxelization error
  }
}

// A rough field (random occupancy blobs) on a grid turned by yaw: the gradient and Hessian
// against central differences of the value and gradient.
void expect_derivatives_match_finite_differences(double yaw) {
  GridGeometry g;
  g.resolution = 0.2;
  g.nx = 20;
  g.ny = 16;
  g.nz = 12;
  g.origin = Vector3(-2.0, -1.5, -1.0);
  g.yaw = yaw;
  std::mt19937 random(5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<std::uint8_t> occupied(g.size());
  for (auto& cell : occupied)
    cell = uniform(random) < 0.15 ? 1 : 0;
  const SignedDistanceField field = SignedDistanceField::from_occupancy(g, occupied);
  const double e = 1e-5;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3 p =
        g.to_world(g.origin + Vector3(uniform(random) * 3.6 + 0.1, uniform(random) * 2.8 + 0.1,
                                      uniform(random) * 2.0 + 0.1));
    Vector3 gradient;
    Matrix3 hessian;
    field.distance(p, &gradient, &hessian);
    EXPECT_LT((hessian - hessian.transpose()).norm(), 1e-9);
    for (int a = 0; a < 3; ++a) {
      const Vector3 step = e * Vector3::Unit(a);
      Vector3 g_plus, g_minus;
      const double plus = field.distance(p + step, &g_plus);
      const double minus = field.distance(p - step, &g_minus);
      EXPECT_NEAR((plus - minus) / (2 * e), gradient[a], 1e-6 * std::max(1.0, gradient.norm()));
      EXPECT_LT(((g_plus - g_minus) / (2 * e) - hessian.col(a)).norm(),
                1e-5 * std::max(1.0, hessian.norm()));
    }
  }
}

TEST(DistanceField, GradientAndHessianMatchFiniteDifferences) {
  expect_derivatives_match_finite_differences(0.0);
}

TEST(DistanceField, OnATurnedGridGradientAndHessianMatchFiniteDifferences) {
  expect_derivatives_match_finite_differences(0.7);
}

// Evaluates the midpoint clearance at z = (delta, p_k, p_next, Omega, h) around a base.
struct MidpointPoint {
  Matrix3 R;
  Vector3 p_k, p_next, Omega;
  double h;
  MidpointPoint moved(int i, double e) const {
    MidpointPoint m = *this;
    if (i < 3)
      m.R = R * so3::cay(e * Vector3::Unit(i));
    else if (i < 6)
      m.p_k[i - 3] += e;
    else if (i < 9)
      m.p_next[i - 6] += e;
    else if (i < 12)
      m.Omega[i - 9] += e;
    else
      m.h += e;
    return m;
  }
};

TEST(Clearance, KnotAndMidpointDerivativesMatchFiniteDifferences) {
  GridGeometry g;
  g.resolution = 0.2;
  g.nx = 30;
  g.ny = 30;
  g.nz = 30;
  g.origin = Vector3(-3.0, -3.0, -3.0);
  std::mt19937 random(9);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<std::uint8_t> occupied(g.size());
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vector3 c = g.origin + g.resolution * Vector3(i, j, k);
        occupied[g.index(i, j, k)] =
            c.z() < 0.3 * std::sin(2.0 * c.x()) - 1.5 || (c - Vector3(1, 1, 1)).norm() < 0.8;
      }
  const SignedDistanceField field = SignedDistanceField::from_occupancy(g, occupied);
  const double e = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    MidpointPoint base{so3::cay(Vector3(uniform(random), uniform(random), uniform(random))),
                       Vector3(uniform(random), uniform(random), uniform(random)),
                       Vector3(uniform(random), uniform(random), uniform(random)),
                       2.0 * Vector3(uniform(random), uniform(random), uniform(random)),
                       0.1 + 0.3 * (1.0 + uniform(random))};
    const Vector3 b(0.3 * uniform(random), 0.2 * uniform(random), 0.1 * uniform(random));
    auto midpoint = [&](const MidpointPoint& m, bool hessian) {
      ClearanceDerivatives d;
      midpoint_clearance(field, m.R, m.p_k, m.p_next, m.Omega, m.h, b, 0.3, 0.2, hessian, d);
      return d;
    };
    auto knot = [&](const MidpointPoint& m, bool hessian) {
      ClearanceDerivatives d;
      knot_clearance(field, m.R, m.p_k, b, 0.3, 0.2, hessian, d);
      return d;
    };
    for (int form = 0; form < 2; ++form) {
      auto evaluate = [&](const MidpointPoint& m, bool hessian) {
        return form == 0 ? midpoint(m, hessian) : knot(m, hessian);
      };
      const int size = form == 0 ? 13 : 6;
      const ClearanceDerivatives d = evaluate(base, true);
      Eigen::MatrixXd numeric(size, size);
      for (int i = 0; i < size; ++i) {
        const ClearanceDerivatives plus = evaluate(base.moved(i, e), false);
        const ClearanceDerivatives minus = evaluate(base.moved(i, -e), false);
        EXPECT_NEAR((plus.value - minus.value) / (2 * e), d.gradient[i], 1e-6) << form << " " << i;
        numeric.col(i) = (plus.gradient - minus.gradient).head(size) / (2 * e);
      }
      const Eigen::MatrixXd symmetric = 0.5 * (numeric + numeric.transpose());
      EXPECT_LT((symmetric - d.hessian.topLeftCorner(size, size)).cwiseAbs().maxCoeff(),
                1e-5 * std::max(1.0, d.hessian.cwiseAbs().maxCoeff()))
          << "form " << form << "\nanalytic\n"
          << d.hessian.topLeftCorner(size, size) << "\nnumeric\n"
          << symmetric;
    }
  }
}

TEST(DistanceField, SamplesAreSignedAndTheSplineInterpolatesThem) {
  const SignedDistanceField field = half_space(0.5);
  const GridGeometry& g = field.grid();
  for (int k = 0; k < g.nz; ++k) {
    const Vector3 centre = g.origin + g.resolution * Vector3(3, 4, k);
    const double sample = field.samples()[g.index(3, 4, k)];
    EXPECT_NEAR(field.distance(centre), sample, 1e-5);
    EXPECT_EQ(sample < 0.0, centre.z() < 0.0);
  }
}

TEST(DistanceField, FromOctreeMatchesTheOccupancy) {
  octomap::OcTree tree(0.25);
  for (double x = 0.125; x < 4.0; x += 0.25)
    for (double y = 0.125; y < 4.0; y += 0.25)
      for (double z = -1.875; z < 4.0; z += 0.25)
        tree.updateNode(x, y, z, z < 0.0);
  tree.updateInnerOccupancy();
  const SignedDistanceField field =
      SignedDistanceField::from_octree(tree, Vector3(0, 0, -2), Vector3(4, 4, 4));
  EXPECT_EQ(field.grid().nx, 16);
  EXPECT_EQ(field.grid().nz, 24);
  EXPECT_NEAR(field.distance(Vector3(2.0, 2.0, 1.3)), 1.3, 1e-3);  // near the box faces
  EXPECT_NEAR(field.distance(Vector3(2.0, 2.0, -0.8)), -0.8, 1e-3);
}

TEST(DistanceField, QueriesAllocateNothing) {
  const SignedDistanceField field = half_space(0.25);
  GridGeometry turned = field.grid();  // the same samples on a turned grid
  turned.yaw = 0.4;
  std::vector<std::uint8_t> occupied(turned.size());
  for (std::size_t i = 0; i < occupied.size(); ++i)
    occupied[i] = field.samples()[i] < 0.0f ? 1 : 0;
  const SignedDistanceField turned_field = SignedDistanceField::from_occupancy(turned, occupied);
  Vector3 gradient;
  Matrix3 hessian;
  double sum = 0.0;
  const long before = dmoc::diagnostics::allocation_count();
  for (int i = 0; i < 1000; ++i) {
    sum += field.distance(Vector3(1.0, 2.0, 0.001 * i), &gradient, &hessian);
    sum += turned_field.distance(Vector3(0.5, 2.0, 0.001 * i), &gradient, &hessian);
  }
  EXPECT_EQ(dmoc::diagnostics::allocation_count() - before, 0);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
