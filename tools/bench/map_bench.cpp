// dmoc-bench-map: terrain maps against area and resolution. For square procedural DEMs
// (terrain::make_ridges), the OcTree build as a surface shell (2 m, the scenarios'
// default) and as the whole volume, and the distance field over the whole map; then, for
// diagonal flights over a 2 km map at 1 m, the field in the box around the flight against
// the field in a corridor turned along it: wall-clock and peak resident memory, each case in
// its own child process (getrusage's peak is per process), one run each.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/terrain/terrain.hpp"

namespace {

using namespace dmoc;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double peak_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kB on Linux
}

struct Case {
  double side = 0.0;              // m, square
  double resolution = 0.0;        // m
  double shell_depth = 0.0;       // 0: the volume
  double field_resolution = 0.0;  // 0: no field
};

// A square ridges DEM (one ridge every 400 m) and its map options (z -2..60 m).
terrain::HeightGrid ridges_map(double side, double resolution, double shell_depth,
                               terrain::OctreeOptions& options) {
  terrain::RidgesParameters r;
  r.length = r.width = side;
  r.ridges = std::max(1, static_cast<int>(side / 400.0));
  r.cellsize = resolution;
  options.resolution = resolution;
  options.z_min = -2.0;
  options.z_max = 60.0;
  options.shell_depth = shell_depth;
  return terrain::make_ridges(r);
}

// The child's work: its report on stdout, one table row.
int run(const Case& c) {
  terrain::OctreeOptions options;
  const terrain::HeightGrid grid = ridges_map(c.side, c.resolution, c.shell_depth, options);
  const auto start = Clock::now();
  const auto tree = terrain::build_octree(grid, options);
  const double build = seconds_since(start);
  const double after_map = peak_mb();
  std::string field = "-";
  if (c.field_resolution > 0.0) {
    const auto field_start = Clock::now();
    const auto sdf =
        planner::SignedDistanceField::from_octree(*tree, Vector3(0.0, -0.5 * c.side, options.z_min),
                                                  Vector3(c.side, 0.5 * c.side, options.z_max),
                                                  c.field_resolution, false, c.shell_depth > 0.0);
    char text[96];
    std::snprintf(text, sizeof text, "%.2f s, %.0f MB (%.0f MB peak)", seconds_since(field_start),
                  sdf.memory_bytes() / 1e6, peak_mb());
    field = text;
  }
  std::printf("| %.0f x %.0f m | %.1f m | %s | %.2f s | %.0f MB | %.0f MB | %zu | %s |\n", c.side,
              c.side, c.resolution,
              c.shell_depth > 0.0
                  ? ("shell " + std::to_string(c.shell_depth).substr(0, 3) + " m").c_str()
                  : "volume",
              build, after_map, tree->memoryUsage() / 1e6, tree->getNumLeafNodes(), field.c_str());
  return 0;
}

// A distance field for a flight from a to b over a square ridges map (shell, 2 m): in the
// axis-aligned box around the flight (margin on every side) or in a corridor of width 2
// margin turned along it.
struct FieldCase {
  double side = 2000.0, resolution = 1.0;
  Vector2 a, b;
  double margin = 80.0;
  bool corridor = false;
};

int run_field(const FieldCase& c) {
  terrain::OctreeOptions options;
  const terrain::HeightGrid grid = ridges_map(c.side, c.resolution, 2.0, options);
  const auto tree = terrain::build_octree(grid, options);
  const double after_map = peak_mb();
  const auto start = Clock::now();
  planner::SignedDistanceField field;
  if (c.corridor) {
    const planner::GridGeometry g = planner::SignedDistanceField::corridor(
        c.a, c.b, 2.0 * c.margin, options.z_min, options.z_max, c.resolution);
    field = planner::SignedDistanceField::from_octree(*tree, g, false, true, true);
  } else {
    const Vector2 low = c.a.cwiseMin(c.b) - Vector2::Constant(c.margin),
                  high = c.a.cwiseMax(c.b) + Vector2::Constant(c.margin);
    field = planner::SignedDistanceField::from_octree(
        *tree, Vector3(low.x(), low.y(), options.z_min), Vector3(high.x(), high.y(), options.z_max),
        c.resolution, false, true);
  }
  const double build = seconds_since(start);
  const planner::GridGeometry& g = field.grid();
  std::printf(
      "| %.0f m, (%.0f, %.0f) to (%.0f, %.0f) | %s | %d x %d x %d | %.2f s | %.0f MB | %.0f "
      "MB | %.0f MB |\n",
      (c.b - c.a).norm(), c.a.x(), c.a.y(), c.b.x(), c.b.y(),
      c.corridor ? "corridor, 160 m wide" : "box, 80 m around", g.nx, g.ny, g.nz, build,
      field.memory_bytes() / 1e6, after_map, peak_mb());
  return 0;
}

// Runs work in a child process; a failed child is said in the table.
template <typename Work>
void in_child(Work work, const char* name) {
  std::fflush(stdout);
  const pid_t child = fork();
  if (child == 0) {
    const int code = work();
    std::fflush(stdout);
    _exit(code);
  }
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    std::printf("| %s | failed (status %d) |\n", name, status);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  process::CommandLine command_line(
      "dmoc-bench-map",
      "Terrain map build time and peak memory against area and resolution (shell and volume), "
      "and the distance field over the map; each case in its own process.");
  bool flights_only = false;
  command_line.flag("--quick", quick, "up to 1 km only");
  command_line.flag("--flights", flights_only, "only the fields for flights (box or corridor)");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::vector<Case> cases = {
      {250, 0.5, 2.0, 0.0},  {250, 0.5, 0.0, 0.0},  {500, 1.0, 2.0, 0.0},  {500, 1.0, 0.0, 0.0},
      {1000, 1.0, 2.0, 0.0}, {1000, 2.0, 2.0, 0.0}, {1000, 1.0, 0.0, 0.0}, {1000, 2.0, 2.0, 2.0},
  };
  if (!quick) {
    cases.push_back({2000, 2.0, 2.0, 0.0});
    cases.push_back({2000, 1.0, 2.0, 0.0});
    cases.push_back({2000, 1.0, 2.0, 4.0});
  }
  std::printf(
      "| DEM | voxel | map | build | peak RSS | OcTree | leaves | distance field over the map "
      "|\n|---|---:|---|---:|---:|---:|---:|---|\n");
  std::fflush(stdout);
  for (const Case& c : flights_only ? std::vector<Case>{} : cases) {
    char name[64];
    std::snprintf(name, sizeof name, "%.0f m at %.1f m", c.side, c.resolution);
    in_child([&] { return run(c); }, name);
  }
  if (quick) return 0;
  std::printf(
      "\n| flight over a 2 km x 2 km map at 1 m | distance field at 1 m | voxels | build | "
      "field | peak RSS, map | peak RSS, map + field |\n|---|---|---:|---:|---:|---:|---:|\n");
  const FieldCase flights[] = {
      {2000.0, 1.0, Vector2(200.0, -800.0), Vector2(1050.0, 50.0), 80.0, false},
      {2000.0, 1.0, Vector2(200.0, -800.0), Vector2(1050.0, 50.0), 80.0, true},
      {2000.0, 1.0, Vector2(100.0, -900.0), Vector2(1900.0, 900.0), 80.0, false},
      {2000.0, 1.0, Vector2(100.0, -900.0), Vector2(1900.0, 900.0), 80.0, true},
  };
  for (const FieldCase& c : flights)
    in_child([&] { return run_field(c); }, "field");
  return 0;
}
