// dmoc-dem-scenario: a scenario for a flight over a user's own DEM (ESRI ASCII), from and
// to points given in the DEM's coordinates at an altitude above the ground. Everything that
// would fail later is said first, with its cause: a point off the DEM or inside the
// terrain, a map over the memory budget (estimated before anything is built), a flight too
// long for one plan. tools/dmoc fly runs it, then the plan and the flight.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dmoc/process/process.hpp"
#include "dmoc/terrain/terrain.hpp"

namespace {

constexpr double kSafetyDistance = 0.5;  // d_s of the scenarios written (m)

struct Point {
  double x = 0.0, y = 0.0, z = std::nan("");  // z: NaN = the altitude above the ground
};

bool parse_point(const std::string& text, Point& point) {
  std::vector<double> values;
  if (!dmoc::process::parse_numbers(text, values, 2, 3)) return false;
  point.x = values[0];
  point.y = values[1];
  point.z = values.size() == 3 ? values[2] : std::nan("");
  return true;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "dmoc-dem-scenario: %s\n", message.c_str());
  return 1;
}

struct Options {
  std::string dem, from_text, to_text, output, vehicle;
  double altitude = 10.0, resolution = 0.0, speed_max = 30.0, memory_budget_gb = 2.0;
  double margin = 80.0;
};

// The option table; >= 0: exit with it.
int parse_options(int argc, char** argv, Options& o) {
  dmoc::process::CommandLine command_line(
      "dmoc-dem-scenario",
      "A scenario YAML for a flight over your own DEM (ESRI ASCII): start and goal at an altitude "
      "above the ground, the map, its distance field around the flight, bounds for a full plan.");
  command_line.option("--dem", o.dem, "the DEM (.asc)");
  command_line.option("--from", o.from_text, "start x,y (the DEM's metres) or x,y,z");
  command_line.option("--to", o.to_text, "goal x,y or x,y,z");
  command_line.option("--output", o.output, "the scenario to write (.yaml)");
  command_line.option("--altitude", o.altitude, "above the ground at start and goal (m)", 0.0);
  command_line.option("--resolution", o.resolution,
                      "map voxel (m; 0: the DEM's post spacing, at most 2 d_s = 1 m: heights are "
                      "interpolated between posts)",
                      0.0);
  command_line.option("--speed-max", o.speed_max,
                      "speed bound of the plans (m/s; at most the vehicle's limits.speed_max)", 1.0,
                      60.0);
  command_line.option("--memory-budget", o.memory_budget_gb, "map and field (GB)", 0.01);
  command_line.option("--margin", o.margin,
                      "the distance field's corridor: this far on every side of the line from "
                      "start to goal, for the route (m)",
                      1.0);
  command_line.option("--vehicle", o.vehicle, "vehicle YAML (default: the clone's helicopter)");
  return command_line.parse(argc, argv);
}

// The vehicle file as an absolute path; empty: the clone's (this binary sits in
// build/<config>/tools/ of the clone).
std::string vehicle_path(std::string vehicle) {
  if (vehicle.empty()) {
    std::error_code error;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
    vehicle = (self.parent_path() / "../../../config/vehicle/helicopter.yaml").lexically_normal();
  }
  return std::filesystem::absolute(vehicle).lexically_normal().string();
}

// The flight over the DEM: its extent, heights and the two ends.
struct Flight {
  dmoc::terrain::HeightGrid grid;
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  double lowest = 0.0, highest = 0.0, bottom = 0.0, top = 0.0;
  Point from, to;
};

