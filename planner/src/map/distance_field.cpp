#include "dmoc/planner/map/distance_field.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace dmoc::planner {

namespace {

// 1D squared distance transform of f (Felzenszwalb and Huttenlocher 2012), in place.
// Non-features carry kFar, which stays far beyond any real squared distance.
constexpr double kFar = 1e20;
void distance_transform_1d(std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                           std::vector<double>& z, int n) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInfinity;
  z[1] = kInfinity;
  for (int q = 1; q < n; ++q) {
    double s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    while (s <= z[k]) {
      --k;
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInfinity;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q)
      ++k;
    const double diff = q - v[k];
    d[q] = diff * diff + f[v[k]];
  }
  for (int q = 0; q < n; ++q)
    f[q] = d[q];
}

// Squared Euclidean distance (in voxels) from every cell to the nearest feature cell. Held
// in float: integer squared distances are exact in it up to 2^24 (4096 voxels).
// The features: the occupied cells, or the free ones.
std::vector<float> squared_distance(const GridGeometry& g,
                                    const std::vector<std::uint8_t>& occupied, bool to_occupied) {
  std::vector<float> grid(g.size());
  for (std::size_t i = 0; i < grid.size(); ++i)
    grid[i] = (occupied[i] != 0) == to_occupied ? 0.0f : static_cast<float>(kFar);
  const int longest = std::max({g.nx, g.ny, g.nz});
  std::vector<double> f(longest), d(longest), z(longest + 1);
  std::vector<int> v(longest);
  auto pass = [&](int n, auto at) {
    for (int q = 0; q < n; ++q)
      f[q] = grid[at(q)];
    distance_transform_1d(f, d, v, z, n);
    for (int q = 0; q < n; ++q)
      grid[at(q)] = static_cast<float>(f[q]);
  };
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      pass(g.nx, [&](int q) { return g.index(q, j, k); });
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i)
      pass(g.ny, [&](int q) { return g.index(i, q, k); });
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      pass(g.nz, [&](int q) { return g.index(i, j, q); });
  return grid;
}

// Cubic B-spline interpolation prefilter along one line (mirror boundaries; Unser 1999).
void prefilter_line(std::vector<double>& c, int n) {
  if (n < 2) return;
  const double pole = std::sqrt(3.0) - 2.0;
  for (int i = 0; i < n; ++i)
    c[i] *= 6.0;                        // (1 - z)(1 - 1/z)
  const int horizon = std::min(n, 30);  // |z|^30 < 1e-17
  double sum = c[0], power = pole;
  for (int i = 1; i < horizon; ++i) {
    sum += power * c[i];
    power *= pole;
  }
  c[0] = sum;
  for (int i = 1; i < n; ++i)
    c[i] += pole * c[i - 1];
  c[n - 1] = (pole / (pole * pole - 1.0)) * (c[n - 1] + pole * c[n - 2]);
  for (int i = n - 2; i >= 0; --i)
    c[i] = pole * (c[i + 1] - c[i]);
}

int mirror(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * n - 2;
  i = std::abs(i) % period;
  return i < n ? i : period - i;
}

// Basis weights and derivatives at fraction t for taps -1, 0, 1, 2.
struct Weights {
  double w[4], d[4], dd[4];
};
Weights weights(double t) {
  const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
  Weights w;
  w.w[0] = s * s * s / 6.0;
  w.w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  w.w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  w.w[3] = t3 / 6.0;
  w.d[0] = -0.5 * s * s;
  w.d[1] = 1.5 * t2 - 2.0 * t;
  w.d[2] = -1.5 * t2 + t + 0.5;
  w.d[3] = 0.5 * t2;
  w.dd[0] = s;
  w.dd[1] = 3.0 * t - 2.0;
  w.dd[2] = -3.0 * t + 1.0;
  w.dd[3] = t;
  return w;
}

}  // namespace

