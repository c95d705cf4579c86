// The `terrain:` block of a scenario (scenario_terrain.hpp): a procedural terrain, a DEM or
// a map file; the map cache; the distance field in the map's box, a field_box or a
// field_corridor.
#include "scenario_terrain.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <octomap/OcTree.h>

#include "dmoc/config/yaml_reader.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/terrain/terrain.hpp"

namespace dmoc::config::detail {
namespace {

using namespace dmoc::config::yaml;
using planner::ProblemDefinition;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// FNV-1a, 64 bits: a stable key for the map cache.
std::uint64_t fnv1a(const std::string& bytes, std::uint64_t hash = 1469598103934665603ull) {
  for (const unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

// The cache file of a built terrain: its key covers the terrain block as parsed and the
// DEM's bytes, and a format version.
std::string cache_path(const std::string& directory, const YAML::Node& node,
                       const std::string& dem_bytes) {
  std::uint64_t key = fnv1a("dmoc map cache v2\n");
  key = fnv1a(YAML::Dump(node), key);
  key = fnv1a(dem_bytes, key);
  char name[40];
  std::snprintf(name, sizeof name, "terrain-%016llx.ot", static_cast<unsigned long long>(key));
  return (std::filesystem::path(directory) / name).string();
}

// Reads a cached map; nullptr when absent or unreadable (it is then rebuilt).
std::unique_ptr<octomap::OcTree> read_cached(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return nullptr;
  std::string reason;  // unreadable: rebuilt
  return terrain::read_octree_file(path, false, reason);
}

// Written to a temporary name and renamed: a reader never sees half a file. Best effort.
void write_cached(const std::string& path, const octomap::OcTree& tree) {
  std::error_code error;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), error);
  const std::string temporary = path + ".tmp" + std::to_string(::getpid());
  if (tree.write(temporary)) std::filesystem::rename(temporary, path, error);
  std::filesystem::remove(temporary, error);
}

// A distance field's cells are bounded before it is built (~18 bytes a cell while building).
constexpr double kMaxFieldCells = 2.5e8;
std::string field_too_large(double cells, double resolution) {
  char text[200];
  std::snprintf(text, sizeof text,
                "the distance field would have %.3g cells at resolution %g m (at most 2.5e8, "
                "~4.5 GB to build): use a coarser resolution or a smaller box",
                cells, resolution);
  return text;
}

// The map's voxels, vertical range and shell: the keys every source shares.
terrain::OctreeOptions read_map_options(const YAML::Node& node, const std::string& key) {
  check_keys(node, key,
             {"canyon", "ridges", "wall", "asc", "map", "resolution", "shell_depth", "z_range",
              "field_box", "field_corridor", "safety_distance", "midpoints"});
  const int sources = (node["canyon"] ? 1 : 0) + (node["ridges"] ? 1 : 0) + (node["wall"] ? 1 : 0) +
                      (node["asc"] ? 1 : 0) + (node["map"] ? 1 : 0);
  if (sources != 1) fail(node, key, "give exactly one of canyon, ridges, wall, asc, map");
  terrain::OctreeOptions options;
  options.resolution = number_or(node, key, "resolution", options.resolution);
  if (const YAML::Node z = node["z_range"]) {
    const Vector2 range = vector<2>(z, key + ".z_range");
    options.z_min = range[0];
    options.z_max = range[1];
  }
  if (!(options.resolution > 0.0) || !(options.z_min < options.z_max)) {
    fail(node, key, "need resolution > 0 and z_range [min, max] with min < max");
  }
  // Maps built from height grids store the surface shell only (OctreeOptions::shell_depth, 2 m
  // unless given); a `map:` is a volume unless shell_depth says it is a shell.
  options.shell_depth = number_or(node, key, "shell_depth", node["map"] ? 0.0 : 2.0);
  if (!(options.shell_depth >= 0.0))
    fail(node, key + ".shell_depth", "must be >= 0 (0: the volume)");
  return options;
}

// A procedural height grid is bounded before it is made (a hostile length would allocate
// without end).
void check_cells(const YAML::Node& source, const std::string& k, double length, double width,
                 double resolution) {
  const double cells = (length / resolution + 1) * (width / resolution + 1);
  if (!(cells <= 5e7)) {
    fail(source, k,
         "the height grid would have " + std::to_string(static_cast<long long>(cells)) +
             " cells at resolution " + std::to_string(resolution) +
             " m (at most 5e7): use a coarser resolution");
  }
}

terrain::HeightGrid read_canyon(const YAML::Node& c, const std::string& k, double resolution) {
  check_keys(c, k,
             {"length", "width", "depth", "bends", "amplitude", "wall_slope", "roughness", "seed",
              "margin"});
  terrain::CanyonParameters canyon;
  canyon.length = number_or(c, k, "length", canyon.length);
  canyon.width = number_or(c, k, "width", canyon.width);
  canyon.depth = number_or(c, k, "depth", canyon.depth);
  canyon.bends = static_cast<int>(number_or(c, k, "bends", canyon.bends));
  canyon.bend_amplitude = number_or(c, k, "amplitude", canyon.bend_amplitude);
  canyon.wall_slope = number_or(c, k, "wall_slope", canyon.wall_slope);
  canyon.roughness = number_or(c, k, "roughness", canyon.roughness);
  canyon.seed = static_cast<unsigned>(number_or(c, k, "seed", canyon.seed));
  canyon.margin = number_or(c, k, "margin", canyon.margin);
  canyon.cellsize = resolution;
  if (!(canyon.length > 0 && canyon.width > 0 && canyon.depth > 0 && canyon.bends >= 0)) {
    fail(c, k, "need length, width, depth > 0 and bends >= 0");
  }
  check_cells(c, k, canyon.length + 2.0 * canyon.margin,
              canyon.width + 2.0 * (std::abs(canyon.bend_amplitude) + canyon.margin +
                                    canyon.wall_slope * canyon.depth),
              resolution);
  return terrain::make_canyon(canyon);
}

terrain::HeightGrid read_wall(const YAML::Node& w, const std::string& k, double resolution) {
  check_keys(
      w, k,
      {"length", "width", "wall_x", "height", "thickness", "slope_run", "gap_y", "gap_width"});
  terrain::WallParameters wall;
  wall.length = number_or(w, k, "length", wall.length);
  wall.width = number_or(w, k, "width", wall.width);
  wall.wall_x = number_or(w, k, "wall_x", wall.wall_x);
  wall.height = number_or(w, k, "height", wall.height);
  wall.thickness = number_or(w, k, "thickness", wall.thickness);
  wall.slope_run = number_or(w, k, "slope_run", wall.slope_run);
  wall.gap_y = number_or(w, k, "gap_y", wall.gap_y);
  wall.gap_width = number_or(w, k, "gap_width", wall.gap_width);
  wall.cellsize = resolution;
  if (!(wall.length > 0 && wall.width > 0 && wall.height > 0 && wall.thickness >= 0 &&
        wall.slope_run > 0 && wall.gap_width >= 0)) {
    fail(w, k, "need length, width, height, slope_run > 0 and thickness, gap_width >= 0");
  }
  check_cells(w, k, wall.length, wall.width, resolution);
  return terrain::make_wall(wall);
}

terrain::HeightGrid read_ridges(const YAML::Node& r, const std::string& k, double resolution) {
  check_keys(r, k,
             {"length", "width", "ridges", "ridge_height", "ridge_width", "valley_amplitude",
              "wavelength", "roughness", "seed"});
  terrain::RidgesParameters ridges;
  ridges.length = number_or(r, k, "length", ridges.length);
  ridges.width = number_or(r, k, "width", ridges.width);
  ridges.ridges = static_cast<int>(number_or(r, k, "ridges", ridges.ridges));
  ridges.ridge_height = number_or(r, k, "ridge_height", ridges.ridge_height);
  ridges.ridge_width = number_or(r, k, "ridge_width", ridges.ridge_width);
  ridges.valley_amplitude = number_or(r, k, "valley_amplitude", ridges.valley_amplitude);
  ridges.wavelength = number_or(r, k, "wavelength", ridges.wavelength);
  ridges.roughness = number_or(r, k, "roughness", ridges.roughness);
  ridges.seed = static_cast<unsigned>(number_or(r, k, "seed", ridges.seed));
  ridges.cellsize = resolution;
  if (!(ridges.length > 0 && ridges.width > 0 && ridges.ridges >= 0 && ridges.ridge_width > 0 &&
        ridges.wavelength > 0 && ridges.length <= 1e5 && ridges.width <= 1e5)) {
    fail(r, k, "need 0 < length, width <= 1e5, ridges >= 0, ridge_width, wavelength > 0");
  }
  check_cells(r, k, ridges.length, ridges.width, resolution);
  return terrain::make_ridges(ridges);
}

std::string resolve(const std::string& directory, const std::string& path) {
  std::filesystem::path p = path;
  return (p.is_relative() ? std::filesystem::path(directory) / p : p).string();
}

// The map: read from the cache, built from its source (and cached), or read from a file.
// A map file's resolution becomes the field's unless the block gives one.
std::unique_ptr<octomap::OcTree> read_map(const YAML::Node& node, const std::string& key,
                                          const std::string& directory,
                                          const LoadOptions& load_options,
                                          terrain::OctreeOptions& options, Scenario& out) {
  auto build = [&](const terrain::HeightGrid& grid) {  // with a warning where z cuts it
    const std::string clipped =
        terrain::z_range_warning(terrain::fit_z_range(grid, options), options);
    if (!clipped.empty()) out.warnings.push_back(key + ": " + clipped);
    return terrain::build_octree(grid, options);
  };
  std::unique_ptr<octomap::OcTree> tree;
  std::string cached;  // the cache file, for a built terrain with a cache directory
  if (!load_options.map_cache.empty() && !node["map"]) {
    std::string dem;
    if (const YAML::Node asc = node["asc"]) {
      if (!yaml::read_text_file(resolve(directory, asc.as<std::string>()), dem))
        fail(asc, key + ".asc", "cannot open " + resolve(directory, asc.as<std::string>()));
    }
    cached = cache_path(load_options.map_cache, node, dem);
    tree = read_cached(cached);
    out.map_from_cache = tree != nullptr;
  }
  if (tree) return tree;
  if (const YAML::Node c = node["canyon"]) {
    tree = build(read_canyon(c, key + ".canyon", options.resolution));
  } else if (const YAML::Node w = node["wall"]) {
    tree = build(read_wall(w, key + ".wall", options.resolution));
  } else if (const YAML::Node r = node["ridges"]) {
    tree = build(read_ridges(r, key + ".ridges", options.resolution));
  } else if (const YAML::Node asc = node["asc"]) {
    terrain::HeightGrid grid;
    const terrain::ParseResult parsed =
        terrain::load_esri_ascii(resolve(directory, asc.as<std::string>()), grid);
    if (!parsed.ok) fail(asc, key + ".asc", parsed.error);
    tree = build(grid);
  } else {
    std::string error;
    tree = terrain::load_octree(resolve(directory, node["map"].as<std::string>()), error);
    if (!tree) fail(node["map"], key + ".map", error);
    if (!node["resolution"]) options.resolution = tree->getResolution();
  }
  if (!cached.empty()) write_cached(cached, *tree);
  return tree;
}

// The field's box: the map's (over the z range; a shell's from z_min to z_max, the flight
// space being above its ground), or field_box.
void field_box(const YAML::Node& node, const std::string& key, const octomap::OcTree& tree,
               const terrain::OctreeOptions& options, Vector3& low, Vector3& high) {
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  low = Vector3(x0, y0, std::max(z0, options.z_min));
  high = Vector3(x1, y1, std::min(z1, options.z_max));
  if (options.shell_depth > 0.0) {
    low.z() = options.z_min;
    high.z() = options.z_max;
  }
  if (const YAML::Node box = node["field_box"]) {
    if (!box.IsSequence() || box.size() != 6)
      fail(box, key + ".field_box", "expected [xmin, ymin, zmin, xmax, ymax, zmax]");
    for (int a = 0; a < 3; ++a) {
      low[a] = number(box[a], key + ".field_box");
      high[a] = number(box[a + 3], key + ".field_box");
    }
    if (!(low.array() < high.array()).all()) fail(box, key + ".field_box", "need min < max");
  }
}

// The corridor's grid: turned along a segment (start to goal unless given), over the box's
// z, around the scenario's waypoints and, with route_resolution, the guide's route. The guide
// plans first in a coarse field of the line's corridor; only when it finds no route there
// does it plan in a coarse field of the box, and the corridor is widened to hold that route
// (one that bends round a mountain).
planner::GridGeometry corridor_grid(const YAML::Node& node, const std::string& key,
                                    const octomap::OcTree& tree, const Vector3& low,
                                    const Vector3& high, double r, bool shell, Scenario& out) {
  const YAML::Node corridor = node["field_corridor"];
  const std::string k = key + ".field_corridor";
  if (node["field_box"]) fail(corridor, k, "give field_box or field_corridor, not both");
  if (!corridor.IsMap()) fail(corridor, k, "expected {width: W} with optional from: and to:");
  check_keys(corridor, k, {"from", "to", "width", "route_resolution"});
  const ProblemDefinition& P = out.problem;
  const Vector2 from = corridor["from"] ? vector<2>(corridor["from"], k + ".from")
                                        : Vector2(P.boundary.p_initial.head<2>());
  const Vector2 to =
      corridor["to"] ? vector<2>(corridor["to"], k + ".to") : Vector2(P.boundary.p_final.head<2>());
  const double width = number(required(corridor, k, "width"), k + ".width");
  if (!(width > 0.0) || !from.allFinite() || !to.allFinite())
    fail(corridor, k, "need width > 0 and finite from and to");
  std::vector<Vector2> through;
  for (int i = 0; i < P.guess.waypoint_count; ++i)  // a given route
    through.push_back(P.guess.waypoints[i].head<2>());
  const double coarse = number_or(corridor, k, "route_resolution", 0.0);
  if (!(coarse >= 0.0)) fail(corridor, k + ".route_resolution", "must be >= 0 (0: the line)");
  if (coarse > 0.0) {
    const auto route_start = Clock::now();
    ProblemDefinition routed = P;
    routed.terrain.safety_distance = number_or(node, key, "safety_distance", 0.5);
    auto guide_in = [&](const planner::SignedDistanceField& field) {
      routed.guess = P.guess;
      routed.terrain.field = &field;
      return planner::plan_guide(routed, out.guide);
    };
    const planner::GridGeometry line =
        planner::SignedDistanceField::corridor(from, to, width, low.z(), high.z(), coarse);
    const Vector3 cells = ((high - low) / coarse).array().ceil();
    if (!(static_cast<double>(line.nx) * line.ny * line.nz <= kMaxFieldCells &&
          cells.prod() <= kMaxFieldCells))
      fail(corridor, k + ".route_resolution", field_too_large(cells.prod(), coarse));
    out.corridor_route =
        guide_in(planner::SignedDistanceField::from_octree(tree, line, false, shell, true));
    out.corridor_widened = !out.corridor_route.ok();
    if (out.corridor_widened) {
      out.corridor_route = guide_in(
          planner::SignedDistanceField::from_octree(tree, low, high, coarse, false, shell));
      for (int i = 0; i < routed.guess.waypoint_count; ++i)
        through.push_back(routed.guess.waypoints[i].head<2>());
    }
    out.corridor_route_seconds = seconds_since(route_start);
  }
  const planner::GridGeometry grid =
      planner::SignedDistanceField::corridor(from, to, width, low.z(), high.z(), r, through);
  const double size = static_cast<double>(grid.nx) * grid.ny * grid.nz;
  if (!(size <= kMaxFieldCells)) fail(corridor, k, field_too_large(size, r));
  return grid;
}

}  // namespace

void read_terrain(const YAML::Node& node, const std::string& directory,
                  const LoadOptions& load_options, Scenario& out) {
  const std::string key = "scenario.terrain";
  terrain::OctreeOptions options = read_map_options(node, key);
  const bool shell = options.shell_depth > 0.0;
  out.map_is_shell = shell;
  const auto start = Clock::now();
  std::unique_ptr<octomap::OcTree> tree =
      read_map(node, key, directory, load_options, options, out);
  out.map_build_seconds = seconds_since(start);
  Vector3 low, high;
  field_box(node, key, *tree, options, low, high);
  // The field: in the box, or in a corridor turned along the flight, its sides occupied (the
  // map beyond them is not the field's).
  const double r = options.resolution;
  const bool corridor = static_cast<bool>(node["field_corridor"]);
  planner::GridGeometry grid;
  if (corridor) {
    grid = corridor_grid(node, key, *tree, low, high, r, shell, out);
  } else {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a)
      cells *= std::max(1.0, std::ceil((high[a] - low[a]) / r));
    if (!(cells <= kMaxFieldCells))
      fail(node, key, field_too_large(cells, r) + " (or a field_corridor along the flight)");
  }
  const auto field_start = Clock::now();
  out.field = std::make_shared<planner::SignedDistanceField>(
      corridor ? planner::SignedDistanceField::from_octree(*tree, grid, false, shell, true)
               : planner::SignedDistanceField::from_octree(*tree, low, high, r, false, shell));
  out.field_build_seconds = seconds_since(field_start);
  out.map = std::move(tree);
  ProblemDefinition& P = out.problem;
  P.terrain.field = out.field.get();
  P.terrain.safety_distance = number_or(node, key, "safety_distance", P.terrain.safety_distance);
  if (!(P.terrain.safety_distance >= 0.0)) fail(node, key + ".safety_distance", "must be >= 0");
  if (const YAML::Node midpoints = node["midpoints"]) P.terrain.at_midpoints = midpoints.as<bool>();
  if (P.vehicle.body.sphere_count == 0)
    fail(node, key, "the vehicle has no body spheres for clearance");
}

}  // namespace dmoc::config::detail
