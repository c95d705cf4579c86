#include "dmoc/config/scenario_config.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include <octomap/OcTree.h>

#include <chrono>

#include "dmoc/config/yaml_reader.hpp"
#include "dmoc/terrain/terrain.hpp"

namespace dmoc::config {

using namespace dmoc::config::yaml;
using planner::ProblemDefinition;
using planner::TerminalRotation;

Matrix3 rotation_from_rpy(const Vector3& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vector3::UnitZ()) *
          Eigen::AngleAxisd(rpy[1], Vector3::UnitY()) * Eigen::AngleAxisd(rpy[0], Vector3::UnitX()))
      .toRotationMatrix();
}

std::string check_problem(const ProblemDefinition& P) {
  std::ostringstream out;
  if (P.N < 2 || P.N > kMaxScenarioN) {
    out << "N = " << P.N << " is outside [2, " << kMaxScenarioN << "]";
    return out.str();
  }
  if (!(P.h_min > 0.0) || !(P.h_min <= P.h_max) || !std::isfinite(P.h_max)) {
    return "h bounds must satisfy 0 < h_min <= h_max < inf";
  }
  if (P.transcription == planner::Transcription::hermite_simpson && P.N % 2 != 0) {
    out << "N = " << P.N << " is odd; hermite_simpson needs N even (segments of two knots)";
    return out.str();
  }
  if (!planner::is_valid(P)) return "a value is not finite (NaN or inf) or out of range";
  const planner::BoundaryConditions& b = P.boundary;
  for (const auto& [name, p] :
       {std::pair<const char*, Vector3>{"start", b.p_initial}, {"goal", b.p_final}}) {
    if (!p.allFinite()) return std::string(name) + " position is not finite";
    for (int j = 0; j < P.sphere_count; ++j) {
      const double distance = (p - P.spheres[j].center).norm();
      if (distance < P.spheres[j].radius) {
        out << name << " position is inside obstacle sphere " << j << " (distance " << distance
            << " < minimum " << P.spheres[j].radius << "): the problem is infeasible";
        return out.str();
      }
    }
    if (P.floor.enabled && p.z() < P.floor.height(p.x(), p.y())) {
      return std::string(name) + " position is below the floor: the problem is infeasible";
    }
    if (P.terrain.enabled() && P.terrain.field->distance(p) < 0.0) {
      return std::string(name) + " position is inside the terrain: the problem is infeasible";
    }
    if (p.z() > P.ceiling) return std::string(name) + " position is above the ceiling";
    const auto& c = P.corridor;
    if (c.enabled && (p.x() < c.x_min || p.x() > c.x_max || p.y() < c.y_min || p.y() > c.y_max)) {
      return std::string(name) + " position is outside the corridor";
    }
  }
  return {};
}

