// dmoc-terrain: terrain to OctoMap (.bt). From an ESRI ASCII grid, the procedural
// canyon, or an existing .bt/.ot map (loaded as it is, optionally cropped).
#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/process/process.hpp"
#include "dmoc/terrain/terrain.hpp"

int main(int argc, char** argv) {
  std::string asc, map, output;
  bool canyon = false;
  dmoc::terrain::CanyonParameters parameters;
  dmoc::terrain::OctreeOptions options;
  std::string crop;
  dmoc::process::CommandLine command_line(
      "dmoc-terrain",
      "Terrain to OctoMap (.bt): from an ESRI ASCII grid (--asc), the procedural canyon "
      "(--canyon) or an existing .bt/.ot map (--map), exactly one, optionally cropped.");
  command_line.option("--asc", asc, "ESRI ASCII grid (.asc)");
  command_line.flag("--canyon", canyon, "the procedural canyon");
  bool ridges = false;
  dmoc::terrain::RidgesParameters rough;
  std::string asc_output;
  command_line.flag("--ridges", ridges,
                    "procedural rough country along x (terrain.ridges: valleys, seeded ridges)");
  command_line.option("--ridges-length", rough.length, "ridges: along x (m)", 1.0, 1e5);
  command_line.option("--ridges-width", rough.width, "ridges: across, centred on y = 0 (m)", 1.0,
                      1e5);
  command_line.option("--ridges-count", rough.ridges, "ridges: how many", 0, 1000);
  command_line.option("--ridges-height", rough.ridge_height, "ridges: mean crest height (m)");
  command_line.option("--ridges-seed", rough.seed, "ridges: seed");
  command_line.option("--asc-output", asc_output,
                      "also (or only) write the height grid as an ESRI ASCII grid (.asc; "
                      "--canyon or --ridges)");
  command_line.option("--map", map, "an existing map (.bt or .ot)");
  command_line.option("--output", output, "the map to write (.bt)");
  command_line.option("--resolution", options.resolution, "voxel size (m)", 1e-3);
  command_line.option("--z-min", options.z_min, "lowest z kept (m)");
  command_line.option("--z-max", options.z_max, "highest z kept (m)");
  command_line.option("--crop", crop, "xmin,ymin,xmax,ymax");
  options.shell_depth = 2.0;  // height grids: the surface shell, as scenarios build them
  command_line.option("--shell-depth", options.shell_depth,
                      "store only the surface shell this deep (m; ~10x faster than the volume; "
                      "a scenario reading the map gives the same terrain.shell_depth so that the "
                      "ground below is filled in); 0: the whole volume, free space included",
                      0.0);
  command_line.option("--length", parameters.length, "canyon length (m)");
  command_line.option("--width", parameters.width, "canyon width (m)");
  command_line.option("--depth", parameters.depth, "canyon depth (m)");
  command_line.option("--bends", parameters.bends, "canyon bends", 0);
  command_line.option("--amplitude", parameters.bend_amplitude, "bend amplitude (m)");
  command_line.option("--roughness", parameters.roughness, "wall roughness (m)");
  command_line.option("--seed", parameters.seed, "roughness seed");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  if ((!asc.empty()) + (!map.empty()) + canyon + ridges != 1 ||
      (output.empty() && asc_output.empty()) || (!asc_output.empty() && !canyon && !ridges)) {
    std::fprintf(stderr,
                 "dmoc-terrain: give exactly one of --asc, --canyon, --ridges, --map, and --output "
                 "(or --asc-output with --canyon or --ridges)\n");
    return 2;
  }
  if (!crop.empty()) {
    std::vector<double> box;
    const bool four = dmoc::process::parse_numbers(crop, box, 4, 4);
    if (four) {
      options.x_min = box[0];
      options.y_min = box[1];
      options.x_max = box[2];
      options.y_max = box[3];
    }
    if (!four || !(options.x_min < options.x_max && options.y_min < options.y_max)) {
      std::fprintf(stderr, "dmoc-terrain: --crop needs xmin,ymin,xmax,ymax with min < max\n");
      return 2;
    }
    options.crop = true;
  }
  if (!(options.z_min < options.z_max)) {
    std::fprintf(stderr, "dmoc-terrain: need z-min < z-max\n");
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<octomap::OcTree> tree;
  if (!map.empty()) {
    std::string error;
    tree = dmoc::terrain::load_octree(map, error);
    if (!tree) {
      std::fprintf(stderr, "dmoc-terrain: %s\n", error.c_str());
      return 1;
    }
    if (options.crop) {
      // Keep the leaves inside the crop box, at the map's own resolution.
      auto cropped = std::make_unique<octomap::OcTree>(tree->getResolution());
      const octomap::point3d low(options.x_min, options.y_min, options.z_min);
      const octomap::point3d high(options.x_max, options.y_max, options.z_max);
      for (auto it = tree->begin_leafs_bbx(low, high), end = tree->end_leafs_bbx(); it != end;
           ++it) {
        cropped->updateNode(it.getKey(), it->getLogOdds(), true);
      }
      cropped->updateInnerOccupancy();
      tree = std::move(cropped);
    }
  } else {
    dmoc::terrain::HeightGrid grid;
    if (canyon || ridges) {
      parameters.cellsize = rough.cellsize = options.resolution;
      grid = canyon ? dmoc::terrain::make_canyon(parameters) : dmoc::terrain::make_ridges(rough);
      if (!asc_output.empty()) {
        if (!dmoc::terrain::write_esri_ascii(grid, asc_output)) {
          std::fprintf(stderr, "dmoc-terrain: cannot write %s\n", asc_output.c_str());
          return 1;
        }
        std::printf("wrote %s: %d x %d cells of %.3f m\n", asc_output.c_str(), grid.columns,
                    grid.rows, grid.cellsize);
        if (output.empty()) return 0;
      }
    } else {
      const dmoc::terrain::ParseResult parsed = dmoc::terrain::load_esri_ascii(asc, grid);
      if (!parsed.ok) {
        std::fprintf(stderr, "dmoc-terrain: %s\n", parsed.error.c_str());
        return 1;
      }
      if (parsed.nodata_cells > 0) {
        std::fprintf(stderr, "dmoc-terrain: filled %d NODATA cells from their neighbours\n",
                     parsed.nodata_cells);
      }
    }
    const std::string clipped =
        dmoc::terrain::z_range_warning(dmoc::terrain::fit_z_range(grid, options), options);
    if (!clipped.empty()) std::fprintf(stderr, "dmoc-terrain: warning: %s\n", clipped.c_str());
    tree = dmoc::terrain::build_octree(grid, options);
  }
  if (!dmoc::terrain::write_binary_octree(*tree, output)) {
    std::fprintf(stderr, "dmoc-terrain: cannot write %s\n", output.c_str());
    return 1;
  }
  double x0, y0, z0, x1, y1, z1;
  tree->getMetricMin(x0, y0, z0);
  tree->getMetricMax(x1, y1, z1);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "wrote %s: resolution %.3f m, %zu leaves, bounds [%.1f, %.1f] x [%.1f, %.1f] x [%.1f, %.1f], "
      "%.1f MB in memory, %.2f s\n",
      output.c_str(), tree->getResolution(), tree->getNumLeafNodes(), x0, x1, y0, y1, z0, z1,
      tree->memoryUsage() / 1e6, seconds);
  if (map.empty() && options.shell_depth > 0.0) {
    std::printf(
        "the map is a surface shell %.1f m deep: a scenario reading it as terrain.map "
        "gives shell_depth: %.1f (--shell-depth 0 writes the whole volume)\n",
        options.shell_depth, options.shell_depth);
  }
  return 0;
}
