// dmoc-log-check: reads an LCM log, decodes and checks every dmoc message in it, and
// reports each channel's count and rate. With --expect CHANNEL:MIN_HZ it fails (exit 1)
// when a channel is slower than that or any message is invalid; plans must also satisfy
// the discrete dynamics (10), (16), h (17) with their recorded disturbance. With
// --lockstep-period us, vehicle states must follow each other by exactly that step (a
// lockstep recording that lost none).
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "dmoc/config/vehicle_config.hpp"
#include "dmoc/core/discrete_dynamics.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;

struct Channel {
  long count = 0, invalid = 0;
  std::int64_t first = 0, last = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string log_path, vehicle_path;
  std::vector<std::pair<std::string, double>> expected;
  std::int64_t lockstep_period = 0, last_state = 0;
  long state_gaps = 0;
  std::vector<std::string> expect;
  process::CommandLine command_line(
      "dmoc-log-check",
      "Decodes and checks every dmoc message in an LCM log; reports each channel's count and "
      "rate.");
  command_line.positional("log", log_path, "the LCM log");
  command_line.option("--vehicle", vehicle_path,
                      "check plans' discrete dynamics with this vehicle");
  command_line.repeated("--expect", expect, "CHANNEL:MIN_HZ: fail when slower (repeatable)");
  command_line.option("--lockstep-period", lockstep_period,
                      "states must follow each other by exactly this step (us; 0: any)", 0);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  for (const std::string& spec : expect) {
    const auto colon = spec.find(':');
    char* end = nullptr;
    const double hz =
        colon == std::string::npos ? 0.0 : std::strtod(spec.c_str() + colon + 1, &end);
    if (colon == std::string::npos || end == spec.c_str() + colon + 1 || *end != '\0') {
      std::fprintf(stderr, "dmoc-log-check: --expect needs CHANNEL:MIN_HZ, not '%s'\n",
                   spec.c_str());
      return 2;
    }
    expected.emplace_back(spec.substr(0, colon), hz);
  }
  HelicopterParameters vehicle;
  if (!vehicle_path.empty()) {
    const config::LoadResult loaded = config::load_vehicle(vehicle_path, vehicle);
    if (!loaded.ok) {
      std::fprintf(stderr, "dmoc-log-check: %s\n", loaded.error.c_str());
      return 2;
    }
  }
  lcm::LogFile log(log_path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "dmoc-log-check: cannot read %s\n", log_path.c_str());
    return 1;
  }
  std::map<std::string, Channel> channels;
  planner::Trajectory x(plan_t::MAX_KNOTS);
  double worst_residual = 0.0;
  long new_plans = 0;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    Channel& c = channels[event->channel];
    if (c.count++ == 0) c.first = event->timestamp;
    c.last = event->timestamp;
    messages::Check reason;
    bool ok = true;
    const std::string& name = event->channel;
    if (name == process::channel::state) {
      vehicle_state_t m;
      ok = messages::decode(event->data, event->datalen, m, reason) &&
           (reason = messages::check(m)).empty();
      if (ok && lockstep_period > 0) {
        if (last_state != 0 && m.utime - last_state != lockstep_period) {
          ++state_gaps;
          std::fprintf(stderr, "dmoc-log-check: states %lld -> %lld: %lld us apart\n",
                       static_cast<long long>(last_state), static_cast<long long>(m.utime),
                       static_cast<long long>(m.utime - last_state));
        }
        last_state = m.utime;
      }
    } else if (name == process::channel::goal) {
      goal_t m;
      ok = messages::decode(event->data, event->datalen, m, reason) &&
           (reason = messages::check(m)).empty();
    } else if (name == process::channel::plan) {
      plan_t m;
      ok = messages::decode(event->data, event->datalen, m, reason) &&
           (reason = messages::check(m)).empty();
      if (ok && m.status == plan_t::STATUS_OK && !vehicle_path.empty()) {
        ++new_plans;
        worst_residual = std::max(worst_residual, messages::plan_dynamics_residual(vehicle, m, x));
      }
    } else if (name == process::channel::status) {
      planner_status_t m;
      ok = m.decode(event->data, 0, event->datalen) >= 0;
    }
    if (!ok) {
      ++c.invalid;
      std::fprintf(stderr, "dmoc-log-check: invalid %s message: %s\n", name.c_str(),
                   reason.c_str());
    }
  }
  bool pass = true;
  std::printf("%-22s %8s %8s %8s\n", "channel", "messages", "invalid", "Hz");
  for (const auto& [name, c] : channels) {
    const double seconds = 1e-6 * static_cast<double>(c.last - c.first);
    const double rate = seconds > 0.0 ? (c.count - 1) / seconds : 0.0;
    std::printf("%-22s %8ld %8ld %8.1f\n", name.c_str(), c.count, c.invalid, rate);
    pass = pass && c.invalid == 0;
  }
  for (const auto& [name, min_hz] : expected) {
    const auto it = channels.find(name);
    const Channel* c = it == channels.end() ? nullptr : &it->second;
    const double seconds = c ? 1e-6 * static_cast<double>(c->last - c->first) : 0.0;
    const double rate = c && seconds > 0.0 ? (c->count - 1) / seconds : 0.0;
    if (rate < min_hz) {
      std::fprintf(stderr, "dmoc-log-check: %s at %.1f Hz, expected at least %.1f\n", name.c_str(),
                   rate, min_hz);
      pass = false;
    }
  }
  pass = pass && state_gaps == 0;
  if (!vehicle_path.empty()) {
    std::printf("new plans: %ld, worst dynamics residual %.3g\n", new_plans, worst_residual);
    pass = pass && worst_residual <= 1e-6;
  }
  return pass ? 0 : 1;
}