namespace {

void read_end(const YAML::Node& node, const std::string& key, bool goal, ProblemDefinition& P) {
  check_keys(node, key,
             goal ? std::set<std::string>{"p", "orientation", "rpy", "yaw", "Omega", "velocity"}
                  : std::set<std::string>{"p", "rpy", "Omega", "velocity"});
  const Vector3 p = vector<3>(required(node, key, "p"), key + ".p");
  const Vector3 rpy = node["rpy"] ? vector<3>(node["rpy"], key + ".rpy") : Vector3::Zero();
  const Vector3 Omega = node["Omega"] ? vector<3>(node["Omega"], key + ".Omega") : Vector3::Zero();
  const Vector3 velocity =
      node["velocity"] ? vector<3>(node["velocity"], key + ".velocity") : Vector3::Zero();
  planner::BoundaryConditions& b = P.boundary;
  if (!goal) {
    b.p_initial = p;
    b.R_initial = rotation_from_rpy(rpy);
    b.Omega_initial = Omega;
    b.velocity_initial = velocity;
    return;
  }
  b.p_final = p;
  b.R_final = rotation_from_rpy(rpy);
  b.Omega_final = Omega;
  b.velocity_final = velocity;
  const std::string orientation =
      node["orientation"] ? node["orientation"].as<std::string>() : "full";
  if (orientation == "full") {
    b.terminal_rotation = TerminalRotation::full;
  } else if (orientation == "yaw") {
    b.terminal_rotation = TerminalRotation::yaw_only;
    b.yaw_final = node["yaw"] ? number(node["yaw"], key + ".yaw") : rpy[2];
  } else if (orientation == "free") {
    b.terminal_rotation = TerminalRotation::free;
  } else {
    fail(node["orientation"], key + ".orientation",
         "expected full, yaw or free, got '" + orientation + "'");
  }
}

void read_obstacles(const YAML::Node& node, ProblemDefinition& P) {
  const std::string key = "scenario.obstacles";
  check_keys(node, key, {"spheres", "route_spheres", "floor"});
  P.sphere_count = 0;
  auto add = [&](const YAML::Node& at, const Vector3& center, double min_distance) {
    if (P.sphere_count == planner::kMaxSphereObstacles) {
      fail(at, key, "at most " + std::to_string(planner::kMaxSphereObstacles) + " spheres");
    }
    P.spheres[P.sphere_count++] = {center, min_distance};
  };
  if (const YAML::Node spheres = node["spheres"]) {
    if (!spheres.IsSequence()) fail(spheres, key + ".spheres", "expected a list");
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      const std::string k = key + ".spheres[" + std::to_string(i) + "]";
      check_keys(spheres[i], k, {"center", "radius", "min_distance"});
      const Vector3 center = vector<3>(required(spheres[i], k, "center"), k + ".center");
      const double radius = number(required(spheres[i], k, "radius"), k + ".radius");
      const double min_distance = number_or(spheres[i], k, "min_distance", radius);
      if (!(radius > 0.0) || !(min_distance >= radius)) {
        fail(spheres[i], k, "need radius > 0 and min_distance >= radius");
      }
      add(spheres[i], center, min_distance);
    }
  }
  if (const YAML::Node route = node["route_spheres"]) {
    const std::string k = key + ".route_spheres";
    check_keys(route, k, {"radius", "min_distance", "placements"});
    const double radius = number(required(route, k, "radius"), k + ".radius");
    const double min_distance = number_or(route, k, "min_distance", radius);
    if (!(radius > 0.0) || !(min_distance >= radius)) {
      fail(route, k, "need radius > 0 and min_distance >= radius");
    }
    const Vector3 d = P.boundary.p_final - P.boundary.p_initial;
    const double horizontal = std::hypot(d.x(), d.y());
    if (!(horizontal > 0.0)) fail(route, k, "start and goal are vertically aligned: no normal");
    const Vector3 n(-d.y() / horizontal, d.x() / horizontal, 0.0);
    const YAML::Node placements = required(route, k, "placements");
    if (!placements.IsSequence()) fail(placements, k + ".placements", "expected a list of [s, o]");
    for (std::size_t i = 0; i < placements.size(); ++i) {
      const Vector2 so = vector<2>(placements[i], k + ".placements[" + std::to_string(i) + "]");
      add(placements[i], P.boundary.p_initial + so[0] * d + so[1] * n, min_distance);
    }
  }
  if (const YAML::Node floor = node["floor"]) {
    const std::string k = key + ".floor";
    check_keys(floor, k, {"amplitude", "frequency_x", "frequency_y", "offset"});
    P.floor.enabled = true;
    P.floor.amplitude = number_or(floor, k, "amplitude", 0.0);
    P.floor.frequency_x = number_or(floor, k, "frequency_x", 0.0);
    P.floor.frequency_y = number_or(floor, k, "frequency_y", 0.0);
    P.floor.offset = number_or(floor, k, "offset", 0.0);
  }
}