// The ends on the DEM and clear of the ground (z from --altitude when not given); else why
// not.
std::string place_ends(double altitude, Flight& f) {
  const dmoc::terrain::HeightGrid& grid = f.grid;
  f.x0 = grid.x_center0;
  f.y0 = grid.y_center0;
  f.x1 = f.x0 + (grid.columns - 1) * grid.cellsize;
  f.y1 = f.y0 + (grid.rows - 1) * grid.cellsize;
  char text[512];
  for (const auto& [name, p] : {std::pair<const char*, Point&>{"start", f.from}, {"goal", f.to}}) {
    if (p.x < f.x0 || p.x > f.x1 || p.y < f.y0 || p.y > f.y1) {
      std::snprintf(text, sizeof text,
                    "the %s (%.1f, %.1f) is off the DEM, which spans x [%.1f, %.1f], y [%.1f, "
                    "%.1f]",
                    name, p.x, p.y, f.x0, f.x1, f.y0, f.y1);
      return text;
    }
  }
  f.lowest = *std::min_element(grid.z.begin(), grid.z.end());
  f.highest = *std::max_element(grid.z.begin(), grid.z.end());
  // The vehicle needs its body (0.8 m) and d_s (0.5 m) of clearance, plus room.
  constexpr double kNeeded = 2.0;
  for (const auto& [name, p] : {std::pair<const char*, Point&>{"start", f.from}, {"goal", f.to}}) {
    const double ground = grid.height(p.x, p.y);
    if (std::isnan(p.z)) p.z = ground + altitude;
    if (p.z - ground < kNeeded) {
      std::snprintf(text, sizeof text,
                    "the %s (%.1f, %.1f, %.1f) is %s the terrain: the ground there is at %.1f m, "
                    "and the vehicle needs %.1f m above it (--altitude, or a higher z)",
                    name, p.x, p.y, p.z, p.z < ground ? "inside" : "too close to", ground, kNeeded);
      return text;
    }
  }
  f.top = std::max({f.from.z, f.to.z, f.highest}) + 20.0;
  f.bottom = f.lowest - 2.0;
  return "";
}

// Memory, estimated before anything is built: the shell map (~60 bytes a voxel before
// pruning, a column 2 m deep plus its slope) and the field (~18 bytes a cell while it is
// built) in a corridor turned along the flight, --margin on every side of it, plus the
// guide's coarse field over the whole DEM (4 map voxels, at least 4 m).
struct MemoryEstimate {
  double area, line, margin, height;
  double map_gb(double r) const { return area / (r * r) * (2.0 / r + 3.0) * 60.0 / 1e9; }
  double field_gb(double r) const {
    const double coarse = std::max(4.0, 4.0 * r);
    return ((line + 2.0 * margin) / r * (2.0 * margin) / r * height / r +
            area / (coarse * coarse) * height / coarse) *
           18.0 / 1e9;
  }
  double total_gb(double r) const { return map_gb(r) + field_gb(r); }
};

// Without --resolution: fine enough for d_s, not the post spacing (a map at 10 m posts is
// a staircase of 10 m steps that the exact check sees; heights are bilinear between posts
// at any voxel size), coarsened until the budget holds. Else why not.
std::string choose_resolution(const Flight& f, const MemoryEstimate& m, const Options& o,
                              double& resolution) {
  const bool chosen = o.resolution > 0.0;
  resolution = chosen ? o.resolution : std::min(f.grid.cellsize, 2.0 * kSafetyDistance);
  const double asked = resolution;
  while (!chosen && m.total_gb(resolution) > o.memory_budget_gb && resolution < 16.0 * asked)
    resolution *= 2.0;
  char text[512];
  if (m.total_gb(resolution) > o.memory_budget_gb) {
    std::snprintf(text, sizeof text,
                  "the DEM is too large for the memory budget: %.0f x %.0f m at %.2f m, heights "
                  "%.4g to %.4g m, needs ~%.3g GB for the map and ~%.3g GB for the distance "
                  "field over the flight, over --memory-budget %.2f GB (use a coarser "
                  "--resolution, a smaller --margin, or crop the DEM)",
                  f.x1 - f.x0, f.y1 - f.y0, resolution, f.lowest, f.highest, m.map_gb(resolution),
                  m.field_gb(resolution), o.memory_budget_gb);
    return text;
  }
  if (resolution != asked) {
    std::fprintf(stderr,
                 "dmoc-dem-scenario: at %.2f m the map and field would need ~%.2f GB "
                 "(over --memory-budget %.2f): using %.2f m\n",
                 asked, m.total_gb(asked), o.memory_budget_gb, resolution);
  }
  return "";
}

// One full plan: N knots of at most 0.5 s for 1.25 times the fastest rest-to-rest flight
// at speed_max (tilt 35 deg), N <= 128 (the daemon refines at 2 N); 0 and why when longer.
int knots_for(double distance, double speed_max, std::string& why) {
  const double fastest = distance / speed_max + speed_max / (9.81 * std::tan(0.6109));
  const int N = std::max(32, 16 * static_cast<int>(std::ceil(1.25 * fastest / 0.5 / 16.0)));
  if (N <= 128) return N;
  char text[512];
  std::snprintf(text, sizeof text,
                "the flight is too long for one plan: %.0f m at up to %.0f m/s takes at least "
                "~%.0f s, and a plan has at most 128 knots of at most 0.5 s (raise "
                "--speed-max, or fly it in legs)",
                distance, speed_max, fastest);
  why = text;
  return 0;
}