SignedDistanceField SignedDistanceField::from_occupancy(const GridGeometry& grid,
                                                        const std::vector<std::uint8_t>& occupied) {
  SignedDistanceField field;
  field.grid_ = grid;
  field.cos_yaw_ = std::cos(grid.yaw);
  field.sin_yaw_ = std::sin(grid.yaw);
  const std::size_t size = grid.size();
  // Distances between voxel centres, less half a voxel: the surface lies between them. One
  // phase at a time, so that one squared-distance grid is held at once.
  const double cap =
      std::sqrt(double(grid.nx) * grid.nx + double(grid.ny) * grid.ny + double(grid.nz) * grid.nz);
  field.samples_.resize(size);
  {
    const std::vector<float> to_occupied = squared_distance(grid, occupied, true);
    for (std::size_t i = 0; i < size; ++i)
      if (!occupied[i])
        field.samples_[i] = static_cast<float>(
            (std::min(std::sqrt(double(to_occupied[i])), cap) - 0.5) * grid.resolution);
  }
  {
    const std::vector<float> to_free = squared_distance(grid, occupied, false);
    for (std::size_t i = 0; i < size; ++i)
      if (occupied[i])
        field.samples_[i] = static_cast<float>(
            -(std::min(std::sqrt(double(to_free[i])), cap) - 0.5) * grid.resolution);
  }
  // Separable prefilter, in double, then stored as float.
  std::vector<double> coefficients(field.samples_.begin(), field.samples_.end());
  const int longest = std::max({grid.nx, grid.ny, grid.nz});
  std::vector<double> line(longest);
  auto filter = [&](int n, auto at) {
    for (int q = 0; q < n; ++q)
      line[q] = coefficients[at(q)];
    prefilter_line(line, n);
    for (int q = 0; q < n; ++q)
      coefficients[at(q)] = line[q];
  };
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      filter(grid.nx, [&](int q) { return grid.index(q, j, k); });
  for (int k = 0; k < grid.nz; ++k)
    for (int i = 0; i < grid.nx; ++i)
      filter(grid.ny, [&](int q) { return grid.index(i, q, k); });
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i)
      filter(grid.nz, [&](int q) { return grid.index(i, j, q); });
  field.coefficients_.assign(coefficients.begin(), coefficients.end());
  return field;
}

namespace {

// The cells (first..last along one axis) whose centres fall inside a leaf [centre - half,
// centre + half].
void cells_within(double centre, double half, double origin, double r, int n, int& first,
                  int& last) {
  first = std::max(0, static_cast<int>(std::ceil((centre - half - origin) / r - 1e-9)));
  last = std::min(n - 1, static_cast<int>(std::floor((centre + half - origin) / r - 1e-9)));
}

}  // namespace

namespace {

// Occupancy of a grid's voxels from the tree's leaves in the given world boxes (a turned
// grid's strips; they may overlap: a leaf met twice writes the same cells).
// The grid's columns under an OcTree leaf: every column whose centre lies in the leaf's
// square (xy); on a turned grid with `meets`, every column whose square meets the leaf's:
// conservative for occupied leaves, as turned centres sample the tree's axis-aligned voxels
// unevenly (separating axes: the grid's and the world's).
class LeafColumns {
 public:
  explicit LeafColumns(const GridGeometry& grid)
      : grid_(grid), turned_(grid.yaw != 0.0), c_(std::cos(grid.yaw)), s_(std::sin(grid.yaw)) {}
  bool turned() const { return turned_; }

  template <typename Column>
  void for_each(const octomap::point3d& centre, double half, bool meets, Column&& column) const {
    const double r = grid_.resolution;
    int i0, i1, j0, j1;
    if (!turned_) {
      cells_within(centre.x(), half, grid_.origin.x(), r, grid_.nx, i0, i1);
      cells_within(centre.y(), half, grid_.origin.y(), r, grid_.ny, j0, j1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          column(i, j);
      return;
    }
    const double qx = c_ * centre.x() + s_ * centre.y(), qy = -s_ * centre.x() + c_ * centre.y();
    const double spread = std::abs(c_) + std::abs(s_);
    const double cell = meets ? 0.5 * r : 0.0;
    const double on_grid_axes = cell + half * spread, on_world_axes = half + cell * spread;
    cells_within(qx, on_grid_axes, grid_.origin.x(), r, grid_.nx, i0, i1);
    cells_within(qy, on_grid_axes, grid_.origin.y(), r, grid_.ny, j0, j1);
    const double tolerance = 1e-9 * r;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double gx = grid_.origin.x() + i * r, gy = grid_.origin.y() + j * r;
        const double x = c_ * gx - s_ * gy, y = s_ * gx + c_ * gy;
        if (std::abs(x - centre.x()) < on_world_axes - tolerance &&
            std::abs(y - centre.y()) < on_world_axes - tolerance &&
            (!meets || (std::abs(gx - qx) < on_grid_axes - tolerance &&
                        std::abs(gy - qy) < on_grid_axes - tolerance)))
          column(i, j);
      }
  }