void read_guess(const YAML::Node& node, ProblemDefinition& P) {
  const std::string key = "scenario.initial_guess";
  check_keys(node, key, {"duration", "waypoints"});
  P.guess.duration = number_or(node, key, "duration", P.guess.duration);
  if (!(P.guess.duration > 0.0)) fail(node, key + ".duration", "must be positive");
  P.guess.waypoint_count = 0;
  if (const YAML::Node points = node["waypoints"]) {
    if (!points.IsSequence()) fail(points, key + ".waypoints", "expected a list of [x, y, z]");
    if (points.size() > static_cast<std::size_t>(planner::kMaxGuessWaypoints)) {
      fail(points, key + ".waypoints", "at most " + std::to_string(planner::kMaxGuessWaypoints));
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      P.guess.waypoints[i] = vector<3>(points[i], key + ".waypoints[" + std::to_string(i) + "]");
    }
    P.guess.waypoint_count = static_cast<int>(points.size());
  }
}

void read_guide(const YAML::Node& node, Scenario& scenario) {
  const std::string key = "scenario.guide";
  check_keys(node, key,
             {"enabled", "margin", "max_samples", "time_limit", "seed", "cruise_speed",
              "acceleration", "lift_max", "range"});
  planner::GuideOptions& g = scenario.guide;
  if (const YAML::Node enabled = node["enabled"]) {
    if (!enabled.IsScalar() || (enabled.Scalar() != "true" && enabled.Scalar() != "false"))
      fail(enabled, key + ".enabled", "expected true or false");
    scenario.use_guide = enabled.Scalar() == "true";
  }
  g.margin = number_or(node, key, "margin", g.margin);
  g.max_samples = static_cast<int>(number_or(node, key, "max_samples", g.max_samples));
  g.time_limit = number_or(node, key, "time_limit", g.time_limit);
  g.seed = static_cast<std::uint32_t>(number_or(node, key, "seed", g.seed));
  g.cruise_speed = number_or(node, key, "cruise_speed", g.cruise_speed);
  g.acceleration = number_or(node, key, "acceleration", g.acceleration);
  g.lift_max = number_or(node, key, "lift_max", g.lift_max);
  g.range = number_or(node, key, "range", g.range);
  if (!(g.margin >= 0.0)) fail(node, key + ".margin", "must be >= 0");
  if (!(g.max_samples > 0)) fail(node, key + ".max_samples", "must be positive");
  if (!(g.time_limit > 0.0)) fail(node, key + ".time_limit", "must be positive");
  if (!(g.cruise_speed >= 0.0 && g.acceleration >= 0.0 && g.lift_max >= 0.0 && g.range >= 0.0))
    fail(node, key, "cruise_speed, acceleration, lift_max and range must be >= 0");
}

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