bool write_scenario(const Options& o, const Flight& f, int N, double resolution,
                    const std::string& vehicle) {
  std::ofstream file(o.output);
  if (!file) return false;
  const Point &from = f.from, &to = f.to;
  const double distance = std::hypot(to.x - from.x, to.y - from.y, to.z - from.z);
  const std::string dem_path = std::filesystem::absolute(o.dem).lexically_normal().string();
  char text[1024];
  std::snprintf(text, sizeof text,
                "# Written by dmoc-dem-scenario: a flight over %s, %.0f m from (%.1f, %.1f) to "
                "(%.1f, %.1f) at %.1f m above the ground.\n",
                dem_path.c_str(), distance, from.x, from.y, to.x, to.y, o.altitude);
  file << text;
  file << "scenario:\n  name: dem_flight\n  vehicle: " << vehicle << "\n";
  std::snprintf(text, sizeof text,
                "  N: %d\n  h: [0.05, 0.5]\n"
                "  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0, w_du: 1.0, w_sideslip: 0.1}\n"
                "  bounds: {tilt_max: 0.6109, speed_max: %.1f}\n"
                "  start:\n    p: [%.3f, %.3f, %.3f]\n    rpy: [0.0, 0.0, 0.0]\n"
                "  goal:\n    p: [%.3f, %.3f, %.3f]\n    orientation: yaw\n    yaw: 0.0\n",
                N, o.speed_max, from.x, from.y, from.z, to.x, to.y, to.z);
  file << text;
  std::snprintf(text, sizeof text,
                "  terrain:\n    asc: %s\n    resolution: %.3f\n    z_range: [%.1f, %.1f]\n"
                "    field_corridor: {from: [%.3f, %.3f], to: [%.3f, %.3f], width: %.1f, "
                "route_resolution: %.1f}\n"
                "    safety_distance: %.2f\n    midpoints: true\n",
                dem_path.c_str(), resolution, f.bottom, f.top, from.x, from.y, to.x, to.y,
                2.0 * o.margin, std::max(4.0, 4.0 * resolution), kSafetyDistance);
  file << text;
  file.close();
  return static_cast<bool>(file);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int code = parse_options(argc, argv, o); code >= 0) return code;
  Flight f;
  if (o.dem.empty() || o.output.empty() || !parse_point(o.from_text, f.from) ||
      !parse_point(o.to_text, f.to))
    return fail("need --dem FILE, --from x,y[,z], --to x,y[,z] and --output FILE");
  const std::string vehicle = vehicle_path(o.vehicle);
  if (!std::filesystem::exists(vehicle)) return fail("no vehicle file " + vehicle);
  const dmoc::terrain::ParseResult parsed = dmoc::terrain::load_esri_ascii(o.dem, f.grid);
  if (!parsed.ok) return fail(parsed.error);
  if (const std::string why = place_ends(o.altitude, f); !why.empty()) return fail(why);
  const double cell = f.grid.cellsize;
  const MemoryEstimate memory{(f.x1 - f.x0 + cell) * (f.y1 - f.y0 + cell),
                              std::hypot(f.to.x - f.from.x, f.to.y - f.from.y), o.margin,
                              f.top - f.bottom};
  double resolution = 0.0;
  if (const std::string why = choose_resolution(f, memory, o, resolution); !why.empty())
    return fail(why);
  const double distance = std::hypot(f.to.x - f.from.x, f.to.y - f.from.y, f.to.z - f.from.z);
  std::string why;
  const int N = knots_for(distance, o.speed_max, why);
  if (N == 0) return fail(why);
  if (!write_scenario(o, f, N, resolution, vehicle)) return fail("cannot write " + o.output);
  std::printf(
      "wrote %s: %.0f m from (%.1f, %.1f, %.1f) to (%.1f, %.1f, %.1f), N = %d; map %.0f x %.0f m "
      "at %.2f m (~%.2f GB), field in a corridor %.0f m wide around the route (~%.2f GB)\n",
      o.output.c_str(), distance, f.from.x, f.from.y, f.from.z, f.to.x, f.to.y, f.to.z, N,
      f.x1 - f.x0, f.y1 - f.y0, resolution, memory.map_gb(resolution), 2.0 * o.margin,
      memory.field_gb(resolution));
  return 0;
}
