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

struct Options {
  std::string log_path, vehicle_path;
  std::vector<std::pair<std::string, double>> expected;  // channel, least rate (Hz)
  std::int64_t lockstep_period = 0;
};

// The option table; >= 0: exit with it.
int parse_options(int argc, char** argv, Options& o) {
  std::vector<std::string> expect;
  process::CommandLine command_line(
      "dmoc-log-check",
      "Decodes and checks every dmoc message in an LCM log; reports each channel's count and "
      "rate.");
  command_line.positional("log", o.log_path, "the LCM log");
  command_line.option("--vehicle", o.vehicle_path,
                      "check plans' discrete dynamics with this vehicle");
  command_line.repeated("--expect", expect, "CHANNEL:MIN_HZ: fail when slower (repeatable)");
  command_line.option("--lockstep-period", o.lockstep_period,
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
    o.expected.emplace_back(spec.substr(0, colon), hz);
  }
  return -1;
}

// Every message of the log, decoded and checked, counted per channel.
class LogChecker {
 public:
  LogChecker(const Options& options, const HelicopterParameters& vehicle)
      : options_(options), vehicle_(vehicle), x_(plan_t::MAX_KNOTS) {}

  void read(const lcm::LogEvent& event) {
    Channel& c = channels_[event.channel];
    if (c.count++ == 0) c.first = event.timestamp;
    c.last = event.timestamp;
    messages::Check reason;
    const std::string& name = event.channel;
    bool ok = true;
    if (name == process::channel::state) {
      ok = state(event, reason);
    } else if (name == process::channel::goal) {
      goal_t m;
      ok = messages::decode(event.data, event.datalen, m, reason) &&
           (reason = messages::check(m)).empty();
    } else if (name == process::channel::plan) {
      ok = plan(event, reason);
    } else if (name == process::channel::status) {
      planner_status_t m;
      ok = m.decode(event.data, 0, event.datalen) >= 0;
    }
    if (!ok) {
      ++c.invalid;
      std::fprintf(stderr, "dmoc-log-check: invalid %s message: %s\n", name.c_str(),
                   reason.c_str());
    }
  }

  // The table, the expected rates, the lockstep and the dynamics: true when all hold.
  bool report() const {
    bool pass = true;
    std::printf("%-22s %8s %8s %8s\n", "channel", "messages", "invalid", "Hz");
    for (const auto& [name, c] : channels_) {
      std::printf("%-22s %8ld %8ld %8.1f\n", name.c_str(), c.count, c.invalid, rate(&c));
      pass = pass && c.invalid == 0;
    }
    for (const auto& [name, min_hz] : options_.expected) {
      const auto it = channels_.find(name);
      const double hz = rate(it == channels_.end() ? nullptr : &it->second);
      if (hz < min_hz) {
        std::fprintf(stderr, "dmoc-log-check: %s at %.1f Hz, expected at least %.1f\n",
                     name.c_str(), hz, min_hz);
        pass = false;
      }
    }
    pass = pass && state_gaps_ == 0;
    if (!options_.vehicle_path.empty()) {
      std::printf("new plans: %ld, worst dynamics residual %.3g\n", new_plans_, worst_residual_);
      pass = pass && worst_residual_ <= 1e-6;
    }
    return pass;
  }

 private:
  static double rate(const Channel* c) {
    const double seconds = c ? 1e-6 * static_cast<double>(c->last - c->first) : 0.0;
    return c && seconds > 0.0 ? (c->count - 1) / seconds : 0.0;
  }

  bool state(const lcm::LogEvent& event, messages::Check& reason) {
    vehicle_state_t m;
    const bool ok = messages::decode(event.data, event.datalen, m, reason) &&
                    (reason = messages::check(m)).empty();
    if (!ok || options_.lockstep_period <= 0) return ok;
    if (last_state_ != 0 && m.utime - last_state_ != options_.lockstep_period) {
      ++state_gaps_;
      std::fprintf(stderr, "dmoc-log-check: states %lld -> %lld: %lld us apart\n",
                   static_cast<long long>(last_state_), static_cast<long long>(m.utime),
                   static_cast<long long>(m.utime - last_state_));
    }
    last_state_ = m.utime;
    return true;
  }

  bool plan(const lcm::LogEvent& event, messages::Check& reason) {
    plan_t m;
    const bool ok = messages::decode(event.data, event.datalen, m, reason) &&
                    (reason = messages::check(m)).empty();
    if (ok && m.status == plan_t::STATUS_OK && !options_.vehicle_path.empty()) {
      ++new_plans_;
      worst_residual_ =
          std::max(worst_residual_, messages::plan_dynamics_residual(vehicle_, m, x_));
    }
    return ok;
  }

  const Options& options_;
  const HelicopterParameters& vehicle_;
  planner::Trajectory x_;
  std::map<std::string, Channel> channels_;
  std::int64_t last_state_ = 0;
  long state_gaps_ = 0, new_plans_ = 0;
  double worst_residual_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const int code = parse_options(argc, argv, options); code >= 0) return code;
  HelicopterParameters vehicle;
  if (!options.vehicle_path.empty()) {
    const config::LoadResult loaded = config::load_vehicle(options.vehicle_path, vehicle);
    if (!loaded.ok) {
      std::fprintf(stderr, "dmoc-log-check: %s\n", loaded.error.c_str());
      return 2;
    }
  }
  lcm::LogFile log(options.log_path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "dmoc-log-check: cannot read %s\n", options.log_path.c_str());
    return 1;
  }
  LogChecker checker(options, vehicle);
  while (const lcm::LogEvent* event = log.readNextEvent())
    checker.read(*event);
  return checker.report() ? 0 : 1;
}