 private:
  const GridGeometry& grid_;
  bool turned_;
  double c_, s_;
};

// Columns with ground above the box are ground all through it; every column is ground from
// its highest occupied cell down.
void fill_below(const octomap::OcTree& tree, const GridGeometry& grid,
                const std::vector<std::pair<Vector3, Vector3>>& boxes, const LeafColumns& columns,
                std::vector<std::uint8_t>& occupied) {
  std::vector<std::uint8_t> above(static_cast<std::size_t>(grid.nx) * grid.ny, 0);
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  for (const auto& [minimum, maximum] : boxes) {
    if (!(z1 > maximum.z())) continue;
    const octomap::point3d top(maximum.x(), maximum.y(), z1);
    const octomap::point3d bottom(minimum.x(), minimum.y(), maximum.z());
    for (auto it = tree.begin_leafs_bbx(bottom, top), end = tree.end_leafs_bbx(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const double half = 0.5 * it.getSize();
      const octomap::point3d centre = it.getCoordinate();
      if (centre.z() + half <= maximum.z()) continue;
      columns.for_each(centre, half, true,
                       [&](int i, int j) { above[static_cast<std::size_t>(j) * grid.nx + i] = 1; });
    }
  }
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      int k = grid.nz - 1;
      while (k >= 0 && !above[static_cast<std::size_t>(j) * grid.nx + i] &&
             !occupied[grid.index(i, j, k)])
        --k;
      for (; k >= 0; --k)
        occupied[grid.index(i, j, k)] = 1;
    }
}

std::vector<std::uint8_t> sample_octree(const octomap::OcTree& tree, const GridGeometry& grid,
                                        const std::vector<std::pair<Vector3, Vector3>>& boxes,
                                        bool unknown_is_occupied, bool fill_below_surface) {
  std::vector<std::uint8_t> occupied(grid.size(), unknown_is_occupied ? 1 : 0);
  const LeafColumns columns(grid);
  // On a turned grid an occupied leaf marks 2, which a free leaf's cells do not clear.
  const std::uint8_t mark = columns.turned() ? 2 : 1;
  for (const auto& [minimum, maximum] : boxes) {
    const octomap::point3d low(minimum.x(), minimum.y(), minimum.z());
    const octomap::point3d high(maximum.x(), maximum.y(), maximum.z());
    for (auto it = tree.begin_leafs_bbx(low, high), end = tree.end_leafs_bbx(); it != end; ++it) {
      const bool leaf_occupied = tree.isNodeOccupied(*it);
      const double half = 0.5 * it.getSize();
      const octomap::point3d centre = it.getCoordinate();
      int k0, k1;
      cells_within(centre.z(), half, grid.origin.z(), grid.resolution, grid.nz, k0, k1);
      columns.for_each(centre, half, leaf_occupied, [&](int i, int j) {
        for (int k = k0; k <= k1; ++k) {
          std::uint8_t& cell = occupied[grid.index(i, j, k)];
          cell = leaf_occupied ? mark : (cell == 2 ? 2 : 0);
        }
      });
    }
  }
  if (columns.turned()) {
    for (std::uint8_t& cell : occupied)
      cell = cell != 0 ? 1 : 0;
  }
  if (fill_below_surface) fill_below(tree, grid, boxes, columns, occupied);
  return occupied;
}

}  // namespace

SignedDistanceField SignedDistanceField::from_octree(const octomap::OcTree& tree,
                                                     const Vector3& minimum, const Vector3& maximum,
                                                     double resolution, bool unknown_is_occupied,
                                                     bool fill_below_surface) {
  GridGeometry grid;
  grid.resolution = resolution > 0.0 ? resolution : tree.getResolution();
  const Vector3 extent = maximum - minimum;
  grid.nx = std::max(1, static_cast<int>(std::ceil(extent.x() / grid.resolution)));
  grid.ny = std::max(1, static_cast<int>(std::ceil(extent.y() / grid.resolution)));
  grid.nz = std::max(1, static_cast<int>(std::ceil(extent.z() / grid.resolution)));
  grid.origin = minimum + Vector3::Constant(0.5 * grid.resolution);
  return from_occupancy(grid, sample_octree(tree, grid, {{minimum, maximum}}, unknown_is_occupied,
                                            fill_below_surface));
}

