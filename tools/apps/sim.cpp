// dmoc-sim: the simulated vehicle process. Subscribes to plans, tracks them with its
// onboard controller (or flies their controls open loop), holds position when plans stop,
// integrates the continuous helicopter at 1 kHz and publishes state at 100 Hz; real time,
// or lockstep (advances only on sim_step_t messages).
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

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
  double duration = 0.0;      // 0: until stopped
  std::string control;        // overrides the config's simulator.control when set
  std::string scenario;       // the vehicle starts at its start when set
  std::vector<double> start;  // x, y, z [, yaw]: or here, at rest and level
};

// Plans and lockstep steps from the bus: a plan is decoded into a reserved message (no
// allocation) and checked; one the simulator refuses (it starts too late) is reported.
class Inputs {
 public:
  explicit Inputs(sim::Simulator& simulator) : simulator_(simulator) {
    messages::reserve(plan_message_);
  }
  void plan(const std::uint8_t* data, int size) {
    plan_t& plan = plan_message_;
    messages::Check reason;
    if (!messages::decode(data, size, plan, reason) || !(reason = messages::check(plan)).empty()) {
      std::fprintf(stderr, "dmoc-sim: rejected plan: %s\n", reason.c_str());
      return;
    }
    if (!simulator_.set_plan(plan)) {
      std::fprintf(stderr,
                   "dmoc-sim: rejected plan %lld: it starts %.3g s after the vehicle's clock\n",
                   static_cast<long long>(plan.plan_id),
                   1e-6 * static_cast<double>(plan.start_utime - simulator_.utime()));
    }
  }
  void step(const std::uint8_t* data, int size) {
    sim_step_t message;
    if (message.decode(data, 0, size) < 0 || message.steps < 0 || message.steps > 1000000) {
      std::fprintf(stderr, "dmoc-sim: rejected step message\n");
      return;
    }
    pending += message.steps;
  }
  long pending = 0;  // lockstep: steps asked for and not yet taken

 private:
  sim::Simulator& simulator_;
  plan_t plan_message_;
};

// The vehicle's mode, said once each time it changes.
class ModeReport {
 public:
  explicit ModeReport(const sim::Simulator& simulator)
      : simulator_(simulator), reported_(simulator.mode()) {}
  void operator()() {
    if (simulator_.mode() == reported_) return;
    reported_ = simulator_.mode();
    const Vector3& hold = simulator_.hold_position();
    switch (reported_) {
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
  }

 private:
  const sim::Simulator& simulator_;
  std::int8_t reported_;
};

// The simulator, its configuration and where it starts (a scenario's start when given);
// -1 to go on, else the exit code.
int load(const Options& options, HelicopterParameters& vehicle, sim::SimulatorOptions& sim_options,
         ContinuousState& initial) {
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
  if (!options.start.empty()) {
    initial = ContinuousState{};
    initial.p = Vector3(options.start[0], options.start[1], options.start[2]);
    const double yaw = options.start.size() > 3 ? options.start[3] : 0.0;
    initial.R = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
  }
  if (!options.control.empty() &&
      !sim::parse_vehicle_control(options.control, sim_options.control)) {
    std::fprintf(stderr, "dmoc-sim: --control must be tracking or open_loop, not '%s'\n",
                 options.control.c_str());
    return 2;
  }
  return -1;
}

// Steps until stopped (or --duration): in lockstep as many as sim_step_t messages ask, state
// after each batch; in real time at dt, state every publish period. 1 if integration fails.
int fly(const Options& options, const sim::SimulatorOptions& sim_options, messages::SafeBus& bus,
        sim::Simulator& simulator, Inputs& inputs) {
  vehicle_state_t state_message{};
  auto publish_state = [&] {
    simulator.state_message(state_message);
    bus.publish(options.channels.state, &state_message);
  };
  ModeReport report_mode(simulator);
  const int publish_every =
      std::max(1, static_cast<int>(std::lround(sim_options.publish_period / sim_options.dt)));
  long steps = 0;
  auto step = [&] {
    if (!simulator.step()) {
      std::fprintf(stderr, "dmoc-sim: integration failed; stopping\n");
      return false;
    }
    ++steps;
    report_mode();
    return true;
  };
  publish_state();
  const auto wall_start = std::chrono::steady_clock::now();
  while (!process::stop_requested()) {
    if (options.duration > 0.0 && steps * sim_options.dt >= options.duration) break;
    if (options.lockstep) {
      if (inputs.pending == 0) {
        bus.handle_timeout(100, 1);
        continue;
      }
      for (; inputs.pending > 0 && !process::stop_requested(); --inputs.pending)
        if (!step()) return 1;
      publish_state();
      continue;
    }
    while (bus.handle_timeout(0, 1) > 0) {
    }
    if (!step()) return 1;
    if (steps % publish_every == 0) publish_state();
    std::this_thread::sleep_until(wall_start + std::chrono::microseconds(static_cast<std::int64_t>(
                                                   steps * sim_options.dt * 1e6)));
  }
  std::fprintf(stderr, "dmoc-sim: stopped after %.3f s simulated\n", steps * sim_options.dt);
  return 0;
}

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
  command_line.numbers("--start", options.start,
                       "x,y,z[,yaw]: start here, at rest and level (a fleet's vehicle)", 3, 4);
  command_line.channels(options.channels,
                        process::uses_state | process::uses_plan | process::uses_sim_step);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  HelicopterParameters vehicle;
  sim::SimulatorOptions sim_options;
  ContinuousState initial;
  if (const int code = load(options, vehicle, sim_options, initial); code >= 0) return code;
  messages::SafeBus bus(options.url);  // dmoc's checked receive path for udpm
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-sim: cannot open LCM at '%s'\n", options.url.c_str());
    return 1;
  }
  process::install_stop_handler();
  const std::int64_t start = options.lockstep ? 1000000 : process::wall_utime();
  sim::Simulator simulator(vehicle, sim_options, initial, start);
  Inputs inputs(simulator);
  bus.subscribe(options.channels.plan,
                [&inputs](const std::uint8_t* data, int size) { inputs.plan(data, size); });
  if (options.lockstep) {
    bus.subscribe(options.channels.sim_step,
                  [&inputs](const std::uint8_t* data, int size) { inputs.step(data, size); });
  }
  return fly(options, sim_options, bus, simulator, inputs);
}
