#include "dmoc/terrain/terrain.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>

namespace dmoc::terrain {

double HeightGrid::height(double x, double y) const {
  const double u = std::clamp((x - x_center0) / cellsize, 0.0, columns - 1.0);
  const double v = std::clamp((y - y_center0) / cellsize, 0.0, rows - 1.0);
  const int i = std::min(static_cast<int>(u), std::max(columns - 2, 0));
  const int j = std::min(static_cast<int>(v), std::max(rows - 2, 0));
  const double s = u - i, t = v - j;
  const int i1 = std::min(i + 1, columns - 1), j1 = std::min(j + 1, rows - 1);
  return (1 - s) * (1 - t) * at(i, j) + s * (1 - t) * at(i1, j) + (1 - s) * t * at(i, j1) +
         s * t * at(i1, j1);
}

namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool parse_number(const std::string& token, double& value) {
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0' && std::isfinite(value);
}

// An ESRI ASCII grid's header, and where its data begins.
struct AsciiHeader {
  double ncols = -1, nrows = -1, x = NAN, y = NAN, cellsize = -1, nodata = NAN;
  bool x_center = false, y_center = false, has_nodata = false;
  std::streampos data_start = 0;
  int data_line = 0;
};

// A parse error: the line and why (empty why: none).
struct AsciiError {
  int line = 0;
  std::string why;
};

// "key value" lines until the first line that starts with a number.
AsciiError read_ascii_header(std::istringstream& in, AsciiHeader& h) {
  std::string line;
  int line_number = 0;
  while (true) {
    h.data_start = in.tellg();
    if (!std::getline(in, line))
      return {line_number + 1, "missing data: the file ends in the header"};
    ++line_number;
    std::istringstream fields(line);
    std::string key, value, extra;
    if (!(fields >> key)) continue;  // blank line
    double number;
    if (parse_number(key, number) || key[0] == '-' ||
        std::isdigit(static_cast<unsigned char>(key[0]))) {
      h.data_line = line_number;
      return {};
    }
    if (!(fields >> value)) return {line_number, "header key '" + key + "' has no value"};
    if (fields >> extra) return {line_number, "header line has more than a key and a value"};
    if (!parse_number(value, number))
      return {line_number, "header value '" + value + "' of '" + key + "' is not a number"};
    const std::string k = lower(key);
    if (k == "ncols") {
      h.ncols = number;
    } else if (k == "nrows") {
      h.nrows = number;
    } else if (k == "xllcorner" || k == "xllcenter") {
      h.x = number;
      h.x_center = k == "xllcenter";
    } else if (k == "yllcorner" || k == "yllcenter") {
      h.y = number;
      h.y_center = k == "yllcenter";
    } else if (k == "cellsize") {
      h.cellsize = number;
    } else if (k == "nodata_value") {
      h.nodata = number;
      h.has_nodata = true;
    } else {
      return {line_number, "unknown header key '" + key + "'"};
    }
  }
}

// The header's values, and its cell count against what the data can hold: each value takes
// at least two characters, so a header asking for (millions) more cells than the file can
// hold is refused before anything is allocated for them.
std::string check_ascii_header(const AsciiHeader& h, std::size_t text_size) {
  if (h.ncols < 1 || h.ncols != std::floor(h.ncols))
    return "header: ncols must be a positive integer";
  if (h.nrows < 1 || h.nrows != std::floor(h.nrows))
    return "header: nrows must be a positive integer";
  if (!std::isfinite(h.x)) return "header: xllcorner or xllcenter is missing";
  if (!std::isfinite(h.y)) return "header: yllcorner or yllcenter is missing";
  if (!(h.cellsize > 0.0)) return "header: cellsize must be positive";
  const double room =
      0.5 * static_cast<double>(text_size - static_cast<std::size_t>(h.data_start)) + 1.0;
  if (h.ncols * h.nrows > std::max(room, 1e6)) {
    char why[160];
    std::snprintf(why, sizeof why,
                  "header: ncols x nrows = %.3g cells, more than the file's %.0f possible values "
                  "(truncated, or a wrong header)",
                  h.ncols * h.nrows, room);
    return why;
  }
  return "";
}

// The data rows, north first, into out (sized by the header); NODATA cells marked.
AsciiError read_ascii_rows(std::istringstream& in, const AsciiHeader& h, HeightGrid& out,
                           std::vector<std::uint8_t>& missing) {
  std::string line;
  int line_number = h.data_line - 1, row = 0;
  while (row < out.rows && std::getline(in, line)) {
    ++line_number;
    std::istringstream fields(line);
    std::string token;
    int column = 0;
    const int j = out.rows - 1 - row;  // the first data row is the northernmost
    while (fields >> token) {
      double value;
      if (!parse_number(token, value))
        return {line_number,
                "value '" + token + "' in row " + std::to_string(row + 1) + " is not a number"};
      if (column >= out.columns)
        return {line_number, "row " + std::to_string(row + 1) + " has more than ncols = " +
                                 std::to_string(out.columns) + " values"};
      if (h.has_nodata && value == h.nodata)
        missing[static_cast<std::size_t>(j) * out.columns + column] = 1;
      out.at(column, j) = value;
      ++column;
    }
    if (column == 0) continue;  // blank lines between rows are skipped
    if (column != out.columns)
      return {line_number, "row " + std::to_string(row + 1) + " has " + std::to_string(column) +
                               " values, expected ncols = " + std::to_string(out.columns)};
    ++row;
  }
  if (row < out.rows)
    return {line_number + 1, "truncated: " + std::to_string(row) +
                                 " of nrows = " + std::to_string(out.rows) + " rows"};
  std::string token;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream fields(line);
    if (fields >> token)
      return {line_number, "more data rows than nrows = " + std::to_string(out.rows)};
  }
  return {};
}

