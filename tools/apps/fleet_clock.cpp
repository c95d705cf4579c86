// dmoc-fleet-clock: the lockstep clock of a fleet across processes, its one coordinator.
// It advances every simulator at once (sim_step_t on the fleet's DMOC_SIM_STEP, 10 ms at
// a time), waits for every vehicle's state, and at each vehicle's planner cycle for that
// cycle's plan, so that the fleet flies as if every planner took no time. Runs until
// stopped (SIGINT, SIGTERM) or --duration simulated seconds. Exit 1 when a vehicle stops
// answering (a simulator that does not step, a planner without a plan for 120 s).
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/messages/messages.hpp"
#include "dmoc/messages/safe_bus.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/sim_step_t.hpp"

namespace {

using namespace dmoc;

struct Vehicle {
  int id = 0;
  std::int64_t state_utime = 0, plan_utime = 0, next_cycle = 0;
};

class Clock {
 public:
  Clock(messages::SafeBus& bus, const std::vector<int>& ids, int step_ms, double rate)
      : bus_(bus), step_ms_(step_ms), period_(static_cast<std::int64_t>(1e6 / rate + 0.5)) {
    for (int id : ids)
      vehicles_.push_back({id});
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      bus.subscribe(
          process::vehicle_channel(process::channel::state, ids[i]),
          [this, i](const std::uint8_t* data, int size) {
            vehicle_state_t m;
            messages::Check why;
            if (messages::decode(data, size, m, why) && m.utime > vehicles_[i].state_utime)
              vehicles_[i].state_utime = m.utime;
          });
      bus.subscribe(process::vehicle_channel(process::channel::plan, ids[i]),
                    [this, i](const std::uint8_t* data, int size) {
                      plan_t m;
                      messages::Check why;
                      if (messages::decode(data, size, m, why) && m.utime > vehicles_[i].plan_utime)
                        vehicles_[i].plan_utime = m.utime;
                    });
    }
  }

  // One step of every simulator; then each planner's plan where its cycle came.
  bool step() {
    // Every simulator publishes its state when it starts: none is stepped before all are.
    for (Vehicle& v : vehicles_)
      if (!wait([&] { return v.state_utime > 0; }, 60.0)) {
        std::fprintf(stderr, "dmoc-fleet-clock: no state from vehicle %d\n", v.id);
        return false;
      }
    std::int64_t before = 0;
    for (const Vehicle& v : vehicles_)
      before = std::max(before, v.state_utime);
    sim_step_t message{};
    message.utime = before;
    message.steps = step_ms_;
    bus_.publish(process::channel::sim_step, &message);
    for (Vehicle& v : vehicles_) {
      if (!wait([&] { return v.state_utime > before; }, 10.0)) {
        std::fprintf(stderr, "dmoc-fleet-clock: vehicle %d's simulator did not step\n", v.id);
        return false;
      }
    }
    for (Vehicle& v : vehicles_) {
      if (v.next_cycle == 0) {
        // Its first plan tells where its planner's schedule starts.
        if (!wait([&] { return v.plan_utime > 0; }, 120.0)) return no_plan(v);
        v.next_cycle = v.plan_utime + period_;
      }
      if (v.state_utime < v.next_cycle) continue;
      const std::int64_t cycle = v.next_cycle;
      if (!wait([&] { return v.plan_utime >= cycle; }, 120.0)) return no_plan(v);
      v.next_cycle = v.plan_utime + period_;
    }
    return true;
  }

  double seconds() const {
    return vehicles_.empty() ? 0.0 : 1e-6 * static_cast<double>(vehicles_[0].state_utime);
  }

 private:
  template <class Done>
  bool wait(Done done, double seconds) {
    const double until = process::monotonic_seconds() + seconds;
    while (!done()) {
      if (process::stop_requested() || process::monotonic_seconds() > until) return false;
      bus_.handle_timeout(10);
    }
    return true;
  }
  bool no_plan(const Vehicle& v) {
    if (!process::stop_requested())
      std::fprintf(stderr, "dmoc-fleet-clock: no plan from vehicle %d's planner\n", v.id);
    return false;
  }

  messages::SafeBus& bus_;
  int step_ms_;
  std::int64_t period_;
  std::vector<Vehicle> vehicles_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string url, id_list;
  double rate = 20.0, duration = 0.0;
  process::CommandLine command_line("dmoc-fleet-clock", "The lockstep clock of a fleet.");
  command_line.bus(url);
  command_line.option("--vehicles", id_list, "the vehicles' ids, comma-separated");
  command_line.option("--rate", rate, "the planners' rate (Hz)", 1e-3, 1000.0);
  command_line.option("--duration", duration, "simulated seconds (0: until stopped)", 0.0);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::vector<int> ids;
  for (const std::string& item : process::split_list(id_list)) {
    std::vector<double> value;
    if (!process::parse_numbers(item, value, 1, 1) || value[0] < 1 ||
        value[0] > process::kMaxVehicleId || value[0] != static_cast<int>(value[0]))
      return std::fprintf(stderr, "dmoc-fleet-clock: '%s' is not a vehicle id\n", item.c_str()), 2;
    ids.push_back(static_cast<int>(value[0]));
  }
  if (ids.empty()) return std::fprintf(stderr, "dmoc-fleet-clock: --vehicles is required\n"), 2;
  messages::SafeBus bus(url);
  if (!bus.good())
    return std::fprintf(stderr, "dmoc-fleet-clock: cannot open LCM at '%s'\n", url.c_str()), 1;
  process::install_stop_handler();
  Clock clock(bus, ids, 10, rate);
  const double start = clock.seconds();
  while (!process::stop_requested()) {
    if (!clock.step()) return process::stop_requested() ? 0 : 1;
    if (duration > 0.0 && clock.seconds() - start >= duration) break;
  }
  return 0;
}
