// dmoc-sim: the simulated vehicle process. Subscribes to plans, tracks them with its
// onboard controller (or flies their controls open loop), holds position when plans stop,
// integrates the continuous helicopter at 1 kHz and publishes state at 100 Hz; real time,
// or lockstep (advances only on sim_step_t messages).
#include <yaml-cpp/yaml.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "dmoc/sim_step_t.hpp"
#include "safe_bus.hpp"
#include "scenario_config.hpp"
#include "simulator.hpp"
#include "yaml_reader.hpp"

namespace {

volatile std::sig_atomic_t stop = 0;
void on_signal(int) {
  stop = 1;
}

using namespace dmoc;

struct Options {
  std::string config = "config/sim/default.yaml";
  std::string url;
  std::string state_channel = "DMOC_STATE", plan_channel = "DMOC_PLAN",
              step_channel = "DMOC_SIM_STEP";
  bool lockstep = false;
  double duration = 0.0;  // 0: until stopped
  std::string control;    // overrides the config's simulator.control when set
};

bool load(const std::string& path, HelicopterParameters& vehicle, sim::SimulatorOptions& options,
          ContinuousState& initial, std::string& error) {
  using namespace config::yaml;
  std::string text;
  if (!read_text_file(path, text)) {
    error = path + ": cannot open file";
    return false;
  }
  try {
    const YAML::Node root = YAML::Load(text);
    const YAML::Node s = root["simulator"];
    if (!s) fail(root, "simulator", "missing required key");
    check_keys(s, "simulator",
               {"vehicle", "dt", "publish_hz", "control", "hold_after", "gains", "initial", "wind",
                "mismatch"});
    std::filesystem::path vehicle_path = required(s, "simulator", "vehicle").as<std::string>();
    if (vehicle_path.is_relative())
      vehicle_path = std::filesystem::path(path).parent_path() / vehicle_path;
    const config::LoadResult loaded = config::load_vehicle(vehicle_path.string(), vehicle);
    if (!loaded.ok) fail(s["vehicle"], "simulator.vehicle", loaded.error);
    options.dt = number_or(s, "simulator", "dt", options.dt);
    options.publish_period = 1.0 / number_or(s, "simulator", "publish_hz", 100.0);
    options.hold_after = number_or(s, "simulator", "hold_after", options.hold_after);
    if (!(options.hold_after >= 0.0)) fail(s["hold_after"], "simulator.hold_after", "must be >= 0");
    if (const YAML::Node c = s["control"]) {
      if (!sim::parse_vehicle_control(c.as<std::string>(), options.control)) {
        fail(c, "simulator.control", "must be tracking or open_loop");
      }
    }
    if (const YAML::Node g = s["gains"]) {
      check_keys(g, "simulator.gains",
                 {"position", "velocity", "position_integral", "integral_limit",
                  "max_speed_correction", "max_acceleration", "attitude", "rate"});
      sim::TrackingGains& gains = options.gains;
      gains.position = number_or(g, "simulator.gains", "position", gains.position);
      gains.velocity = number_or(g, "simulator.gains", "velocity", gains.velocity);
      gains.position_integral =
          number_or(g, "simulator.gains", "position_integral", gains.position_integral);
      gains.integral_limit =
          number_or(g, "simulator.gains", "integral_limit", gains.integral_limit);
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
    if (!(options.dt > 0.0 && options.publish_period >= options.dt)) {
      fail(s, "simulator", "need dt > 0 and publish_hz <= 1/dt");
    }
    if (const YAML::Node i = s["initial"]) {
      check_keys(i, "simulator.initial", {"p", "rpy"});
      if (i["p"]) initial.p = vector<3>(i["p"], "simulator.initial.p");
      if (i["rpy"])
        initial.R = config::rotation_from_rpy(vector<3>(i["rpy"], "simulator.initial.rpy"));
    }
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
  } catch (const ConfigError& e) {
    error = path + ":" + e.message;
    return false;
  } catch (const YAML::Exception& e) {
    error = path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg;
    return false;
  }
  return true;
}

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--config" && has_value)
      options.config = argv[++i];
    else if (arg == "--lcm-url" && has_value)
      options.url = argv[++i];
    else if (arg == "--state-channel" && has_value)
      options.state_channel = argv[++i];
    else if (arg == "--plan-channel" && has_value)
      options.plan_channel = argv[++i];
    else if (arg == "--step-channel" && has_value)
      options.step_channel = argv[++i];
    else if (arg == "--lockstep")
      options.lockstep = true;
    else if (arg == "--duration" && has_value)
      options.duration = std::atof(argv[++i]);
    else if (arg == "--control" && has_value)
      options.control = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: dmoc-sim [--config FILE] [--lcm-url URL] [--lockstep] [--duration s]\n"
                   "                [--control tracking|open_loop]\n"
                   "                [--state-channel C] [--plan-channel C] [--step-channel C]\n");
      return 2;
    }
  }
  HelicopterParameters vehicle;
  sim::SimulatorOptions sim_options;
  ContinuousState initial;
  std::string error;
  if (!load(options.config, vehicle, sim_options, initial, error)) {
    std::fprintf(stderr, "dmoc-sim: %s\n", error.c_str());
    return 2;
  }
  if (!options.control.empty() &&
      !sim::parse_vehicle_control(options.control, sim_options.control)) {
    std::fprintf(stderr, "dmoc-sim: --control must be tracking or open_loop, not '%s'\n",
                 options.control.c_str());
    return 2;
  }
  dmoc::messages::SafeBus bus(options.url);  // dmoc's checked receive path for udpm
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-sim: cannot open LCM at '%s'\n", options.url.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const std::int64_t start = options.lockstep ? 1000000 : now_us();
  sim::Simulator simulator(vehicle, sim_options, initial, start);
  vehicle_state_t state_message{};
  auto publish_state = [&] {
    simulator.state_message(state_message);
    bus.publish(options.state_channel, &state_message);
  };
  std::int8_t reported_mode = simulator.mode();
  auto report_hover = [&] {
    if (simulator.mode() == reported_mode) return;
    reported_mode = simulator.mode();
    const Vector3& hold = simulator.hold_position();
    switch (reported_mode) {
      case vehicle_state_t::MODE_TRACKING:
        std::fprintf(stderr, "dmoc-sim: tracking the plan\n");
        break;
      case vehicle_state_t::MODE_HOLDING:
        std::fprintf(stderr, "dmoc-sim: no fresh plan: holding (%.2f, %.2f, %.2f)\n", hold.x(),
                     hold.y(), hold.z());
        break;
      case vehicle_state_t::MODE_OPEN_LOOP:
        std::fprintf(stderr, "dmoc-sim: flying the plan open loop\n");
        break;
      default:
        std::fprintf(stderr, "dmoc-sim: no fresh plan: holding hover thrust (open loop)\n");
    }
  };
  class Handler {
   public:
    explicit Handler(sim::Simulator& s) : simulator(s) { dmoc::messages::reserve(plan_message); }
    void plan(const ::lcm::ReceiveBuffer* buffer, const std::string&) {
      plan_t& plan = plan_message;  // reused: decoding allocates nothing
      dmoc::messages::Check reason;
      if (!dmoc::messages::decode(buffer->data, static_cast<int>(buffer->data_size), plan,
                                  reason) ||
          !(reason = dmoc::messages::check(plan)).empty()) {
        std::fprintf(stderr, "dmoc-sim: rejected plan: %s\n", reason.c_str());
        return;
      }
      simulator.set_plan(plan);
    }
    void step(const ::lcm::ReceiveBuffer* buffer, const std::string&) {
      sim_step_t message;
      if (message.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) < 0 ||
          message.steps < 0 || message.steps > 1000000) {
        std::fprintf(stderr, "dmoc-sim: rejected step message\n");
        return;
      }
      pending += message.steps;
    }
    sim::Simulator& simulator;
    plan_t plan_message;
    long pending = 0;
  } handler(simulator);
  auto forward =
      [&handler](void (Handler::*method)(const ::lcm::ReceiveBuffer*, const std::string&)) {
        return [&handler, method](const std::uint8_t* data, int size) {
          ::lcm::ReceiveBuffer buffer{const_cast<std::uint8_t*>(data),
                                      static_cast<std::uint32_t>(size), 0};
          (handler.*method)(&buffer, std::string());
        };
      };
  bus.subscribe(options.plan_channel, forward(&Handler::plan));
  if (options.lockstep) bus.subscribe(options.step_channel, forward(&Handler::step));

  const int publish_every =
      std::max(1, static_cast<int>(std::lround(sim_options.publish_period / sim_options.dt)));
  long steps = 0;
  publish_state();
  const auto wall_start = std::chrono::steady_clock::now();
  while (!stop) {
    if (options.duration > 0.0 && steps * sim_options.dt >= options.duration) break;
    if (options.lockstep) {
      if (handler.pending == 0) {
        bus.handle_timeout(100, 1);
        continue;
      }
      while (handler.pending > 0 && !stop) {
        if (!simulator.step()) {
          std::fprintf(stderr, "dmoc-sim: integration failed; stopping\n");
          return 1;
        }
        --handler.pending;
        ++steps;
        report_hover();
      }
      publish_state();
      continue;
    }
    while (bus.handle_timeout(0, 1) > 0) {
    }
    if (!simulator.step()) {
      std::fprintf(stderr, "dmoc-sim: integration failed; stopping\n");
      return 1;
    }
    ++steps;
    report_hover();
    if (steps % publish_every == 0) publish_state();
    std::this_thread::sleep_until(wall_start + std::chrono::microseconds(static_cast<std::int64_t>(
                                                   steps * sim_options.dt * 1e6)));
  }
  std::fprintf(stderr, "dmoc-sim: stopped after %.3f s simulated\n", steps * sim_options.dt);
  return 0;
}