// NODATA: each missing cell takes the mean of its valid 4-neighbours, sweep by sweep, so holes
// close from their rims. Needs at least one valid cell.
void fill_nodata(HeightGrid& out, std::vector<std::uint8_t>& missing, int remaining) {
  while (remaining > 0) {
    std::vector<std::uint8_t> next = missing;
    for (int j = 0; j < out.rows; ++j) {
      for (int i = 0; i < out.columns; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * out.columns + i;
        if (!missing[c]) continue;
        double sum = 0.0;
        int count = 0;
        const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
        for (int n = 0; n < 4; ++n) {
          const int a = i + di[n], b = j + dj[n];
          if (a < 0 || b < 0 || a >= out.columns || b >= out.rows) continue;
          const std::size_t d = static_cast<std::size_t>(b) * out.columns + a;
          if (missing[d]) continue;
          sum += out.z[d];
          ++count;
        }
        if (count > 0) {
          out.z[c] = sum / count;
          next[c] = 0;
          --remaining;
        }
      }
    }
    missing.swap(next);
  }
}

}  // namespace

ParseResult parse_esri_ascii(const std::string& text, const std::string& source, HeightGrid& grid) {
  ParseResult result;
  auto fail = [&](int line, const std::string& why) {
    result.error = source + ":" + std::to_string(line) + ": " + why;
    return result;
  };
  std::istringstream in(text);
  AsciiHeader h;
  if (const AsciiError error = read_ascii_header(in, h); !error.why.empty())
    return fail(error.line, error.why);
  if (const std::string why = check_ascii_header(h, text.size()); !why.empty())
    return fail(h.data_line, why);
  HeightGrid out;
  out.columns = static_cast<int>(h.ncols);
  out.rows = static_cast<int>(h.nrows);
  out.cellsize = h.cellsize;
  out.x_center0 = h.x_center ? h.x : h.x + 0.5 * h.cellsize;
  out.y_center0 = h.y_center ? h.y : h.y + 0.5 * h.cellsize;
  out.z.assign(static_cast<std::size_t>(out.columns) * out.rows, 0.0);
  std::vector<std::uint8_t> missing(out.z.size(), 0);
  in.clear();
  in.seekg(h.data_start);
  if (const AsciiError error = read_ascii_rows(in, h, out, missing); !error.why.empty())
    return fail(error.line, error.why);
  int remaining = 0;
  for (auto m : missing)
    remaining += m;
  result.nodata_cells = remaining;
  if (remaining == static_cast<int>(missing.size()))
    return fail(h.data_line, "every cell is NODATA");
  fill_nodata(out, missing, remaining);
  grid = std::move(out);
  result.ok = true;
  return result;
}

