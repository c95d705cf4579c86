#include "dmoc/config/fleet_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "dmoc/config/yaml_reader.hpp"

namespace dmoc::config {

namespace {

using namespace yaml;

std::string path_in(const std::string& directory, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(node, key, "expected a path");
  const std::filesystem::path path(node.as<std::string>());
  return path.is_absolute() ? path.string() : (std::filesystem::path(directory) / path).string();
}

double finite(const YAML::Node& node, const std::string& key) {
  const double value = number(node, key);
  if (!std::isfinite(value)) fail(node, key, "must be finite");
  return value;
}

Vector3 point(const YAML::Node& node, const std::string& key) {
  const Vector3 p = vector<3>(node, key);
  if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e5)
    fail(node, key, "expected finite coordinates within 100 km");
  return p;
}

// K vehicles evenly on the circle, facing its centre, each to its antipode; with a seed,
// each start and goal moved by up to `jitter` metres across.
void read_circle(const YAML::Node& c, const FleetSelection& selection, Fleet& fleet) {
  const std::string key = "fleet.circle";
  check_keys(c, key, {"radius", "center", "altitude", "vehicles", "jitter"});
  const double radius = finite(required(c, key, "radius"), key + ".radius");
  const double altitude = finite(required(c, key, "altitude"), key + ".altitude");
  const double jitter = c["jitter"] ? finite(c["jitter"], key + ".jitter") : 0.0;
  Vector3 center(0.0, 0.0, altitude);
  if (c["center"]) {
    const auto xy = vector<2>(c["center"], key + ".center");
    center.head<2>() = xy;
  }
  int count = selection.vehicles;
  if (count == 0) count = static_cast<int>(number(required(c, key, "vehicles"), key + ".vehicles"));
  if (!(radius > 0.0 && radius < 1e4)) fail(c, key + ".radius", "expected 0 < radius < 10 km");
  if (!(jitter >= 0.0 && jitter < 0.5 * radius))
    fail(c, key + ".jitter", "expected 0 <= jitter < radius / 2");
  if (count < 1 || count > kMaxFleetVehicles)
    fail(c, key + ".vehicles", "expected 1 to " + std::to_string(kMaxFleetVehicles) + " vehicles");
  std::mt19937_64 random(selection.seed);
  std::uniform_real_distribution<double> offset(-jitter, jitter);
  const bool jittered = selection.seed != 0 && jitter > 0.0;
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * M_PI * i / count;
    const Vector3 out(std::cos(angle), std::sin(angle), 0.0);
    FleetVehicle v;
    v.id = i + 1;
    v.start = center + radius * out;
    v.yaw = std::atan2(-out.y(), -out.x());
    FleetGoal goal{0.0, center - radius * out, v.yaw};
    if (jittered) {
      v.start += Vector3(offset(random), offset(random), 0.0);
      goal.p += Vector3(offset(random), offset(random), 0.0);
    }
    v.goals.push_back(goal);
    fleet.vehicles.push_back(v);
  }
}

void read_vehicles(const YAML::Node& list, const FleetSelection& selection, Fleet& fleet) {
  const std::string key = "fleet.vehicles";
  if (!list.IsSequence() || list.size() == 0) fail(list, key, "expected a list of vehicles");
  const int listed = static_cast<int>(list.size());
  const int count = selection.vehicles == 0 ? listed : selection.vehicles;
  if (count > listed || listed > kMaxFleetVehicles)
    fail(list, key,
         "lists " + std::to_string(listed) + " vehicles (at most " +
             std::to_string(kMaxFleetVehicles) + "); " + std::to_string(count) + " asked for");
  for (int i = 0; i < count; ++i) {
    const YAML::Node v = list[static_cast<std::size_t>(i)];
    const std::string k = key + "[" + std::to_string(i) + "]";
    check_keys(v, k, {"start", "yaw", "goals"});
    FleetVehicle vehicle;
    vehicle.id = i + 1;
    vehicle.start = point(required(v, k, "start"), k + ".start");
    vehicle.yaw = v["yaw"] ? finite(v["yaw"], k + ".yaw") : 0.0;
    const YAML::Node goals = required(v, k, "goals");
    if (!goals.IsSequence() || goals.size() == 0) fail(goals, k + ".goals", "expected a list");
    double last = 0.0;
    for (std::size_t j = 0; j < goals.size(); ++j) {
      const std::string g = k + ".goals[" + std::to_string(j) + "]";
      check_keys(goals[j], g, {"p", "yaw", "at"});
      FleetGoal goal;
      goal.p = point(required(goals[j], g, "p"), g + ".p");
      goal.yaw = goals[j]["yaw"] ? finite(goals[j]["yaw"], g + ".yaw") : 0.0;
      goal.at = goals[j]["at"] ? finite(goals[j]["at"], g + ".at") : 0.0;
      if (goal.at < last || goal.at > 3600.0)
        fail(goals[j], g + ".at", "goals are sent in order, within an hour");
      last = goal.at;
      vehicle.goals.push_back(goal);
    }
    fleet.vehicles.push_back(vehicle);
  }
}

}  // namespace

LoadResult parse_fleet(const std::string& yaml_text, const std::string& source,
                       const std::string& directory, const FleetSelection& selection,
                       Fleet& fleet) {
  LoadResult result;
  result.error = located_errors(source, [&] {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap() || !root["fleet"]) fail(root, "fleet", "missing required key");
    const YAML::Node f = root["fleet"];
    check_keys(f, "fleet",
               {"name", "scenario", "sim", "circle", "vehicles", "tolerance", "timeout"});
    if (selection.vehicles < 0 || selection.vehicles > kMaxFleetVehicles)
      fail(f, "fleet", "asked for " + std::to_string(selection.vehicles) + " vehicles");
    Fleet out;
    out.name = f["name"] ? f["name"].as<std::string>() : source;
    out.scenario = path_in(directory, required(f, "fleet", "scenario"), "fleet.scenario");
    out.sim = path_in(directory, required(f, "fleet", "sim"), "fleet.sim");
    out.tolerance = number_or(f, "fleet", "tolerance", out.tolerance);
    out.timeout = number_or(f, "fleet", "timeout", out.timeout);
    if (!(out.tolerance > 0.0 && out.tolerance < 100.0))
      fail(f, "fleet.tolerance", "expected 0 to 100 m");
    if (!(out.timeout > 0.0 && out.timeout <= 3600.0))
      fail(f, "fleet.timeout", "expected 0 to 3600 s");
    if ((f["circle"] ? 1 : 0) + (f["vehicles"] ? 1 : 0) != 1)
      fail(f, "fleet", "expected exactly one of circle and vehicles");
    if (f["circle"])
      read_circle(f["circle"], selection, out);
    else
      read_vehicles(f["vehicles"], selection, out);
    fleet = out;
  });
  result.ok = result.error.empty();
  return result;
}

LoadResult load_fleet(const std::string& path, const FleetSelection& selection, Fleet& fleet) {
  std::string text;
  if (!yaml::read_text_file(path, text)) return {false, path + ": cannot open file"};
  return parse_fleet(text, path, std::filesystem::path(path).parent_path().string(), selection,
                     fleet);
}

}  // namespace dmoc::config
