// dmoc-terrain: terrain to OctoMap (.bt). From an ESRI ASCII grid, the procedural
// canyon, or an existing .bt/.ot map (loaded as it is, optionally cropped).
#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dmoc/process/process.hpp"
#include "dmoc/terrain/terrain.hpp"

namespace {

struct Options {
  std::string asc, map, output, asc_output, crop;
  bool canyon = false, ridges = false;
  dmoc::terrain::CanyonParameters canyon_parameters;
  dmoc::terrain::RidgesParameters ridges_parameters;
  dmoc::terrain::OctreeOptions octree;
};

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "dmoc-terrain: %s\n", message.c_str());
  return code;
}

// The option table; >= 0: exit with it.
int parse_options(int argc, char** argv, Options& o) {
  dmoc::terrain::CanyonParameters& parameters = o.canyon_parameters;
  dmoc::terrain::RidgesParameters& rough = o.ridges_parameters;
  dmoc::terrain::OctreeOptions& options = o.octree;
  dmoc::process::CommandLine command_line(
      "dmoc-terrain",
      "Terrain to OctoMap (.bt): from an ESRI ASCII grid (--asc), the procedural canyon "
      "(--canyon) or an existing .bt/.ot map (--map), exactly one, optionally cropped.");
  command_line.option("--asc", o.asc, "ESRI ASCII grid (.asc)");
  command_line.flag("--canyon", o.canyon, "the procedural canyon");
  command_line.flag("--ridges", o.ridges,
                    "procedural rough country along x (terrain.ridges: valleys, seeded ridges)");
  command_line.option("--ridges-length", rough.length, "ridges: along x (m)", 1.0, 1e5);
  command_line.option("--ridges-width", rough.width, "ridges: across, centred on y = 0 (m)", 1.0,
                      1e5);
  command_line.option("--ridges-count", rough.ridges, "ridges: how many", 0, 1000);
  command_line.option("--ridges-height", rough.ridge_height, "ridges: mean crest height (m)");
  command_line.option("--ridges-seed", rough.seed, "ridges: seed");
  command_line.option("--asc-output", o.asc_output,
                      "also (or only) write the height grid as an ESRI ASCII grid (.asc; "
                      "--canyon or --ridges)");
  command_line.option("--map", o.map, "an existing map (.bt or .ot)");
  command_line.option("--output", o.output, "the map to write (.bt)");
  command_line.option("--resolution", options.resolution, "voxel size (m)", 1e-3);
  command_line.option("--z-min", options.z_min, "lowest z kept (m)");
  command_line.option("--z-max", options.z_max, "highest z kept (m)");
  command_line.option("--crop", o.crop, "xmin,ymin,xmax,ymax");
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
  return command_line.parse(argc, argv);
}

// The combination of sources and outputs, the crop box and the z range; else why not.
std::string check_options(Options& o) {
  if ((!o.asc.empty()) + (!o.map.empty()) + o.canyon + o.ridges != 1 ||
      (o.output.empty() && o.asc_output.empty()) ||
      (!o.asc_output.empty() && !o.canyon && !o.ridges))
    return "give exactly one of --asc, --canyon, --ridges, --map, and --output (or --asc-output "
           "with --canyon or --ridges)";
  dmoc::terrain::OctreeOptions& options = o.octree;
  if (!o.crop.empty()) {
    std::vector<double> box;
    const bool four = dmoc::process::parse_numbers(o.crop, box, 4, 4);
    if (four) {
      options.x_min = box[0];
      options.y_min = box[1];
      options.x_max = box[2];
      options.y_max = box[3];
    }
    if (!four || !(options.x_min < options.x_max && options.y_min < options.y_max))
      return "--crop needs xmin,ymin,xmax,ymax with min < max";
    options.crop = true;
  }
  if (!(options.z_min < options.z_max)) return "need z-min < z-max";
  return "";
}