SignedDistanceField SignedDistanceField::from_octree(const octomap::OcTree& tree,
                                                     const GridGeometry& grid,
                                                     bool unknown_is_occupied,
                                                     bool fill_below_surface, bool sides_occupied) {
  // A turned grid's leaves are looked up strip by strip along its x axis, each strip's world
  // box about as long as the grid is wide: the boxes hold little beyond the grid.
  const double r = grid.resolution;
  const Vector3 low = grid.first() - Vector3::Constant(0.5 * r);
  const Vector3 high = grid.last() + Vector3::Constant(0.5 * r);
  std::vector<std::pair<Vector3, Vector3>> boxes;
  const int strip = grid.yaw == 0.0 ? grid.nx : std::max(16, grid.ny);
  for (int i = 0; i < grid.nx; i += strip) {
    const double x0 = low.x() + i * r, x1 = std::min(high.x(), x0 + strip * r);
    Vector3 box_low, box_high;
    grid.world_box(Vector3(x0, low.y(), low.z()), Vector3(x1, high.y(), high.z()), box_low,
                   box_high);
    boxes.emplace_back(box_low, box_high);
  }
  std::vector<std::uint8_t> occupied =
      sample_octree(tree, grid, boxes, unknown_is_occupied, fill_below_surface);
  if (sides_occupied) {
    for (int k = 0; k < grid.nz; ++k) {
      for (int i = 0; i < grid.nx; ++i)
        occupied[grid.index(i, 0, k)] = occupied[grid.index(i, grid.ny - 1, k)] = 1;
      for (int j = 0; j < grid.ny; ++j)
        occupied[grid.index(0, j, k)] = occupied[grid.index(grid.nx - 1, j, k)] = 1;
    }
  }
  SignedDistanceField field = from_occupancy(grid, occupied);
  field.sides_occupied_ = sides_occupied;
  return field;
}

Vector3 GridGeometry::to_grid(const Vector3& p) const {
  if (yaw == 0.0) return p;
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vector3(c * p.x() + s * p.y(), -s * p.x() + c * p.y(), p.z());
}

Vector3 GridGeometry::to_world(const Vector3& q) const {
  if (yaw == 0.0) return q;
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vector3(c * q.x() - s * q.y(), s * q.x() + c * q.y(), q.z());
}

bool GridGeometry::contains(const Vector3& p, double margin) const {
  const Vector3 q = to_grid(p);
  return (q.array() >= first().array() - margin).all() &&
         (q.array() <= last().array() + margin).all();
}

void GridGeometry::world_box(const Vector3& low, const Vector3& high, Vector3& world_low,
                             Vector3& world_high) const {
  world_low = Vector3::Constant(std::numeric_limits<double>::infinity());
  world_high = -world_low;
  for (double x : {low.x(), high.x()})
    for (double y : {low.y(), high.y()})
      for (double z : {low.z(), high.z()}) {
        const Vector3 corner = to_world(Vector3(x, y, z));
        world_low = world_low.cwiseMin(corner);
        world_high = world_high.cwiseMax(corner);
      }
}

void GridGeometry::world_bounds(Vector3& low, Vector3& high) const {
  world_box(first(), last(), low, high);
}

GridGeometry SignedDistanceField::corridor(const Vector2& a, const Vector2& b, double width,
                                           double z_min, double z_max, double resolution,
                                           const std::vector<Vector2>& through) {
  GridGeometry grid;
  grid.resolution = resolution;
  const Vector2 along = b - a;
  grid.yaw = along.norm() > 0.0 ? std::atan2(along.y(), along.x()) : 0.0;
  Vector3 low = Vector3::Constant(std::numeric_limits<double>::infinity()), high = -low;
  auto cover = [&](const Vector2& point) {
    const Vector3 q = grid.to_grid(Vector3(point.x(), point.y(), 0.0));
    low = low.cwiseMin(q);
    high = high.cwiseMax(q);
  };
  cover(a);
  cover(b);
  for (const Vector2& point : through)
    cover(point);
  const double half = 0.5 * width;
  low = Vector3(low.x() - half, low.y() - half, z_min);
  high = Vector3(high.x() + half, high.y() + half, z_max);
  // Counts capped (a hostile width would overflow an int): callers bound size() first.
  auto count = [&](double extent) {
    return static_cast<int>(std::clamp(std::ceil(extent / resolution - 1e-9), 1.0, 1073741824.0));
  };
  grid.nx = count(high.x() - low.x());
  grid.ny = count(high.y() - low.y());
  grid.nz = count(high.z() - low.z());
  grid.origin = low + Vector3::Constant(0.5 * resolution);
  return grid;
}

