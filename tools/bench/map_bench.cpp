// dmoc-bench-map: terrain maps against area and resolution. For square procedural DEMs
// (terrain::make_ridges), the OcTree build as a surface shell (2 m, the scenarios'
// default) and as the whole volume, and the distance field over the whole map: wall-clock
// and peak resident memory, each case in its own child process (getrusage's peak is per
// process), one run each.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/planner/distance_field.hpp"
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

// The child's work: its report on stdout, one table row.
int run(const Case& c) {
  terrain::RidgesParameters r;
  r.length = r.width = c.side;
  r.ridges = std::max(1, static_cast<int>(c.side / 400.0));
  r.cellsize = c.resolution;
  const terrain::HeightGrid grid = terrain::make_ridges(r);
  terrain::OctreeOptions options;
  options.resolution = c.resolution;
  options.z_min = -2.0;
  options.z_max = 60.0;
  options.shell_depth = c.shell_depth;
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

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  process::CommandLine command_line(
      "dmoc-bench-map",
      "Terrain map build time and peak memory against area and resolution (shell and volume), "
      "and the distance field over the map; each case in its own process.");
  command_line.flag("--quick", quick, "up to 1 km only");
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
  for (const Case& c : cases) {
    const pid_t child = fork();
    if (child == 0) {
      const int code = run(c);
      std::fflush(stdout);
      _exit(code);
    }
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::printf("| %.0f m at %.1f m | failed (status %d) |\n", c.side, c.resolution, status);
    }
    std::fflush(stdout);
  }
  return 0;
}
