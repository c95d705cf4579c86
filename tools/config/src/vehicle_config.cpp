#include "dmoc/config/vehicle_config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "dmoc/config/yaml_reader.hpp"

namespace dmoc::config {

namespace {

using namespace dmoc::config::yaml;

Matrix3 inertia(const YAML::Node& node, const std::string& key) {
  if (node.IsSequence() && node.size() == 3 && node[0].IsScalar()) {
    return vector<3>(node, key).asDiagonal();
  }
  if (node.IsSequence() && node.size() == 3) {
    Matrix3 I;
    for (std::size_t r = 0; r < 3; ++r)
      I.row(static_cast<Eigen::Index>(r)) =
          vector<3>(node[r], key + "[" + std::to_string(r) + "]").transpose();
    return I;
  }
  fail(node, key, "expected the diagonal [I1, I2, I3] or three rows of three numbers");
}

void read_body(const YAML::Node& body, BodyGeometry& geometry) {
  check_keys(body, "vehicle.body", {"spheres", "hull"});
  geometry = BodyGeometry{};
  if (const YAML::Node spheres = body["spheres"]) {
    if (!spheres.IsSequence()) fail(spheres, "vehicle.body.spheres", "expected a list");
    if (spheres.size() > static_cast<std::size_t>(kMaxBodySpheres)) {
      fail(spheres, "vehicle.body.spheres", "at most " + std::to_string(kMaxBodySpheres));
    }
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      const std::string key = "vehicle.body.spheres[" + std::to_string(i) + "]";
      check_keys(spheres[i], key, {"center", "radius"});
      BodySphere& sphere = geometry.spheres[i];
      sphere.center = vector<3>(required(spheres[i], key, "center"), key + ".center");
      sphere.radius = number(required(spheres[i], key, "radius"), key + ".radius");
      if (!(sphere.radius >= 0.0)) fail(spheres[i], key + ".radius", "must be >= 0");
    }
    geometry.sphere_count = static_cast<int>(spheres.size());
  }
  if (const YAML::Node hull = body["hull"]) {
    if (!hull.IsSequence()) fail(hull, "vehicle.body.hull", "expected a list of points");
    if (hull.size() > static_cast<std::size_t>(kMaxHullVertices)) {
      fail(hull, "vehicle.body.hull", "at most " + std::to_string(kMaxHullVertices));
    }
    for (std::size_t i = 0; i < hull.size(); ++i) {
      geometry.hull_vertices[i] =
          vector<3>(hull[i], "vehicle.body.hull[" + std::to_string(i) + "]");
    }
    geometry.hull_vertex_count = static_cast<int>(hull.size());
  }
}

// vehicle.limits and vehicle.shaping: what every scenario flying this vehicle inherits.
void read_defaults(const YAML::Node& v, VehicleDefaults& defaults) {
  defaults = VehicleDefaults{};
  if (const YAML::Node limits = v["limits"]) {
    check_keys(limits, "vehicle.limits", {"tilt_max", "speed_max", "Omega_max"});
    planner::FlightEnvelope& e = defaults.limits;
    e.tilt_max = number_or(limits, "vehicle.limits", "tilt_max", 0.0);
    e.speed_max = number_or(limits, "vehicle.limits", "speed_max", 0.0);
    e.Omega_max = number_or(limits, "vehicle.limits", "Omega_max", 0.0);
    if (!(e.tilt_max >= 0.0 && e.tilt_max < 0.5 * M_PI))
      fail(limits, "vehicle.limits.tilt_max", "must be in [0, pi/2) rad (0: none)");
    if (!(e.speed_max >= 0.0 && e.Omega_max >= 0.0))
      fail(limits, "vehicle.limits", "speed_max and Omega_max must be >= 0 (0: none)");
  }
  if (const YAML::Node shaping = v["shaping"]) {
    check_keys(shaping, "vehicle.shaping", {"w_du", "w_sideslip"});
    defaults.w_du = number_or(shaping, "vehicle.shaping", "w_du", 0.0);
    defaults.w_sideslip = number_or(shaping, "vehicle.shaping", "w_sideslip", 0.0);
    if (!(defaults.w_du >= 0.0 && defaults.w_sideslip >= 0.0))
      fail(shaping, "vehicle.shaping", "weights must be >= 0");
  }
}

}  // namespace

LoadResult parse_vehicle(const std::string& yaml_text, const std::string& source,
                         HelicopterParameters& parameters, VehicleDefaults* defaults) {
  LoadResult result;
  result.error = yaml::located_errors(source, [&] {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap() || !root["vehicle"]) fail(root, "vehicle", "missing required key");
    const YAML::Node v = root["vehicle"];
    check_keys(v, "vehicle",
               {"name", "mass", "inertia", "d_t", "d_r", "gravity", "bounds", "body", "limits",
                "shaping"});
    HelicopterParameters q;
    q.m = number(required(v, "vehicle", "mass"), "vehicle.mass");
    q.inertia = inertia(required(v, "vehicle", "inertia"), "vehicle.inertia");
    q.d_t = number(required(v, "vehicle", "d_t"), "vehicle.d_t");
    q.d_r = number(required(v, "vehicle", "d_r"), "vehicle.d_r");
    q.g = number_or(v, "vehicle", "gravity", 9.8);
    if (const YAML::Node b = v["bounds"]) {
      check_keys(b, "vehicle.bounds", {"u_c", "u_psi_max", "alpha_p_max", "alpha_r_max"});
      if (const YAML::Node u_c = b["u_c"]) {
        const Vector2 range = vector<2>(u_c, "vehicle.bounds.u_c");
        q.bounds.u_c_min = range[0];
        q.bounds.u_c_max = range[1];
      } else {
        q.bounds.u_c_min = 0.0;
        q.bounds.u_c_max = 4.0 * q.m * q.g;
      }
      q.bounds.u_psi_max = number_or(b, "vehicle.bounds", "u_psi_max", q.bounds.u_psi_max);
      q.bounds.alpha_p_max = number_or(b, "vehicle.bounds", "alpha_p_max", q.bounds.alpha_p_max);
      q.bounds.alpha_r_max = number_or(b, "vehicle.bounds", "alpha_r_max", q.bounds.alpha_r_max);
    }
    if (const YAML::Node body = v["body"]) read_body(body, q.body);
    if (validate(q) != Status::ok) {
      fail(v, "vehicle",
           "parameters are not physical (mass > 0, inertia symmetric positive "
           "definite, lengths and bounds >= 0, u_c min <= max)");
    }
    VehicleDefaults read;
    read_defaults(v, read);
    parameters = q;
    if (defaults) *defaults = read;
  });
  result.ok = result.error.empty();
  return result;
}

LoadResult load_vehicle(const std::string& path, HelicopterParameters& parameters,
                        VehicleDefaults* defaults) {
  std::string text;
  if (!yaml::read_text_file(path, text)) return {false, path + ": cannot open file"};
  return parse_vehicle(text, path, parameters, defaults);
}

}  // namespace dmoc::config
