#include "dmoc/config/sim_config.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/config/yaml_reader.hpp"

namespace dmoc::config {

namespace {

using namespace yaml;

// The tracking controller's gains and limits, each >= 0.
void read_gains(const YAML::Node& g, sim::TrackingGains& gains) {
  check_keys(g, "simulator.gains",
             {"position", "velocity", "position_integral", "integral_limit", "max_speed_correction",
              "max_acceleration", "attitude", "rate"});
  gains.position = number_or(g, "simulator.gains", "position", gains.position);
  gains.velocity = number_or(g, "simulator.gains", "velocity", gains.velocity);
  gains.position_integral =
      number_or(g, "simulator.gains", "position_integral", gains.position_integral);
  gains.integral_limit = number_or(g, "simulator.gains", "integral_limit", gains.integral_limit);
  gains.max_speed_correction =
      number_or(g, "simulator.gains", "max_speed_correction", gains.max_speed_correction);
  gains.max_acceleration =
      number_or(g, "simulator.gains", "max_acceleration", gains.max_acceleration);
  gains.attitude = number_or(g, "simulator.gains", "attitude", gains.attitude);
  gains.rate = number_or(g, "simulator.gains", "rate", gains.rate);
  if (!(gains.position >= 0 && gains.velocity >= 0 && gains.position_integral >= 0 &&
        gains.integral_limit >= 0 && gains.max_speed_correction >= 0 &&
        gains.max_acceleration >= 0 && gains.attitude >= 0 && gains.rate >= 0)) {
    fail(g, "simulator.gains", "gains must be >= 0");
  }
}

// Wind and model error: what the simulated vehicle adds to the planner's model.
void read_disturbances(const YAML::Node& s, sim::SimulatorOptions& options) {
  if (const YAML::Node w = s["wind"]) {
    check_keys(w, "simulator.wind", {"steady", "gust_amplitude", "gust_period", "drag", "seed"});
    if (w["steady"]) options.wind.steady = vector<3>(w["steady"], "simulator.wind.steady");
    options.wind.gust_amplitude = number_or(w, "simulator.wind", "gust_amplitude", 0.0);
    options.wind.gust_period = number_or(w, "simulator.wind", "gust_period", 4.0);
    options.wind.drag = number_or(w, "simulator.wind", "drag", 0.0);
    options.wind.seed = static_cast<unsigned>(number_or(w, "simulator.wind", "seed", 1));
  }
  if (const YAML::Node m = s["mismatch"]) {
    check_keys(m, "simulator.mismatch", {"mass_scale", "inertia_scale"});
    options.mass_scale = number_or(m, "simulator.mismatch", "mass_scale", 1.0);
    options.inertia_scale = number_or(m, "simulator.mismatch", "inertia_scale", 1.0);
  }
}

}  // namespace

LoadResult load_simulator(const std::string& path, HelicopterParameters& vehicle,
                          sim::SimulatorOptions& options, ContinuousState& initial) {
  using namespace yaml;
  LoadResult result;
  std::string text;
  if (!read_text_file(path, text)) {
    result.error = path + ": cannot open file";
    return result;
  }
  result.error = yaml::located_errors(path, [&] {
    const YAML::Node root = YAML::Load(text);
    const YAML::Node s = root["simulator"];
    if (!s) fail(root, "simulator", "missing required key");
    check_keys(s, "simulator",
               {"vehicle", "dt", "publish_hz", "control", "hold_after", "plan_timeout", "braking",
                "max_plan_lead", "gains", "initial", "wind", "mismatch"});
    std::filesystem::path vehicle_path = required(s, "simulator", "vehicle").as<std::string>();
    if (vehicle_path.is_relative())
      vehicle_path = std::filesystem::path(path).parent_path() / vehicle_path;
    const LoadResult loaded = load_vehicle(vehicle_path.string(), vehicle);
    if (!loaded.ok) fail(s["vehicle"], "simulator.vehicle", loaded.error);
    options.dt = number_or(s, "simulator", "dt", options.dt);
    options.publish_period = 1.0 / number_or(s, "simulator", "publish_hz", 100.0);
    options.hold_after = number_or(s, "simulator", "hold_after", options.hold_after);
    if (!(options.hold_after >= 0.0)) fail(s["hold_after"], "simulator.hold_after", "must be >= 0");
    options.plan_timeout = number_or(s, "simulator", "plan_timeout", options.plan_timeout);
    if (!(options.plan_timeout >= 0.0))
      fail(s["plan_timeout"], "simulator.plan_timeout", "must be >= 0");
    options.braking = number_or(s, "simulator", "braking", options.braking);
    if (!(options.braking > 0.0)) fail(s["braking"], "simulator.braking", "must be > 0");
    options.max_plan_lead = number_or(s, "simulator", "max_plan_lead", options.max_plan_lead);
    if (!(options.max_plan_lead >= 0.0))
      fail(s["max_plan_lead"], "simulator.max_plan_lead", "must be >= 0");
    if (const YAML::Node c = s["control"]) {
      if (!sim::parse_vehicle_control(c.as<std::string>(), options.control)) {
        fail(c, "simulator.control", "must be tracking or open_loop");
      }
    }
    if (const YAML::Node g = s["gains"]) read_gains(g, options.gains);
    if (!(options.dt > 0.0 && options.publish_period >= options.dt)) {
      fail(s, "simulator", "need dt > 0 and publish_hz <= 1/dt");
    }
    if (const YAML::Node i = s["initial"]) {
      check_keys(i, "simulator.initial", {"p", "rpy"});
      if (i["p"]) initial.p = vector<3>(i["p"], "simulator.initial.p");
      if (i["rpy"]) initial.R = rotation_from_rpy(vector<3>(i["rpy"], "simulator.initial.rpy"));
    }
    read_disturbances(s, options);
  });
  result.ok = result.error.empty();
  return result;
}

}  // namespace dmoc::config
