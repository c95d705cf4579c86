// Terrain inputs for OctoMaps: ESRI ASCII grids (.asc), the paper's artificial canyon, and
// the conversion of a height grid into an OcTree (ground occupied, space above free).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace dmoc::terrain {

/// Heights on a regular grid. Cell (i, j) is column i (east) and row j counted from the
/// south; its centre is (x_center0 + i cellsize, y_center0 + j cellsize).
struct HeightGrid {
  int columns = 0, rows = 0;
  double x_center0 = 0.0, y_center0 = 0.0, cellsize = 1.0;
  std::vector<double> z;  ///< rows * columns, row-major from the south
  double at(int i, int j) const { return z[static_cast<std::size_t>(j) * columns + i]; }
  double& at(int i, int j) { return z[static_cast<std::size_t>(j) * columns + i]; }
  /// Bilinear height at (x, y), clamped to the grid.
  double height(double x, double y) const;
};

struct ParseResult {
  bool ok = false;
  std::string error;     ///< "SOURCE:LINE: reason"
  int nodata_cells = 0;  ///< NODATA cells that were filled
};

/// Parses an ESRI ASCII grid. Header keys (any case, any order): ncols, nrows,
/// xllcorner or xllcenter, yllcorner or yllcenter, cellsize, optional NODATA_value. Then
/// nrows lines of ncols numbers, north first.
/// NODATA policy: each NODATA cell is filled with the mean of its valid 4-neighbours,
/// sweeping until no hole is left (holes close from their rims); a grid with no valid
/// cell is an error.
ParseResult parse_esri_ascii(const std::string& text, const std::string& source, HeightGrid& grid);
ParseResult load_esri_ascii(const std::string& path, HeightGrid& grid);
/// Writes grid as an ESRI ASCII grid (xllcenter/yllcenter, heights to the millimetre, north
/// first), as parse_esri_ascii reads it; false when the file cannot be written.
bool write_esri_ascii(const HeightGrid& grid, const std::string& path);

/// The paper's "artificial canyon": a corridor along x that bends in y, cut into a
/// plateau, with rough walls.
struct CanyonParameters {
  double length = 120.0;         ///< along x (m)
  double width = 14.0;           ///< floor width (m)
  double depth = 25.0;           ///< rim height above the floor (m)
  int bends = 2;                 ///< half-waves of the centreline
  double bend_amplitude = 12.0;  ///< lateral excursion of the centreline (m)
  double wall_slope = 0.35;      ///< horizontal run of the walls per metre of height
  double roughness = 1.0;        ///< amplitude of wall noise (m)
  unsigned seed = 1;
  double margin = 20.0;  ///< plateau beyond the ends and sides (m)
  double cellsize = 0.5;
};
HeightGrid make_canyon(const CanyonParameters& parameters);
/// Centreline of the canyon floor at x.
double canyon_centre_y(const CanyonParameters& parameters, double x);

/// Rough country for long flights: rolling valleys along x, ridges across it at random
/// positions and heights, and value noise; the ground's lowest point is at z = 0.
struct RidgesParameters {
  double length = 1300.0;         ///< along x (m)
  double width = 200.0;           ///< across, centred on y = 0 (m)
  int ridges = 3;                 ///< across the x axis, at seeded positions
  double ridge_height = 20.0;     ///< mean crest height above the valleys (m)
  double ridge_width = 35.0;      ///< crest half-width, Gaussian (m)
  double valley_amplitude = 8.0;  ///< of the rolling terrain (m)
  double wavelength = 260.0;      ///< of the rolling terrain (m)
  double roughness = 1.0;         ///< noise amplitude (m)
  unsigned seed = 1;
  double cellsize = 2.0;
};
HeightGrid make_ridges(const RidgesParameters& parameters);

