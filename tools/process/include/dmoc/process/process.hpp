// What dmoc's processes (the planner daemon, the simulated vehicle, the mission and goal
// tools, the benchmarks) share: the channel names, the bus and channel options, option
// parsing with a consistent --help, clocks, stop signals and a levelled log on stderr.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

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
inline constexpr const char* traffic = "DMOC_TRAFFIC";
}  // namespace channel

/// The largest vehicle id (--vehicle).
inline constexpr int kMaxVehicleId = 9999;

/// A process's channels. A fleet shares one bus: each vehicle's own channels (state, goal,
/// plan, status) carry its id as a suffix, "DMOC_STATE_2" for vehicle 2, so that a process
/// subscribes to its vehicle's messages alone and a log keeps them apart; vehicle 0 (the
/// default) is a vehicle alone, with the bare names. The map, the lockstep clock and the
/// traffic (every vehicle's plans, for its neighbours) are shared by the fleet.
struct Channels {
  int vehicle = 0;
  std::string state = channel::state, goal = channel::goal, plan = channel::plan,
              status = channel::status, map = channel::map, sim_step = channel::sim_step,
              traffic = channel::traffic;
};

/// A vehicle's channel: `name` for vehicle 0, else name + "_" + vehicle.
std::string vehicle_channel(const std::string& name, int vehicle);
/// The default channels of `vehicle`.
Channels vehicle_channels(int vehicle);

/// Which channels a process uses (a bit set), so its --help lists only those.
enum ChannelSet : unsigned {
  uses_state = 1u << 0,
  uses_goal = 1u << 1,
  uses_plan = 1u << 2,
  uses_status = 1u << 3,
  uses_map = 1u << 4,
  uses_sim_step = 1u << 5,
  uses_traffic = 1u << 6,
};

/// A tool's command line, parsed by CLI11 in one place (process.cpp: CLI11 2.1 is
/// header-only and costs ~15 s of compile per translation unit that includes it), so every
/// tool has the same --help and the same usage errors. Values keep what they hold when an
/// option is absent, and --help shows it as the default.
class CommandLine {
 public:
  static constexpr double unbounded = std::numeric_limits<double>::infinity();
  CommandLine(const std::string& program, const std::string& description);
  ~CommandLine();
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  /// --name VALUE; numbers outside [min, max] are usage errors.
  void option(const std::string& name, std::string& value, const std::string& help);
  void option(const std::string& name, double& value, const std::string& help,
              double min = -unbounded, double max = unbounded);
  void option(const std::string& name, int& value, const std::string& help, double min = -unbounded,
              double max = unbounded);
  void option(const std::string& name, long& value, const std::string& help,
              double min = -unbounded, double max = unbounded);
  void option(const std::string& name, unsigned& value, const std::string& help);
  void option(const std::string& name, std::uint64_t& value, const std::string& help);
  /// --name VALUE, one of `allowed`.
  void choice(const std::string& name, std::string& value, const std::vector<std::string>& allowed,
              const std::string& help);
  /// --name VALUE, repeatable: every value in order.
  void repeated(const std::string& name, std::vector<std::string>& values, const std::string& help);
  /// --name (no value).
  void flag(const std::string& name, bool& value, const std::string& help);
  /// A positional argument; a missing required one is a usage error.
  void positional(const std::string& name, std::string& value, const std::string& help,
                  bool required = true);
  /// min..max positional numbers (negative ones too).
  void positionals(const std::string& name, std::vector<double>& values, const std::string& help,
                   int min, int max);

  /// --name x,y[,z...]: min_count..max_count finite numbers (commas or spaces); anything
  /// else is a usage error. `values` keeps its contents when the option is absent.
  void numbers(const std::string& name, std::vector<double>& values, const std::string& help,
               int min_count, int max_count);

  /// --lcm-url URL (empty: LCM's default, or $LCM_DEFAULT_URL).
  void bus(std::string& url);
  /// --vehicle N, and --state-channel, --goal-channel, ... for the channels in `which`.
  /// After parsing, the vehicle's channels not named on the command line carry its id
  /// (vehicle_channel).
  void channels(Channels& channels, unsigned which);

  /// Parses. Returns -1 to go on, else the exit code: 0 after --help, 2 after a usage
  /// error (printed with a pointer to --help).
  int parse(int argc, char** argv);

 private:
  std::unique_ptr<CLI::App> app_;
  Channels* channels_ = nullptr;
  struct VehicleChannel {
    CLI::Option* option;
    std::string* name;
  };
  std::vector<VehicleChannel> vehicle_channels_;
};

/// The items of a comma-separated list ("a,b,,c": a, b, c; empty items dropped).
std::vector<std::string> split_list(const std::string& text);

/// A vector written "x,y,z" (commas or spaces): true when `text` holds min_count..max_count
/// finite numbers and nothing else, which then fill `values`.
bool parse_numbers(const std::string& text, std::vector<double>& values, int min_count,
                   int max_count);

/// LCM's utime: microseconds since the epoch, on the system clock.
std::int64_t wall_utime();
/// Seconds on the monotonic clock (durations, rates).
double monotonic_seconds();

/// The process's resident memory (MB, from /proc/self/statm).
double resident_megabytes();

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
  void operator()(int level, const char* format, ...) const __attribute__((format(printf, 3, 4)));

 private:
  const char* program_;
  int level_ = info;
};

}  // namespace dmoc::process