// An existing map, cropped to the box at its own resolution; null and why when unreadable.
std::unique_ptr<octomap::OcTree> load_map(const Options& o, std::string& error) {
  std::unique_ptr<octomap::OcTree> tree = dmoc::terrain::load_octree(o.map, error);
  if (!tree || !o.octree.crop) return tree;
  const dmoc::terrain::OctreeOptions& options = o.octree;
  auto cropped = std::make_unique<octomap::OcTree>(tree->getResolution());
  const octomap::point3d low(options.x_min, options.y_min, options.z_min);
  const octomap::point3d high(options.x_max, options.y_max, options.z_max);
  for (auto it = tree->begin_leafs_bbx(low, high), end = tree->end_leafs_bbx(); it != end; ++it)
    cropped->updateNode(it.getKey(), it->getLogOdds(), true);
  cropped->updateInnerOccupancy();
  return cropped;
}

// The height grid: procedural (written as .asc when asked) or read from --asc. Exit code
// >= 0 when done (written only the .asc) or failed.
int height_grid(Options& o, dmoc::terrain::HeightGrid& grid) {
  if (o.canyon || o.ridges) {
    o.canyon_parameters.cellsize = o.ridges_parameters.cellsize = o.octree.resolution;
    grid = o.canyon ? dmoc::terrain::make_canyon(o.canyon_parameters)
                    : dmoc::terrain::make_ridges(o.ridges_parameters);
    if (o.asc_output.empty()) return -1;
    if (!dmoc::terrain::write_esri_ascii(grid, o.asc_output))
      return fail(1, "cannot write " + o.asc_output);
    std::printf("wrote %s: %d x %d cells of %.3f m\n", o.asc_output.c_str(), grid.columns,
                grid.rows, grid.cellsize);
    return o.output.empty() ? 0 : -1;
  }
  const dmoc::terrain::ParseResult parsed = dmoc::terrain::load_esri_ascii(o.asc, grid);
  if (!parsed.ok) return fail(1, parsed.error);
  if (parsed.nodata_cells > 0) {
    std::fprintf(stderr, "dmoc-terrain: filled %d NODATA cells from their neighbours\n",
                 parsed.nodata_cells);
  }
  return -1;
}

void print_written(const Options& o, const octomap::OcTree& tree, double seconds) {
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  std::printf(
      "wrote %s: resolution %.3f m, %zu leaves, bounds [%.1f, %.1f] x [%.1f, %.1f] x [%.1f, %.1f], "
      "%.1f MB in memory, %.2f s\n",
      o.output.c_str(), tree.getResolution(), tree.getNumLeafNodes(), x0, x1, y0, y1, z0, z1,
      tree.memoryUsage() / 1e6, seconds);
  if (o.map.empty() && o.octree.shell_depth > 0.0) {
    std::printf(
        "the map is a surface shell %.1f m deep: a scenario reading it as terrain.map "
        "gives shell_depth: %.1f (--shell-depth 0 writes the whole volume)\n",
        o.octree.shell_depth, o.octree.shell_depth);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int code = parse_options(argc, argv, o); code >= 0) return code;
  if (const std::string why = check_options(o); !why.empty()) return fail(2, why);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<octomap::OcTree> tree;
  if (!o.map.empty()) {
    std::string error;
    tree = load_map(o, error);
    if (!tree) return fail(1, error);
  } else {
    dmoc::terrain::HeightGrid grid;
    if (const int code = height_grid(o, grid); code >= 0) return code;
    const std::string clipped =
        dmoc::terrain::z_range_warning(dmoc::terrain::fit_z_range(grid, o.octree), o.octree);
    if (!clipped.empty()) std::fprintf(stderr, "dmoc-terrain: warning: %s\n", clipped.c_str());
    tree = dmoc::terrain::build_octree(grid, o.octree);
  }
  if (!dmoc::terrain::write_binary_octree(*tree, o.output))
    return fail(1, "cannot write " + o.output);
  print_written(o, *tree,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}
