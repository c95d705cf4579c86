// The signed distance field: exact distances on simple shapes, signs, and derivatives of
// the interpolant against finite differences.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <random>

#include "allocation_counter.hpp"
#include "dmoc/planner/distance_field.hpp"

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

TEST(DistanceField, GradientAndHessianMatchFiniteDifferences) {
  // A rough field: random occupancy blobs.
  GridGeometry g;
  g.resolution = 0.2;
  g.nx = 20;
  g.ny = 16;
  g.nz = 12;
  g.origin = Vector3(-2.0, -1.5, -1.0);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<std::uint8_t> occupied(g.size());
  for (auto& cell : occupied)
    cell = uniform(random) < 0.15 ? 1 : 0;
  const SignedDistanceField field = SignedDistanceField::from_occupancy(g, occupied);
  const double e = 1e-5;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3 p = g.origin + Vector3(uniform(random) * 3.6 + 0.1, uniform(random) * 2.8 + 0.1,
                                         uniform(random) * 2.0 + 0.1);
    Vector3 gradient;
    Matrix3 hessian;
    field.distance(p, &gradient, &hessian);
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
  Vector3 gradient;
  Matrix3 hessian;
  double sum = 0.0;
  const long before = dmoc::testing::allocation_count();
  for (int i = 0; i < 1000; ++i)
    sum += field.distance(Vector3(1.0, 2.0, 0.001 * i), &gradient, &hessian);
  EXPECT_EQ(dmoc::testing::allocation_count() - before, 0);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
