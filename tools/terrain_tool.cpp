// dmoc-terrain: terrain to OctoMap (.bt). From an ESRI ASCII grid, the procedural
// canyon, or an existing .bt/.ot map (loaded as it is, optionally cropped).
#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "terrain.hpp"

namespace {

void usage() {
  std::fprintf(
      stderr,
      "usage: dmoc-terrain (--asc FILE.asc | --canyon | --map FILE.bt|.ot) --output OUT.bt\n"
      "  [--resolution m] [--z-min m] [--z-max m] [--crop xmin,ymin,xmax,ymax]\n"
      "  canyon: [--length m] [--width m] [--depth m] [--bends n] [--amplitude m]\n"
      "          [--roughness m] [--seed n]\n");
}

bool number(const char* text, double& value) {
  char* end = nullptr;
  value = std::strtod(text, &end);
  return end != text && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  std::string asc, map, output;
  bool canyon = false;
  dmoc::terrain::CanyonParameters parameters;
  dmoc::terrain::OctreeOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    double value = 0.0;
    auto numeric = [&](double& target) {
      if (!has_value || !number(argv[++i], value)) {
        std::fprintf(stderr, "dmoc-terrain: %s needs a number\n", arg.c_str());
        std::exit(2);
      }
      target = value;
    };
    if (arg == "--asc" && has_value)
      asc = argv[++i];
    else if (arg == "--map" && has_value)
      map = argv[++i];
    else if (arg == "--output" && has_value)
      output = argv[++i];
    else if (arg == "--canyon")
      canyon = true;
    else if (arg == "--resolution")
      numeric(options.resolution);
    else if (arg == "--z-min")
      numeric(options.z_min);
    else if (arg == "--z-max")
      numeric(options.z_max);
    else if (arg == "--length")
      numeric(parameters.length);
    else if (arg == "--width")
      numeric(parameters.width);
    else if (arg == "--depth")
      numeric(parameters.depth);
    else if (arg == "--amplitude")
      numeric(parameters.bend_amplitude);
    else if (arg == "--roughness")
      numeric(parameters.roughness);
    else if (arg == "--bends" || arg == "--seed") {
      double v = 0.0;
      numeric(v);
      if (v < 0 || v != static_cast<int>(v)) {
        std::fprintf(stderr, "dmoc-terrain: %s needs a non-negative integer\n", arg.c_str());
        return 2;
      }
      if (arg == "--bends")
        parameters.bends = static_cast<int>(v);
      else
        parameters.seed = static_cast<unsigned>(v);
    } else if (arg == "--crop" && has_value) {
      if (std::sscanf(argv[++i], "%lf,%lf,%lf,%lf", &options.x_min, &options.y_min, &options.x_max,
                      &options.y_max) != 4 ||
          !(options.x_min < options.x_max && options.y_min < options.y_max)) {
        std::fprintf(stderr, "dmoc-terrain: --crop needs xmin,ymin,xmax,ymax with min < max\n");
        return 2;
      }
      options.crop = true;
    } else {
      std::fprintf(stderr, "dmoc-terrain: unknown or incomplete argument '%s'\n", arg.c_str());
      usage();
      return 2;
    }
  }
  if ((!asc.empty()) + (!map.empty()) + canyon != 1 || output.empty()) {
    std::fprintf(stderr,
                 "dmoc-terrain: give exactly one of --asc, --canyon, --map, and --output\n");
    usage();
    return 2;
  }
  if (!(options.resolution > 0.0) || !(options.z_min < options.z_max)) {
    std::fprintf(stderr, "dmoc-terrain: need resolution > 0 and z-min < z-max\n");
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
