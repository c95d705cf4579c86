// dmoc-sim: the simulated vehicle process. Subscribes to plans, tracks them with its
// onboard controller (or flies their controls open loop), holds position when plans stop,
// integrates the continuous helicopter at 1 kHz and publishes state at 100 Hz; real time,
// or lockstep (advances only on sim_step_t messages).
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/config/sim_config.hpp"
#include "dmoc/messages/safe_bus.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/sim/simulator.hpp"
#include "dmoc/sim_step_t.hpp"

namespace {

using namespace dmoc;

struct Options {
  std::string config = "config/sim/default.yaml";
  std::string url;
  process::Channels channels;
  bool lockstep = false;
  double duration = 0.0;  // 0: until stopped
  std::string control;    // overrides the config's simulator.control when set
  std::string scenario;   // the vehicle starts at its start when set
};

}  // namespace

int main(int argc, char** argv) {
  Options options;
  process::CommandLine command_line(
      "dmoc-sim", "The simulated vehicle: tracks plans at 1 kHz, publishes state at 100 Hz.");
  command_line.option("--config", options.config, "simulator YAML");
  command_line.bus(options.url);
  command_line.flag("--lockstep", options.lockstep, "advance only on sim_step_t messages");
  command_line.option("--duration", options.duration, "simulated seconds (0: until stopped)", 0.0);
  command_line.choice("--control", options.control, {"tracking", "open_loop"},
                      "override simulator.control");
  command_line.option("--scenario", options.scenario,
                      "start the vehicle at this scenario's start (position, attitude, "
                      "velocities) instead of simulator.initial");
  command_line.channels(options.channels,
                        process::uses_state | process::uses_plan | process::uses_sim_step);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  HelicopterParameters vehicle;
  sim::SimulatorOptions sim_options;
  ContinuousState initial;
  const config::LoadResult loaded =
      config::load_simulator(options.config, vehicle, sim_options, initial);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-sim: %s\n", loaded.error.c_str());
    return 2;
  }
  if (!options.scenario.empty()) {
    const config::LoadResult start = config::load_scenario_start(options.scenario, initial);
    if (!start.ok) {
      std::fprintf(stderr, "dmoc-sim: %s\n", start.error.c_str());
      return 2;
    }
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
  process::install_stop_handler();

  const std::int64_t start = options.lockstep ? 1000000 : process::wall_utime();
  sim::Simulator simulator(vehicle, sim_options, initial, start);
  vehicle_state_t state_message{};
  auto publish_state = [&] {
    simulator.state_message(state_message);
    bus.publish(options.channels.state, &state_message);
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
      if (!simulator.set_plan(plan)) {
        std::fprintf(stderr,
                     "dmoc-sim: rejected plan %lld: it starts %.3g s after the vehicle's clock\n",
                     static_cast<long long>(plan.plan_id),
                     1e-6 * static_cast<double>(plan.start_utime - simulator.utime()));
      }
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
  bus.subscribe(options.channels.plan, forward(&Handler::plan));
  if (options.lockstep) bus.subscribe(options.channels.sim_step, forward(&Handler::step));

  const int publish_every =
      std::max(1, static_cast<int>(std::lround(sim_options.publish_period / sim_options.dt)));
  long steps = 0;
  publish_state();
  const auto wall_start = std::chrono::steady_clock::now();
  while (!process::stop_requested()) {
    if (options.duration > 0.0 && steps * sim_options.dt >= options.duration) break;
    if (options.lockstep) {
      if (handler.pending == 0) {
        bus.handle_timeout(100, 1);
        continue;
      }
      while (handler.pending > 0 && !process::stop_requested()) {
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
