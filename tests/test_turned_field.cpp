// Distance fields on grids turned about z (corridors along a diagonal flight): the corridor's
// geometry, a quarter turn against the axis-aligned field sample for sample, and an
// arbitrary turn against exact distances. (Their derivatives are checked against finite
// differences in test_distance_field.cpp.)
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <random>

#include "dmoc/planner/map/distance_field.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

constexpr double kPi = 3.14159265358979323846;

// A sphere of radius 1 about (x, y, 0) as an OcTree of the given voxel.
octomap::OcTree sphere_tree(double resolution, double x, double y) {
  octomap::OcTree tree(resolution);
  const double half = 0.5 * resolution;
  for (double px = x - 1.5; px < x + 1.5; px += resolution)
    for (double py = y - 1.5; py < y + 1.5; py += resolution)
      for (double pz = -1.5; pz < 1.5; pz += resolution) {
        const octomap::point3d c =
            tree.keyToCoord(tree.coordToKey(px + half, py + half, pz + half));
        if (Vector3(c.x() - x, c.y() - y, c.z()).norm() < 1.0) tree.updateNode(c, true);
      }
  tree.updateInnerOccupancy();
  return tree;
}

TEST(TurnedField, ACorridorCoversItsSegmentAndHalfItsWidthAround) {
  const Vector2 a(10.0, 5.0), b(-30.0, 45.0);
  const GridGeometry g = SignedDistanceField::corridor(a, b, 8.0, -2.0, 12.0, 0.5);
  EXPECT_NEAR(g.yaw, std::atan2(40.0, -40.0), 1e-12);
  EXPECT_EQ(g.nx, static_cast<int>(std::ceil((std::hypot(40.0, 40.0) + 8.0) / 0.5)));
  EXPECT_EQ(g.ny, 16);
  EXPECT_EQ(g.nz, 28);
  const Vector2 along = (b - a).normalized(), across(-along.y(), along.x());
  for (double t : {-3.7, 0.0, 20.0, 56.5, 60.4}) {  // from a - 4 along to b + 4 along
    for (double side : {-3.7, 0.0, 3.7}) {
      const Vector2 q = a + t * along + side * across;
      EXPECT_TRUE(g.contains(Vector3(q.x(), q.y(), 5.0))) << t << " " << side;
    }
  }
  const Vector2 out = a + 20.0 * along + 4.5 * across;
  EXPECT_FALSE(g.contains(Vector3(out.x(), out.y(), 5.0)));
  EXPECT_TRUE(g.contains(Vector3(out.x(), out.y(), 5.0), 1.0));
  EXPECT_FALSE(g.contains(Vector3(a.x(), a.y(), 12.5)));
  // World bounds hold every voxel centre, and the round trip is the identity.
  Vector3 low, high;
  g.world_bounds(low, high);
  for (int k : {0, g.nz - 1})
    for (int j : {0, g.ny - 1})
      for (int i : {0, g.nx - 1}) {
        const Vector3 c = g.centre(i, j, k);
        EXPECT_TRUE((c.array() >= low.array() - 1e-9).all() &&
                    (c.array() <= high.array() + 1e-9).all());
        EXPECT_LT((g.to_grid(c) - (g.origin + g.resolution * Vector3(i, j, k))).norm(), 1e-12);
      }
}

TEST(TurnedField, AQuarterTurnSamplesTheTreeAsTheAxisAlignedGridDoes) {
  const octomap::OcTree tree = sphere_tree(0.25, 0.3, -0.2);
  // Axis-aligned over [-2, 2] x [-2, 2] x [-2, 2]; the same cells turned by pi / 2: the
  // grid's (i, j) is the world's (y, -x).
  const SignedDistanceField axis =
      SignedDistanceField::from_octree(tree, Vector3::Constant(-2.0), Vector3::Constant(2.0));
  GridGeometry turned = axis.grid();
  turned.yaw = 0.5 * kPi;
  const SignedDistanceField quarter = SignedDistanceField::from_octree(tree, turned);
  const GridGeometry& g = axis.grid();
  ASSERT_EQ(g.nx, 16);
  int occupied = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        // The turned voxel (i, j) sits at world (-y_j, x_i): the axis voxel (nx - 1 - j, i).
        const float expected = axis.samples()[g.index(g.nx - 1 - j, i, k)];
        ASSERT_EQ(quarter.samples()[g.index(i, j, k)], expected) << i << " " << j << " " << k;
        occupied += expected < 0.0f;
      }
  EXPECT_GT(occupied, 200);  // the sphere is there (4.19 m^3 / 0.0156 m^3 a voxel ~ 268)
  // Queries agree where both interpolate (spline rounding aside), gradients too.
  std::mt19937 random(2);
  std::uniform_real_distribution<double> uniform(-1.2, 1.2);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector3 p(uniform(random), uniform(random), uniform(random));
    Vector3 g_axis, g_quarter;
    EXPECT_NEAR(quarter.distance(p, &g_quarter), axis.distance(p, &g_axis), 1e-5);
    EXPECT_LT((g_quarter - g_axis).norm(), 1e-4);
  }
}

TEST(TurnedField, AnyTurnGivesTheSpheresDistanceToWithinAVoxel) {
  const octomap::OcTree tree = sphere_tree(0.1, 40.0, 30.0);
  // A corridor from (20, 15) to (60, 45): yaw 0.6435 rad, the sphere on its middle.
  const GridGeometry g =
      SignedDistanceField::corridor(Vector2(20.0, 15.0), Vector2(60.0, 45.0), 6.0, -4.0, 4.0, 0.1);
  const SignedDistanceField field = SignedDistanceField::from_octree(tree, g);
  EXPECT_GT(field.memory_bytes(), 0u);
  std::mt19937 random(4);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    Vector3 direction(uniform(random), uniform(random), uniform(random));
    direction.normalize();
    const double r = 0.3 + 1.7 * (0.5 + 0.5 * uniform(random));
    const Vector3 p = Vector3(40.0, 30.0, 0.0) + r * direction;
    Vector3 gradient;
    const double d = field.distance(p, &gradient);
    // The field's voxels are turned from the tree's and count as the sphere where they meet
    // it: its distance is the sphere's less up to ~2 voxels, more by interpolation only.
    EXPECT_LT(d, r - 1.0 + 0.1) << r;
    EXPECT_GT(d, r - 1.0 - 0.25) << r;
    if (r > 1.5) {  // away from the voxels' steps, the gradient points away from the centre
      EXPECT_GT(gradient.dot(direction), 0.9) << r;
    }
  }
}

}  // namespace
