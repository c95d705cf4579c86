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
#pragma once

#include <cstdint>
#include <vector>

#include "dmoc/core/so3.hpp"

namespace octomap {
class OcTree;
}

namespace dmoc::planner {

struct GridGeometry {
  Vector3 origin = Vector3::Zero();  ///< centre of voxel (0, 0, 0)
  double resolution = 1.0;           ///< voxel edge (m)
  int nx = 0, ny = 0, nz = 0;
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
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
  GridGeometry grid_;
  std::vector<float> samples_;
  std::vector<float> coefficients_;  // prefiltered B-spline coefficients
};

}  // namespace dmoc::planner
