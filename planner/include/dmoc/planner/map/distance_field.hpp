// A signed distance field over the flight region, built once per map, for the clearance
// constraints H = dist(A(R, p), O) - d_s of section V.
//
// Build: occupancy is sampled at voxel centres of a regular grid over a box (from an
// OcTree or directly), and an exact Euclidean distance transform (Felzenszwalb and
// Huttenlocher, separable) is run on both phases, so the field is signed: positive in
// free space, negative inside the ground. Query: a cubic B-spline through the samples
// (coefficients prefiltered so that the spline interpolates them), which is C2: the
// value, gradient and Hessian are continuous, as the SQP with an exact Hessian needs.
// Queries outside the box are clamped to its boundary. Queries allocate nothing.
//
// The box may be turned about z (GridGeometry::yaw): a corridor along a long diagonal
// flight, fine near it, without the whole map's axis-aligned box. Queries then rotate p into
// the grid's frame and the gradient and Hessian back (g = R g_grid, H = R H_grid R^T).
#pragma once

#include <cstdint>
#include <vector>

#include "dmoc/core/so3.hpp"

namespace octomap {
class OcTree;
}

namespace dmoc::planner {

struct GridGeometry {
  Vector3 origin = Vector3::Zero();  ///< centre of voxel (0, 0, 0), in the grid's frame
  double resolution = 1.0;           ///< voxel edge (m)
  int nx = 0, ny = 0, nz = 0;
  /// The grid's axes are the world's turned by yaw about z (through the world's origin):
  /// p_world = Rz(yaw) p_grid. 0: axis-aligned.
  double yaw = 0.0;
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
  /// A world point in the grid's frame, and back.
  Vector3 to_grid(const Vector3& p) const;
  Vector3 to_world(const Vector3& q) const;
  /// The centre of voxel (i, j, k) in the world.
  Vector3 centre(int i, int j, int k) const {
    return to_world(origin + resolution * Vector3(i, j, k));
  }
  /// The first and last voxel centres, in the grid's frame.
  Vector3 first() const { return origin; }
  Vector3 last() const { return origin + resolution * Vector3(nx - 1, ny - 1, nz - 1); }
  /// Whether a world point lies within margin of the box of voxel centres.
  bool contains(const Vector3& p, double margin = 0.0) const;
  /// The world's axis-aligned box around a box [low, high] of the grid's frame, and around
  /// the grid's box of voxel centres.
  void world_box(const Vector3& low, const Vector3& high, Vector3& world_low,
                 Vector3& world_high) const;
  void world_bounds(Vector3& low, Vector3& high) const;
};

class SignedDistanceField {
 public:
  SignedDistanceField() = default;

  /// From occupancy at voxel centres (1 = occupied), laid out by GridGeometry::index.
  static SignedDistanceField from_occupancy(const GridGeometry& grid,
                                            const std::vector<std::uint8_t>& occupied);

  /// Samples an OcTree over [minimum, maximum] at the given resolution (the tree's own by
  /// default). Unknown space counts as occupied when unknown_is_occupied. With
  /// fill_below_surface (a map of a DEM's surface shell), every cell below a column's
  /// highest occupied cell is occupied: ground all the way down.
  static SignedDistanceField from_octree(const octomap::OcTree& tree, const Vector3& minimum,
                                         const Vector3& maximum, double resolution = 0.0,
                                         bool unknown_is_occupied = false,
                                         bool fill_below_surface = false);
  /// The same on a given grid, which may be turned (a voxel is occupied when its centre lies
  /// in an occupied leaf). With sides_occupied (a corridor), the voxels on the box's four
  /// vertical faces are occupied: beyond them the map is not known, and plans keep off them
  /// as off the ground (the field is then the least of the distance to the ground within the
  /// box and to its sides, which it is beyond the box too).
  static SignedDistanceField from_octree(const octomap::OcTree& tree, const GridGeometry& grid,
                                         bool unknown_is_occupied = false,
                                         bool fill_below_surface = false,
                                         bool sides_occupied = false);
  bool sides_occupied() const { return sides_occupied_; }

  /// A grid turned along the segment from a to b (xy), covering it (and every point of
  /// `through`, e.g. a route's waypoints) and width / 2 on every side, over z in
  /// [z_min, z_max], at the resolution. Counts are capped at 2^30 each: check size().
  static GridGeometry corridor(const Vector2& a, const Vector2& b, double width, double z_min,
                               double z_max, double resolution,
                               const std::vector<Vector2>& through = {});

  bool empty() const { return coefficients_.empty(); }
  const GridGeometry& grid() const { return grid_; }
  /// The sampled distances (before interpolation), by GridGeometry::index.
  const std::vector<float>& samples() const { return samples_; }
  std::size_t memory_bytes() const {
    return samples_.size() * sizeof(float) + coefficients_.size() * sizeof(float);
  }

  /// Signed distance at p (m), with optional gradient and Hessian in p.
  double distance(const Vector3& p, Vector3* gradient = nullptr, Matrix3* hessian = nullptr) const;

 private:
  double distance_in_grid(const Vector3& p, Vector3* gradient, Matrix3* hessian) const;

  GridGeometry grid_;
  double cos_yaw_ = 1.0, sin_yaw_ = 0.0;
  bool sides_occupied_ = false;
  std::vector<float> samples_;
  std::vector<float> coefficients_;  // prefiltered B-spline coefficients
};

}  // namespace dmoc::planner