void read_terrain(const YAML::Node& node, const std::string& directory,
                  const LoadOptions& load_options, Scenario& out) {
  const std::string key = "scenario.terrain";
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
  const bool shell = options.shell_depth > 0.0;
  out.map_is_shell = shell;
  // A procedural height grid is bounded before it is made (a hostile length would allocate
  // without end).
  auto check_cells = [&](const YAML::Node& source, const std::string& k, double length,
                         double width) {
    const double cells = (length / options.resolution + 1) * (width / options.resolution + 1);
    if (!(cells <= 5e7)) {
      fail(source, k,
           "the height grid would have " + std::to_string(static_cast<long long>(cells)) +
               " cells at resolution " + std::to_string(options.resolution) +
               " m (at most 5e7): use a coarser resolution");
    }
  };
  auto resolve = [&](const std::string& path) {
    std::filesystem::path p = path;
    return (p.is_relative() ? std::filesystem::path(directory) / p : p).string();
  };
  // A height grid's map, with a warning where the z range cuts it.
  auto build = [&](const terrain::HeightGrid& grid) {
    const std::string clipped =
        terrain::z_range_warning(terrain::fit_z_range(grid, options), options);
    if (!clipped.empty()) out.warnings.push_back(key + ": " + clipped);
    return terrain::build_octree(grid, options);
  };
  const auto start = Clock::now();
  std::unique_ptr<octomap::OcTree> tree;
  std::string cached;  // the cache file, for a built terrain with a cache directory
  if (!load_options.map_cache.empty() && !node["map"]) {
    std::string dem;
    if (const YAML::Node asc = node["asc"]) {
      if (!yaml::read_text_file(resolve(asc.as<std::string>()), dem))
        fail(asc, key + ".asc", "cannot open " + resolve(asc.as<std::string>()));
    }
    cached = cache_path(load_options.map_cache, node, dem);
    tree = read_cached(cached);
    out.map_from_cache = tree != nullptr;
  }
  if (tree) {
    // Read from the cache.
  } else if (const YAML::Node c = node["canyon"]) {
    const std::string k = key + ".canyon";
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
    canyon.cellsize = options.resolution;
    if (!(canyon.length > 0 && canyon.width > 0 && canyon.depth > 0 && canyon.bends >= 0)) {
      fail(c, k, "need length, width, depth > 0 and bends >= 0");
    }
    check_cells(c, k, canyon.length + 2.0 * canyon.margin,
                canyon.width + 2.0 * (std::abs(canyon.bend_amplitude) + canyon.margin +
                                      canyon.wall_slope * canyon.depth));
    const terrain::HeightGrid grid = terrain::make_canyon(canyon);
    tree = build(grid);
  } else if (const YAML::Node w = node["wall"]) {
    const std::string k = key + ".wall";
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
    wall.cellsize = options.resolution;
    if (!(wall.length > 0 && wall.width > 0 && wall.height > 0 && wall.thickness >= 0 &&
          wall.slope_run > 0 && wall.gap_width >= 0)) {
      fail(w, k, "need length, width, height, slope_run > 0 and thickness, gap_width >= 0");
    }
    check_cells(w, k, wall.length, wall.width);
    tree = build(terrain::make_wall(wall));
  } else if (const YAML::Node r = node["ridges"]) {
    const std::string k = key + ".ridges";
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
    ridges.cellsize = options.resolution;
    if (!(ridges.length > 0 && ridges.width > 0 && ridges.ridges >= 0 && ridges.ridge_width > 0 &&
          ridges.wavelength > 0 && ridges.length <= 1e5 && ridges.width <= 1e5)) {
      fail(r, k, "need 0 < length, width <= 1e5, ridges >= 0, ridge_width, wavelength > 0");
    }
    check_cells(r, k, ridges.length, ridges.width);
    const terrain::HeightGrid grid = terrain::make_ridges(ridges);
    tree = build(grid);
  } else if (const YAML::Node asc = node["asc"]) {
    terrain::HeightGrid grid;
    const terrain::ParseResult parsed =
        terrain::load_esri_ascii(resolve(asc.as<std::string>()), grid);
    if (!parsed.ok) fail(asc, key + ".asc", parsed.error);
    tree = build(grid);
  } else {
    std::string error;
    tree = terrain::load_octree(resolve(node["map"].as<std::string>()), error);
    if (!tree) fail(node["map"], key + ".map", error);
    // The distance field on the map's own grid unless the scenario asks for another.
    if (!node["resolution"]) options.resolution = tree->getResolution();
  }
  if (!cached.empty() && !out.map_from_cache) write_cached(cached, *tree);
  out.map_build_seconds = seconds_since(start);
  double x0, y0, z0, x1, y1, z1;
  tree->getMetricMin(x0, y0, z0);
  tree->getMetricMax(x1, y1, z1);
  Vector3 low(x0, y0, std::max(z0, options.z_min)), high(x1, y1, std::min(z1, options.z_max));
  if (shell) {  // the shell's tree ends at the highest ground; the flight space is above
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
  // The field's grid: the box, or a corridor turned along a segment (start to goal unless
  // given) over the box's z, its sides occupied (the map beyond them is not the field's).
  const double r = options.resolution;
  planner::GridGeometry grid;
  grid.resolution = r;
  grid.nx = std::max(1, static_cast<int>(std::ceil((high.x() - low.x()) / r)));
  grid.ny = std::max(1, static_cast<int>(std::ceil((high.y() - low.y()) / r)));
  grid.nz = std::max(1, static_cast<int>(std::ceil((high.z() - low.z()) / r)));
  grid.origin = low + Vector3::Constant(0.5 * r);
  const YAML::Node corridor = node["field_corridor"];
  if (corridor) {
    const std::string k = key + ".field_corridor";
    if (node["field_box"]) fail(corridor, k, "give field_box or field_corridor, not both");
    if (!corridor.IsMap()) fail(corridor, k, "expected {width: W} with optional from: and to:");
    check_keys(corridor, k, {"from", "to", "width"});
    const ProblemDefinition& P = out.problem;
    const Vector2 from = corridor["from"] ? vector<2>(corridor["from"], k + ".from")
                                          : Vector2(P.boundary.p_initial.head<2>());
    const Vector2 to = corridor["to"] ? vector<2>(corridor["to"], k + ".to")
                                      : Vector2(P.boundary.p_final.head<2>());
    const double width = number(required(corridor, k, "width"), k + ".width");
    if (!(width > 0.0) || !from.allFinite() || !to.allFinite())
      fail(corridor, k, "need width > 0 and finite from and to");
    const double cells =
        ((to - from).norm() + width) / r * (width / r) * ((high.z() - low.z()) / r);
    if (!(cells <= kMaxFieldCells)) fail(corridor, k, field_too_large(cells, r));
    grid = planner::SignedDistanceField::corridor(from, to, width, low.z(), high.z(), r);
  } else if (!(static_cast<double>(grid.nx) * grid.ny * grid.nz <= kMaxFieldCells)) {
    fail(node, key,
         field_too_large(static_cast<double>(grid.nx) * grid.ny * grid.nz, r) +
             " (or a field_corridor along the flight)");
  }
  const auto field_start = Clock::now();
  out.field = std::make_shared<planner::SignedDistanceField>(
      corridor ? planner::SignedDistanceField::from_octree(*tree, grid, false, shell, true)
               : planner::SignedDistanceField::from_octree(*tree, low, high, options.resolution,
                                                           false, shell));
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

}  // namespace

LoadResult parse_scenario(const std::string& yaml_text, const std::string& source,
                          const std::string& directory, Scenario& scenario,
                          const LoadOptions& options) {
  LoadResult result;
  result.error = yaml::located_errors(source, [&] {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap() || !root["scenario"]) fail(root, "scenario", "missing required key");
    const YAML::Node s = root["scenario"];
    check_keys(
        s, "scenario",
        {"name", "vehicle", "N", "h", "weights", "start", "goal", "bounds", "obstacles", "terrain",
         "ceiling", "corridor", "initial_guess", "guide", "end_conditions", "transcription"});
    Scenario out;
    out.name = s["name"] ? s["name"].as<std::string>() : source;
    ProblemDefinition& P = out.problem;
    const YAML::Node vehicle = required(s, "scenario", "vehicle");
    if (vehicle.IsScalar()) {
      std::filesystem::path path = vehicle.as<std::string>();
      if (path.is_relative()) path = std::filesystem::path(directory) / path;
      const LoadResult loaded = load_vehicle(path.string(), P.vehicle);
      if (!loaded.ok) fail(vehicle, "scenario.vehicle", loaded.error);
    } else {
      YAML::Node wrapper;
      wrapper["vehicle"] = vehicle;
      const LoadResult loaded = parse_vehicle(YAML::Dump(wrapper), source, P.vehicle);
      if (!loaded.ok) fail(vehicle, "scenario.vehicle", loaded.error);
    }
    const double N = number(required(s, "scenario", "N"), "scenario.N");
    if (N != std::floor(N)) fail(s["N"], "scenario.N", "expected an integer");
    P.N = static_cast<int>(N);
    if (const YAML::Node h = s["h"]) {
      const Vector2 bounds = vector<2>(h, "scenario.h");
      P.h_min = bounds[0];
      P.h_max = bounds[1];
    }
    if (const YAML::Node w = s["weights"]) {
      check_keys(w, "scenario.weights", {"w_u", "w_alpha", "w_T", "w_du", "w_sideslip"});
      P.weights.w_u = number_or(w, "scenario.weights", "w_u", P.weights.w_u);
      P.weights.w_alpha = number_or(w, "scenario.weights", "w_alpha", P.weights.w_alpha);
      P.weights.w_T = number_or(w, "scenario.weights", "w_T", P.weights.w_T);
      P.weights.w_du = number_or(w, "scenario.weights", "w_du", P.weights.w_du);
      P.weights.w_sideslip = number_or(w, "scenario.weights", "w_sideslip", P.weights.w_sideslip);
      const planner::CostWeights& c = P.weights;
      if (!(c.w_u >= 0.0 && c.w_alpha >= 0.0 && c.w_T >= 0.0 && c.w_du >= 0.0 &&
            c.w_sideslip >= 0.0)) {
        fail(w, "scenario.weights", "weights must be >= 0");
      }
    }
    if (const YAML::Node ends = s["end_conditions"]) {
      const std::string kind = ends.IsScalar() ? ends.as<std::string>() : "";
      if (kind != "exact" && kind != "average")
        fail(ends, "scenario.end_conditions", "expected exact or average");
      P.boundary.exact_initial_velocity = P.boundary.exact_final_velocity = kind == "exact";
    }
    if (const YAML::Node transcription = s["transcription"]) {
      const std::string kind = transcription.IsScalar() ? transcription.as<std::string>() : "";
      if (!planner::transcription_named(kind, P.transcription))
        fail(transcription, "scenario.transcription",
             std::string("expected ") + planner::kTranscriptionNames);
    }
    read_end(required(s, "scenario", "start"), "scenario.start", false, P);
    read_end(required(s, "scenario", "goal"), "scenario.goal", true, P);
    if (const YAML::Node b = s["bounds"]) {
      check_keys(b, "scenario.bounds", {"Omega_max", "tilt_max", "speed_max"});
      P.Omega_max = number_or(b, "scenario.bounds", "Omega_max", 0.0);
      P.speed_max = number_or(b, "scenario.bounds", "speed_max", 0.0);
      P.tilt_max = number_or(b, "scenario.bounds", "tilt_max", 0.0);
    }
    if (const YAML::Node obstacles = s["obstacles"]) read_obstacles(obstacles, P);
    if (const YAML::Node guess = s["initial_guess"]) read_guess(guess, P);
    if (const YAML::Node guide = s["guide"]) read_guide(guide, out);
    if (const YAML::Node ceiling = s["ceiling"]) P.ceiling = number(ceiling, "scenario.ceiling");
    if (const YAML::Node corridor = s["corridor"]) {
      check_keys(corridor, "scenario.corridor", {"x", "y"});
      const Vector2 x =
          vector<2>(required(corridor, "scenario.corridor", "x"), "scenario.corridor.x");
      const Vector2 y =
          vector<2>(required(corridor, "scenario.corridor", "y"), "scenario.corridor.y");
      if (!(x[0] < x[1] && y[0] < y[1])) fail(corridor, "scenario.corridor", "need min < max");
      P.corridor = {true, x[0], x[1], y[0], y[1]};
    }
    if (const YAML::Node terrain_node = s["terrain"])
      read_terrain(terrain_node, directory, options, out);
    const std::string problem = check_problem(P);
    if (!problem.empty()) fail(s, "scenario", problem);
    scenario = out;
  });
  result.ok = result.error.empty();
  return result;
}

LoadResult load_scenario_start(const std::string& path, ContinuousState& start) {
  std::string text;
  if (!yaml::read_text_file(path, text)) return {false, path + ": cannot open file"};
  LoadResult result;
  ProblemDefinition P;
  result.error = yaml::located_errors(path, [&] {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap() || !root["scenario"]) fail(root, "scenario", "missing required key");
    read_end(required(root["scenario"], "scenario", "start"), "scenario.start", false, P);
  });
  result.ok = result.error.empty();
  if (result.ok) {
    start = ContinuousState{};
    start.R = P.boundary.R_initial;
    start.p = P.boundary.p_initial;
    start.v = P.boundary.velocity_initial;
    start.Omega = P.boundary.Omega_initial;
  }
  return result;
}

LoadResult load_scenario(const std::string& path, Scenario& scenario, const LoadOptions& options) {
  std::string text;
  if (!yaml::read_text_file(path, text)) return {false, path + ": cannot open file"};
  return parse_scenario(text, path, std::filesystem::path(path).parent_path().string(), scenario,
                        options);
}

}  // namespace dmoc::config
