// dmoc-terrain: terrain to OctoMap (.bt). From an ESRI ASCII grid, the procedural
// canyon, or an existing .bt/.ot map (loaded as it is, optionally cropped).
#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "dmoc/process/process.hpp"
#include "dmoc/terrain/terrain.hpp"

int main(int argc, char** argv) {
  std::string asc, map, output;
  bool canyon = false;
  dmoc::terrain::CanyonParameters parameters;
  dmoc::terrain::OctreeOptions options;
  CLI::App app(
      "Terrain to OctoMap (.bt): from an ESRI ASCII grid, the procedural canyon, or an "
      "existing .bt/.ot map (optionally cropped).",
      "dmoc-terrain");
  auto* sources = app.add_option_group("source", "exactly one of");
  sources->add_option("--asc", asc, "ESRI ASCII grid (.asc)");
  sources->add_flag("--canyon", canyon, "the procedural canyon");
  sources->add_option("--map", map, "an existing map (.bt or .ot)");
  sources->require_option(1);
  app.add_option("--output", output, "the map to write (.bt)")->required();
  app.add_option("--resolution", options.resolution, "voxel size (m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--z-min", options.z_min, "lowest z kept (m)")->capture_default_str();
  app.add_option("--z-max", options.z_max, "highest z kept (m)")->capture_default_str();
  app.add_option_function<std::vector<double>>(
         "--crop",
         [&](const std::vector<double>& box) {
           options.x_min = box[0];
           options.y_min = box[1];
           options.x_max = box[2];
           options.y_max = box[3];
           options.crop = true;
         },
         "xmin,ymin,xmax,ymax")
      ->delimiter(',')
      ->expected(4);
  auto* shape = app.add_option_group("canyon", "the procedural canyon's shape");
  shape->add_option("--length", parameters.length, "m")->capture_default_str();
  shape->add_option("--width", parameters.width, "m")->capture_default_str();
  shape->add_option("--depth", parameters.depth, "m")->capture_default_str();
  shape->add_option("--bends", parameters.bends, "number of bends")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  shape->add_option("--amplitude", parameters.bend_amplitude, "bend amplitude (m)")
      ->capture_default_str();
  shape->add_option("--roughness", parameters.roughness, "wall roughness (m)")
      ->capture_default_str();
  shape->add_option("--seed", parameters.seed, "roughness seed")->capture_default_str();
  if (const int code = dmoc::process::parse(app, argc, argv); code >= 0) return code;
  if (options.crop && !(options.x_min < options.x_max && options.y_min < options.y_max)) {
    std::fprintf(stderr, "dmoc-terrain: --crop needs xmin,ymin,xmax,ymax with min < max\n");
    return 2;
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
    if (canyon) {
      grid = dmoc::terrain::make_canyon(parameters);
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
    tree = dmoc::terrain::build_octree(grid, options);
  }
  if (!tree->writeBinary(output)) {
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
  return 0;
}