bool write_esri_ascii(const HeightGrid& grid, const std::string& path) {
  std::ofstream file(path);
  if (!file) return false;
  char line[160];
  std::snprintf(line, sizeof line,
                "ncols %d\nnrows %d\nxllcenter %.6f\nyllcenter %.6f\ncellsize %.6f\n", grid.columns,
                grid.rows, grid.x_center0, grid.y_center0, grid.cellsize);
  file << line;
  for (int j = grid.rows - 1; j >= 0; --j) {
    for (int i = 0; i < grid.columns; ++i) {
      std::snprintf(line, sizeof line, i ? " %.3f" : "%.3f", grid.at(i, j));
      file << line;
    }
    file << '\n';
  }
  return static_cast<bool>(file.flush());
}

ParseResult load_esri_ascii(const std::string& path, HeightGrid& grid) {
  std::ifstream file(path);
  if (!file) return {false, path + ": cannot open file", 0};
  std::ostringstream text;
  text << file.rdbuf();
  return parse_esri_ascii(text.str(), path, grid);
}

double canyon_centre_y(const CanyonParameters& c, double x) {
  return c.bend_amplitude * std::sin(M_PI * c.bends * std::clamp(x, 0.0, c.length) / c.length);
}

HeightGrid make_canyon(const CanyonParameters& c) {
  HeightGrid grid;
  grid.cellsize = c.cellsize;
  const double x0 = -c.margin, x1 = c.length + c.margin;
  const double half_span = c.bend_amplitude + 0.5 * c.width + c.depth * c.wall_slope + c.margin;
  grid.columns = static_cast<int>(std::ceil((x1 - x0) / c.cellsize)) + 1;
  grid.rows = static_cast<int>(std::ceil(2.0 * half_span / c.cellsize)) + 1;
  grid.x_center0 = x0;
  grid.y_center0 = -half_span;
  grid.z.assign(static_cast<std::size_t>(grid.columns) * grid.rows, 0.0);
  // Value noise on a 3 m lattice, smoothly interpolated, for the walls.
  std::mt19937 random(c.seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const double lattice = 3.0;
  const int lx = static_cast<int>((x1 - x0) / lattice) + 3,
            ly = static_cast<int>(2 * half_span / lattice) + 3;
  std::vector<double> noise(static_cast<std::size_t>(lx) * ly);
  for (double& n : noise)
    n = uniform(random);
  auto smooth_noise = [&](double x, double y) {
    const double u = (x - x0) / lattice, v = (y + half_span) / lattice;
    const int i = static_cast<int>(u), j = static_cast<int>(v);
    const double s = u - i, t = v - j;
    const double ss = s * s * (3 - 2 * s), tt = t * t * (3 - 2 * t);
    auto n = [&](int a, int b) {
      return noise[static_cast<std::size_t>(std::min(b, ly - 1)) * lx + std::min(a, lx - 1)];
    };
    return (1 - ss) * (1 - tt) * n(i, j) + ss * (1 - tt) * n(i + 1, j) +
           (1 - ss) * tt * n(i, j + 1) + ss * tt * n(i + 1, j + 1);
  };
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.columns; ++i) {
      const double x = grid.x_center0 + i * c.cellsize, y = grid.y_center0 + j * c.cellsize;
      // Distance outside the floor, measured across the corridor; the ends are closed.
      double across = std::abs(y - canyon_centre_y(c, x)) - 0.5 * c.width;
      const double beyond_end = std::max(-x, x - c.length);
      across = std::max(across, beyond_end);
      const double rise = std::clamp(across / (c.depth * c.wall_slope), 0.0, 1.0);
      const double wall = c.depth * rise * rise * (3 - 2 * rise);  // smooth wall profile
      const double rough = c.roughness * smooth_noise(x, y) * 4.0 * rise * (1.0 - rise);
      grid.at(i, j) = wall + rough;
    }
  }
  return grid;
}

