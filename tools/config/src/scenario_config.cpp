#include "dmoc/config/scenario_config.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include "dmoc/config/yaml_reader.hpp"
#include "scenario_terrain.hpp"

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

// The vehicle: a file (relative to the scenario's directory) or a block inline. Its
// shaping weights are the scenario's until scenario.weights names them; its limits are
// the scenario's envelope (read_bounds narrows it).
void read_vehicle(const YAML::Node& vehicle, const std::string& source,
                  const std::string& directory, ProblemDefinition& P) {
  VehicleDefaults defaults;
  if (vehicle.IsScalar()) {
    std::filesystem::path path = vehicle.as<std::string>();
    if (path.is_relative()) path = std::filesystem::path(directory) / path;
    const LoadResult loaded = load_vehicle(path.string(), P.vehicle, &defaults);
    if (!loaded.ok) fail(vehicle, "scenario.vehicle", loaded.error);
  } else {
    YAML::Node wrapper;
    wrapper["vehicle"] = vehicle;
    const LoadResult loaded = parse_vehicle(YAML::Dump(wrapper), source, P.vehicle, &defaults);
    if (!loaded.ok) fail(vehicle, "scenario.vehicle", loaded.error);
  }
  P.weights.w_du = defaults.w_du;
  P.weights.w_sideslip = defaults.w_sideslip;
  P.envelope = defaults.limits;
}

// A scenario bound narrows the vehicle's limit of that quantity to a hard row, which
// then stands in for the envelope term; a bound beyond the vehicle's limit is an error.
void narrow(const YAML::Node& node, const char* key, double bound, double& vehicle_limit) {
  if (!(bound > 0.0)) return;
  if (vehicle_limit > 0.0 && bound > vehicle_limit) {
    fail(node, std::string("scenario.bounds.") + key,
         "exceeds the vehicle's limit " + std::to_string(vehicle_limit) +
             " (vehicle.limits): a scenario may only narrow it");
  }
  vehicle_limit = 0.0;
}

// N, the h range, the cost weights, the end conditions and the transcription.
void read_discretization(const YAML::Node& s, ProblemDefinition& P) {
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
}

// The bounds on every knot: rates, tilt, speed, the ceiling and the horizontal corridor.
void read_bounds(const YAML::Node& s, ProblemDefinition& P) {
  if (const YAML::Node b = s["bounds"]) {
    check_keys(b, "scenario.bounds", {"Omega_max", "tilt_max", "speed_max"});
    P.Omega_max = number_or(b, "scenario.bounds", "Omega_max", 0.0);
    P.speed_max = number_or(b, "scenario.bounds", "speed_max", 0.0);
    P.tilt_max = number_or(b, "scenario.bounds", "tilt_max", 0.0);
    narrow(b, "Omega_max", P.Omega_max, P.envelope.Omega_max);
    narrow(b, "speed_max", P.speed_max, P.envelope.speed_max);
    narrow(b, "tilt_max", P.tilt_max, P.envelope.tilt_max);
  }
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
    read_vehicle(required(s, "scenario", "vehicle"), source, directory, P);
    read_discretization(s, P);
    read_end(required(s, "scenario", "start"), "scenario.start", false, P);
    read_end(required(s, "scenario", "goal"), "scenario.goal", true, P);
    read_bounds(s, P);
    if (const YAML::Node obstacles = s["obstacles"]) read_obstacles(obstacles, P);
    if (const YAML::Node guess = s["initial_guess"]) read_guess(guess, P);
    if (const YAML::Node guide = s["guide"]) read_guide(guide, out);
    if (const YAML::Node terrain_node = s["terrain"])
      detail::read_terrain(terrain_node, directory, options, out);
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

std::string default_map_cache() {
  const char* cache = std::getenv("XDG_CACHE_HOME");
  if (cache && cache[0] == '/') return std::string(cache) + "/dmoc/maps";
  const char* home = std::getenv("HOME");
  if (home && home[0] == '/') return std::string(home) + "/.cache/dmoc/maps";
  return "";
}

}  // namespace dmoc::config
