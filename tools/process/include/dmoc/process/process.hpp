// What dmoc's processes (the planner daemon, the simulated vehicle, the mission and goal
// tools, the benchmarks) share: the channel names, the bus and channel options, option
// parsing with a consistent --help, clocks, stop signals and a levelled log on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace dmoc::process {

/// Default channel names: the planner reads state, goals and maps and writes plans and its
/// status; the simulator reads plans (and steps in lockstep) and writes state.
namespace channel {
inline constexpr const char* state = "DMOC_STATE";
inline constexpr const char* goal = "DMOC_GOAL";
inline constexpr const char* plan = "DMOC_PLAN";
inline constexpr const char* status = "DMOC_PLANNER_STATUS";
inline constexpr const char* map = "DMOC_MAP";
inline constexpr const char* sim_step = "DMOC_SIM_STEP";
}  // namespace channel

struct Channels {
  std::string state = channel::state, goal = channel::goal, plan = channel::plan,
              status = channel::status, map = channel::map, sim_step = channel::sim_step;
};

/// Which channels a process uses (a bit set), so its --help lists only those.
enum ChannelSet : unsigned {
  uses_state = 1u << 0,
  uses_goal = 1u << 1,
  uses_plan = 1u << 2,
  uses_status = 1u << 3,
  uses_map = 1u << 4,
  uses_sim_step = 1u << 5,
};

/// --lcm-url URL (empty: LCM's default, or $LCM_DEFAULT_URL).
void add_bus_option(CLI::App& app, std::string& url);
/// --state-channel, --goal-channel, ... for the channels in `which`.
void add_channel_options(CLI::App& app, Channels& channels, unsigned which);

/// Parses the command line. Returns -1 to go on, else the exit code: 0 after --help, 2 after
/// a usage error (printed with a pointer to --help).
int parse(CLI::App& app, int argc, char** argv);

/// LCM's utime: microseconds since the epoch, on the system clock.
std::int64_t wall_utime();
/// Seconds on the monotonic clock (durations, rates).
double monotonic_seconds();

/// SIGINT and SIGTERM request a stop, which the process's loop polls.
void install_stop_handler();
bool stop_requested();

/// A levelled log on stderr, "program [level] text".
class Log {
 public:
  enum Level : int { error = 0, warn = 1, info = 2, debug = 3 };
  explicit Log(const char* program) : program_(program) {}
  /// "error", "warn", "info" or "debug"; false (level unchanged) for anything else.
  bool set_level(const std::string& name);
  int level() const { return level_; }
  void operator()(int level, const char* format, ...) const __attribute__((format(printf, 3, 4)));

 private:
  const char* program_;
  int level_ = info;
};

/// Adds --log-level error|warn|info|debug to `app`.
void add_log_option(CLI::App& app, Log& log);

}  // namespace dmoc::process