namespace {

// Flat ground over x in [0, length], y in [-width / 2, width / 2].
HeightGrid flat_strip(double length, double width, double cellsize) {
  HeightGrid grid;
  grid.cellsize = cellsize;
  grid.columns = static_cast<int>(std::ceil(length / cellsize)) + 1;
  grid.rows = static_cast<int>(std::ceil(width / cellsize)) + 1;
  grid.x_center0 = 0.0;
  grid.y_center0 = -0.5 * width;
  grid.z.assign(static_cast<std::size_t>(grid.columns) * grid.rows, 0.0);
  return grid;
}

}  // namespace

HeightGrid make_ridges(const RidgesParameters& r) {
  HeightGrid grid = flat_strip(r.length, r.width, r.cellsize);
  std::mt19937 random(r.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // Crests spread along x (each within its own share of the length), heights 0.7-1.3 of
  // the mean, slanted across the flight line.
  std::vector<double> crest_x(r.ridges), crest_height(r.ridges), crest_slant(r.ridges);
  for (int i = 0; i < r.ridges; ++i) {
    crest_x[i] = r.length * (i + 0.25 + 0.5 * uniform(random)) / r.ridges;
    crest_height[i] = r.ridge_height * (0.7 + 0.6 * uniform(random));
    crest_slant[i] = 0.6 * (uniform(random) - 0.5);
  }
  const double phase = 2.0 * M_PI * uniform(random);
  std::normal_distribution<double> noise(0.0, 1.0);
  double lowest = std::numeric_limits<double>::infinity();
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.columns; ++i) {
      const double x = i * r.cellsize, y = grid.y_center0 + j * r.cellsize;
      double z = r.valley_amplitude * std::sin(2.0 * M_PI * x / r.wavelength + phase) +
                 0.5 * r.valley_amplitude * std::sin(2.0 * M_PI * x / (0.37 * r.wavelength)) *
                     std::cos(2.0 * M_PI * y / (0.7 * r.width));
      for (int k = 0; k < r.ridges; ++k) {
        const double along = (x - crest_x[k] - crest_slant[k] * y) / r.ridge_width;
        z += crest_height[k] * std::exp(-along * along) *
             (1.0 - 0.3 * std::cos(2.0 * M_PI * y / r.width));
      }
      z += r.roughness * noise(random);
      grid.at(i, j) = z;
      lowest = std::min(lowest, z);
    }
  }
  for (double& z : grid.z)
    z -= lowest;
  return grid;
}

HeightGrid make_wall(const WallParameters& w) {
  HeightGrid grid = flat_strip(w.length, w.width, w.cellsize);
  // 1 on the wall's top, falling linearly to 0 over slope_run; the gap the same across y.
  auto ramp = [&](double distance, double half) {
    return std::clamp((half + w.slope_run - distance) / w.slope_run, 0.0, 1.0);
  };
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.columns; ++i) {
      const double x = i * w.cellsize, y = grid.y_center0 + j * w.cellsize;
      const double wall = ramp(std::abs(x - w.wall_x), 0.5 * w.thickness);
      const double gap = ramp(std::abs(y - w.gap_y), 0.5 * w.gap_width);
      grid.at(i, j) = w.height * wall * (1.0 - gap);
    }
  }
  return grid;
}