double SignedDistanceField::distance(const Vector3& p, Vector3* gradient, Matrix3* hessian) const {
  if (grid_.yaw == 0.0) return distance_in_grid(p, gradient, hessian);
  // p_grid = R^T p; the gradient and Hessian back to the world: R g, R H R^T.
  const double c = cos_yaw_, s = sin_yaw_;
  const double value = distance_in_grid(
      Vector3(c * p.x() + s * p.y(), -s * p.x() + c * p.y(), p.z()), gradient, hessian);
  Matrix3 R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  if (gradient) *gradient = R * *gradient;
  if (hessian) *hessian = R * *hessian * R.transpose();
  return value;
}

double SignedDistanceField::distance_in_grid(const Vector3& p, Vector3* gradient,
                                             Matrix3* hessian) const {
  const GridGeometry& g = grid_;
  const int n[3] = {g.nx, g.ny, g.nz};
  int base[3];
  Weights w[3];
  bool inside[3];
  for (int a = 0; a < 3; ++a) {
    double u = (p[a] - g.origin[a]) / g.resolution;
    inside[a] = u >= 0.0 && u <= n[a] - 1;
    u = std::clamp(u, 0.0, static_cast<double>(std::max(n[a] - 1, 0)));
    base[a] = std::min(static_cast<int>(std::floor(u)), std::max(n[a] - 2, 0));
    w[a] = weights(u - base[a]);
  }
  int ix[4], iy[4], iz[4];
  const bool interior = base[0] >= 1 && base[0] + 2 < n[0] && base[1] >= 1 && base[1] + 2 < n[1] &&
                        base[2] >= 1 && base[2] + 2 < n[2];
  for (int t = 0; t < 4; ++t) {
    if (interior) {  // no mirroring (and no integer division) away from the faces
      ix[t] = base[0] - 1 + t;
      iy[t] = base[1] - 1 + t;
      iz[t] = base[2] - 1 + t;
    } else {
      ix[t] = mirror(base[0] - 1 + t, n[0]);
      iy[t] = mirror(base[1] - 1 + t, n[1]);
      iz[t] = mirror(base[2] - 1 + t, n[2]);
    }
  }
  const float* c = coefficients_.data();
  double value = 0.0;
  double gx = 0.0, gy = 0.0, gz = 0.0;
  double hxx = 0.0, hyy = 0.0, hzz = 0.0, hxy = 0.0, hxz = 0.0, hyz = 0.0;
  for (int tz = 0; tz < 4; ++tz) {
    for (int ty = 0; ty < 4; ++ty) {
      const float* row = c + g.index(0, iy[ty], iz[tz]);
      double s = 0.0, sx = 0.0, sxx = 0.0;
      const double v0 = row[ix[0]], v1 = row[ix[1]], v2 = row[ix[2]], v3 = row[ix[3]];
      s = w[0].w[0] * v0 + w[0].w[1] * v1 + w[0].w[2] * v2 + w[0].w[3] * v3;
      if (gradient || hessian)
        sx = w[0].d[0] * v0 + w[0].d[1] * v1 + w[0].d[2] * v2 + w[0].d[3] * v3;
      if (hessian) sxx = w[0].dd[0] * v0 + w[0].dd[1] * v1 + w[0].dd[2] * v2 + w[0].dd[3] * v3;
      const double wy = w[1].w[ty], dy = w[1].d[ty], wz = w[2].w[tz], dz = w[2].d[tz];
      value += wy * wz * s;
      if (!gradient && !hessian) continue;
      gx += wy * wz * sx;
      gy += dy * wz * s;
      gz += wy * dz * s;
      if (!hessian) continue;
      hxx += wy * wz * sxx;
      hyy += w[1].dd[ty] * wz * s;
      hzz += wy * w[2].dd[tz] * s;
      hxy += dy * wz * sx;
      hxz += wy * dz * sx;
      hyz += dy * dz * s;
    }
  }
  const double scale = 1.0 / g.resolution;
  if (gradient) {
    *gradient = Vector3(inside[0] ? gx * scale : 0.0, inside[1] ? gy * scale : 0.0,
                        inside[2] ? gz * scale : 0.0);
  }
  if (hessian) {
    const double s2 = scale * scale;
    *hessian << hxx * s2, hxy * s2, hxz * s2, hxy * s2, hyy * s2, hyz * s2, hxz * s2, hyz * s2,
        hzz * s2;
    for (int a = 0; a < 3; ++a) {
      if (!inside[a]) {
        hessian->row(a).setZero();
        hessian->col(a).setZero();
      }
    }
  }
  return value;
}

}  // namespace dmoc::planner