/// A wall across flat ground with one gap: the straight line from one side to the other
/// meets the wall, and the way through is off to the side (global guide scenarios).
struct WallParameters {
  double length = 100.0;   ///< ground along x, from 0 (m)
  double width = 80.0;     ///< across, centred on y = 0 (m)
  double wall_x = 50.0;    ///< the wall's centre line (m)
  double height = 30.0;    ///< (m)
  double thickness = 4.0;  ///< at the top (m)
  double slope_run = 2.0;  ///< horizontal run of its faces and of the gap's sides (m)
  double gap_y = 25.0;     ///< the gap's centre (m)
  double gap_width = 8.0;  ///< at the bottom (m)
  double cellsize = 0.5;
};
HeightGrid make_wall(const WallParameters& parameters);

struct OctreeOptions {
  double resolution = 0.5;
  double z_min = -5.0;  ///< ground fills down to here
  double z_max = 40.0;  ///< free space up to here
  bool crop = false;    ///< keep only x in [x_min, x_max], y in [y_min, y_max]
  /// Peak memory: a map of more than 4 strips of this many voxels is pruned (losslessly)
  /// each time the sweep has added a strip's worth, so the unpruned part stays a strip
  /// (~48 bytes a voxel) instead of the whole map; 0 prunes only at the end. A 1300 x 200 m
  /// DEM at 1 m, full volume: 124 MB against 763 MB, the same map, 1.6x the time.
  double prune_strip_voxels = 2e6;
  /// 0: the whole volume, ground occupied and the space above it free, z_min to z_max.
  /// > 0: the surface shell only: each column occupied from its ground down to its lowest
  /// 4-neighbour's ground less shell_depth (m; watertight on slopes), nothing stored above
  /// (unknown: free to the exact check). The ground deeper down is implied, not stored:
  /// build the distance field with its columns filled below the surface
  /// (SignedDistanceField::from_octree, fill_below_surface). A hull entirely deeper than
  /// the shell is not seen by the exact check; the distance field still keeps plans out.
  double shell_depth = 0.0;
  double x_min = 0.0, y_min = 0.0, x_max = 0.0, y_max = 0.0;
};

/// Ground below the surface occupied, space above it free, over the vertical extent; or
/// the surface shell only (OctreeOptions::shell_depth).
std::unique_ptr<octomap::OcTree> build_octree(const HeightGrid& grid, const OctreeOptions& options);

/// How a height grid fits the vertical extent of a build: cells whose ground lies above
/// z_max (cut flat there) or below z_min (no ground built).
struct ZRangeFit {
  int cells = 0, cells_above = 0, cells_below = 0;
  double lowest = 0.0, highest = 0.0;  ///< the grid's heights (m)
  bool clipped() const { return cells_above + cells_below > 0; }
};
ZRangeFit fit_z_range(const HeightGrid& grid, const OctreeOptions& options);
/// "the terrain spans z in [lowest, highest] m; the z range [z_min, z_max] cuts n cells
/// flat at z_max and leaves m without ground below z_min", or "" when it fits.
std::string z_range_warning(const ZRangeFit& fit, const OctreeOptions& options);

/// Loads a .bt (binary) or .ot (full) OctoMap as it is; nullptr and error on failure.
std::unique_ptr<octomap::OcTree> load_octree(const std::string& path, std::string& error);
/// An OcTree file, binary (.bt) or full (.ot), read without OctoMap's own readers (which
/// print on stderr in Debian's build); nullptr and a reason in error when it is not one.
std::unique_ptr<octomap::OcTree> read_octree_file(const std::string& path, bool binary,
                                                  std::string& error);
/// Writes tree as a binary OctoMap (.bt) file as OcTree::writeBinary does (maximum
/// likelihood, pruned first), without OctoMap's lines on stderr; false when it cannot.
bool write_binary_octree(octomap::OcTree& tree, const std::string& path);
/// The node data after an OcTree file's header checked as OctoMap would read it: nullptr
/// when whole, else what is wrong ("truncated", "deeper than an OcTree can be").
const char* check_octree_data(const std::string& bytes, bool binary);

}  // namespace dmoc::terrain