ZRangeFit fit_z_range(const HeightGrid& grid, const OctreeOptions& options) {
  ZRangeFit fit;
  for (double z : grid.z) {
    if (fit.cells == 0) fit.lowest = fit.highest = z;
    fit.lowest = std::min(fit.lowest, z);
    fit.highest = std::max(fit.highest, z);
    fit.cells_above += z > options.z_max ? 1 : 0;
    fit.cells_below += z < options.z_min ? 1 : 0;
    ++fit.cells;
  }
  return fit;
}

std::string z_range_warning(const ZRangeFit& fit, const OctreeOptions& options) {
  if (!fit.clipped()) return "";
  char text[320];
  std::snprintf(text, sizeof text,
                "the terrain spans z in [%.2f, %.2f] m; the z range [%.2f, %.2f] m cuts %d of "
                "%d cells flat at z_max and leaves %d without ground (below z_min)",
                fit.lowest, fit.highest, options.z_min, options.z_max, fit.cells_above, fit.cells,
                fit.cells_below);
  return text;
}

std::unique_ptr<octomap::OcTree> build_octree(const HeightGrid& grid, const OctreeOptions& o) {
  auto tree = std::make_unique<octomap::OcTree>(o.resolution);
  const double r = o.resolution;
  double x_lo = grid.x_center0 - 0.5 * grid.cellsize, y_lo = grid.y_center0 - 0.5 * grid.cellsize;
  double x_hi = x_lo + grid.columns * grid.cellsize, y_hi = y_lo + grid.rows * grid.cellsize;
  if (o.crop) {
    x_lo = std::max(x_lo, o.x_min);
    y_lo = std::max(y_lo, o.y_min);
    x_hi = std::min(x_hi, o.x_max);
    y_hi = std::min(y_hi, o.y_max);
  }
  const double columns = std::ceil((x_hi - x_lo) / r) + 1;
  const double rows = std::ceil((y_hi - y_lo) / r) + 1;
  const double z_first = std::floor(o.z_min / r) * r + 0.5 * r;
  // Voxels the sweep adds: the whole volume, or (shell) an estimate from its depth.
  const double column_voxels =
      o.shell_depth > 0.0 ? o.shell_depth / r + 2.0 : std::ceil((o.z_max - o.z_min) / r) + 1;
  const bool strips =
      o.prune_strip_voxels > 0.0 && columns * rows * column_voxels > 4.0 * o.prune_strip_voxels;
  double added = 0.0;  // voxels since the last prune
  for (double x = std::floor(x_lo / r) * r + 0.5 * r; x < x_hi; x += r) {
    for (double y = std::floor(y_lo / r) * r + 0.5 * r; y < y_hi; y += r) {
      const double ground = grid.height(x, y);
      if (o.shell_depth > 0.0) {
        const double lowest = std::min({ground, grid.height(x - r, y), grid.height(x + r, y),
                                        grid.height(x, y - r), grid.height(x, y + r)});
        const double bottom = std::min(lowest, o.z_max) - o.shell_depth;  // cut flat at z_max
        for (double z = z_first; z < o.z_max && z < ground; z += r) {
          if (z + 0.5 * r < bottom) continue;
          tree->updateNode(octomap::point3d(x, y, z), true, true);
          ++added;
        }
      } else {
        for (double z = z_first; z < o.z_max; z += r) {
          tree->updateNode(octomap::point3d(x, y, z), z < ground, true);
          ++added;
        }
      }
    }
    if (strips && added >= o.prune_strip_voxels) {  // the sweep's wake collapses
      tree->prune();
      added = 0.0;
    }
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

std::unique_ptr<octomap::OcTree> load_octree(const std::string& path, std::string& error) {
  const bool binary = path.size() > 3 && path.substr(path.size() - 3) == ".bt";
  return read_octree_file(path, binary, error);
}

// The .ot and .bt formats (AbstractOcTree::write, AbstractOccupancyOcTree::writeBinary):
// a first line "# Octomap OcTree file" or "# Octomap OcTree binary file", comment lines,
// then "id OcTree", "size n", "res r" in any order, "data", and the nodes. Read here
// rather than by OctoMap's readers, which Debian's build (without NDEBUG) makes print
// "Reading octree type ..." and "Done (...)" on stderr, and which print errors of their
// own.
std::unique_ptr<octomap::OcTree> read_octree_file(const std::string& path, bool binary,
                                                  std::string& error) {
  const char* kind = binary ? "binary OctoMap (.bt)" : "OcTree (.ot) file";
  const char* magic = binary ? "# Octomap OcTree binary file" : "# Octomap OcTree file";
  std::ifstream file(path, std::ios::binary);
  std::string line;
  if (!file || !std::getline(file, line) || line.rfind(magic, 0) != 0) {
    error = path + ": not a readable " + kind;
    return nullptr;
  }
  std::string id;
  double resolution = 0.0;
  bool data = false;
  while (!data && std::getline(file, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "id") words >> id;
    if (key == "res") words >> resolution;
    data = key == "data";
  }
  if (!data || id != "OcTree" || !(resolution > 0.0) || !std::isfinite(resolution)) {
    error = path + ": not a readable " + kind + " (header: id " + (id.empty() ? "?" : id) +
            ", res " + std::to_string(resolution) + ")";
    return nullptr;
  }
  // OctoMap's data readers recurse on whatever bytes they get: a truncated or crafted file
  // recurses without end. The structure is checked first, without recursion.
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const char* problem = check_octree_data(bytes, binary);
  if (problem) {
    error = path + ": its OcTree data is " + problem;
    return nullptr;
  }
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  std::istringstream data_stream(bytes);
  if (binary)
    tree->readBinaryData(data_stream);
  else
    tree->readData(data_stream);
  if (!data_stream || tree->size() == 0) {
    error = path + ": its OcTree data is truncated or empty";
    return nullptr;
  }
  return tree;
}

bool write_binary_octree(octomap::OcTree& tree, const std::string& path) {
  // As AbstractOccupancyOcTree::writeBinary (maximum likelihood, pruned, the same header),
  // without the lines it prints.
  tree.toMaxLikelihood();
  tree.prune();
  std::ofstream file(path, std::ios::binary);
  file << "# Octomap OcTree binary file\n# (written by dmoc-terrain)\n#\nid OcTree\nsize "
       << tree.size() << "\nres " << tree.getResolution() << "\ndata\n";
  if (tree.getRoot()) tree.writeBinaryNode(file, tree.getRoot());
  file.close();
  return static_cast<bool>(file);
}

// Walks the nodes in OctoMap's pre-order, with an explicit stack: .ot nodes are a float
// log-odds and a byte of child flags; .bt nodes are two bytes of 2-bit child codes (3: the
// child has children, read next). nullptr when the data is whole and at most 16 deep.
const char* check_octree_data(const std::string& bytes, bool binary) {
  constexpr int kMaxDepth = 16;  // OctoMap's tree depth
  const std::size_t node_size = binary ? 2 : sizeof(float) + 1;
  std::size_t position = 0;
  int pending[kMaxDepth + 1];  // children still to read, per open level
  int depth = 0;
  auto read_node = [&]() -> const char* {
    if (position + node_size > bytes.size()) return "truncated";
    int children = 0;
    if (binary) {
      for (int b = 0; b < 2; ++b) {
        const unsigned code = static_cast<unsigned char>(bytes[position + b]);
        for (int i = 0; i < 4; ++i)
          children += ((code >> (2 * i)) & 3u) == 3u ? 1 : 0;
      }
    } else {
      children = __builtin_popcount(static_cast<unsigned char>(bytes[position + sizeof(float)]));
    }
    position += node_size;
    if (children == 0) return nullptr;
    if (depth == kMaxDepth) return "deeper than an OcTree can be";
    pending[depth++] = children;
    return nullptr;
  };
  if (const char* problem = read_node()) return problem;
  while (depth > 0) {
    if (pending[depth - 1] == 0) {
      --depth;
      continue;
    }
    --pending[depth - 1];
    if (const char* problem = read_node()) return problem;
  }
  return nullptr;
}

}  // namespace dmoc::terrain
