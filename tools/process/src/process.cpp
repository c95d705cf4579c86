#include "dmoc/process/process.hpp"

#include <unistd.h>

#include <algorithm>

#include "dmoc/process/json.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace dmoc::process {

namespace {
volatile std::sig_atomic_t stop_flag = 0;
void on_stop_signal(int) {
  stop_flag = 1;
}
}  // namespace

namespace {
CLI::Option* bounded(CLI::Option* option, double min, double max) {
  if (std::isfinite(min) || std::isfinite(max)) option->check(CLI::Range(min, max));
  return option->capture_default_str();
}
}  // namespace

CommandLine::CommandLine(const std::string& program, const std::string& description)
    : app_(std::make_unique<CLI::App>(description, program)) {}

CommandLine::~CommandLine() = default;

void CommandLine::option(const std::string& name, std::string& value, const std::string& help) {
  app_->add_option(name, value, help)->capture_default_str();
}
void CommandLine::option(const std::string& name, double& value, const std::string& help,
                         double min, double max) {
  bounded(app_->add_option(name, value, help), min, max);
}
void CommandLine::option(const std::string& name, int& value, const std::string& help, double min,
                         double max) {
  bounded(app_->add_option(name, value, help), min, max);
}
void CommandLine::option(const std::string& name, long& value, const std::string& help, double min,
                         double max) {
  bounded(app_->add_option(name, value, help), min, max);
}
void CommandLine::numbers(const std::string& name, std::vector<double>& values,
                          const std::string& help, int min_count, int max_count) {
  const std::string counts = min_count == max_count
                                 ? std::to_string(min_count)
                                 : std::to_string(min_count) + " to " + std::to_string(max_count);
  app_->add_option_function<std::string>(
          name,
          [&values, name, counts, min_count, max_count](const std::string& text) {
            if (!parse_numbers(text, values, min_count, max_count))
              throw CLI::ValidationError(
                  name,
                  "needs " + counts + " finite numbers separated by commas, not '" + text + "'");
          },
          help + " (" + counts + " numbers, x,y,...)")
      ->type_name("x,y,...");
}

void CommandLine::option(const std::string& name, unsigned& value, const std::string& help) {
  app_->add_option(name, value, help)->capture_default_str();
}
void CommandLine::option(const std::string& name, std::uint64_t& value, const std::string& help) {
  app_->add_option(name, value, help)->capture_default_str();
}
void CommandLine::choice(const std::string& name, std::string& value,
                         const std::vector<std::string>& allowed, const std::string& help) {
  app_->add_option(name, value, help)->check(CLI::IsMember(allowed))->capture_default_str();
}
void CommandLine::repeated(const std::string& name, std::vector<std::string>& values,
                           const std::string& help) {
  app_->add_option(name, values, help)
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}
void CommandLine::flag(const std::string& name, bool& value, const std::string& help) {
  app_->add_flag(name, value, help);
}
void CommandLine::positional(const std::string& name, std::string& value, const std::string& help,
                             bool required) {
  CLI::Option* option = app_->add_option(name, value, help);
  if (required) {
    option->required();
  } else {
    option->capture_default_str();
  }
}
void CommandLine::positionals(const std::string& name, std::vector<double>& values,
                              const std::string& help, int min, int max) {
  app_->add_option(name, values, help)->required()->expected(min, max);
}

void CommandLine::bus(std::string& url) {
  app_->add_option("--lcm-url", url, "LCM URL (default: LCM's, or $LCM_DEFAULT_URL)");
}

std::string vehicle_channel(const std::string& name, int vehicle) {
  return vehicle == 0 ? name : name + "_" + std::to_string(vehicle);
}

Channels vehicle_channels(int vehicle) {
  Channels c;
  c.vehicle = vehicle;
  for (std::string* name : {&c.state, &c.goal, &c.plan, &c.status})
    *name = vehicle_channel(*name, vehicle);
  return c;
}

void CommandLine::channels(Channels& channels, unsigned which) {
  const struct {
    unsigned bit;
    const char* option;
    std::string* name;
    bool per_vehicle;
  } all[] = {{uses_state, "--state-channel", &channels.state, true},
             {uses_goal, "--goal-channel", &channels.goal, true},
             {uses_plan, "--plan-channel", &channels.plan, true},
             {uses_status, "--status-channel", &channels.status, true},
             {uses_map, "--map-channel", &channels.map, false},
             {uses_sim_step, "--step-channel", &channels.sim_step, false},
             {uses_traffic, "--traffic-channel", &channels.traffic, false}};
  channels_ = &channels;
  bounded(app_->add_option("--vehicle", channels.vehicle,
                           "vehicle id: its channels are NAME_ID (0: a vehicle alone, bare names)"),
          0, kMaxVehicleId);
  for (const auto& c : all) {
    if (!(which & c.bit)) continue;
    CLI::Option* option =
        app_->add_option(c.option, *c.name, "channel name")->capture_default_str();
    if (c.per_vehicle) vehicle_channels_.push_back({option, c.name});
  }
}

int CommandLine::parse(int argc, char** argv) {
  try {
    app_->parse(argc, argv);
    if (channels_) {
      for (const VehicleChannel& c : vehicle_channels_)
        if (c.option->count() == 0) *c.name = vehicle_channel(*c.name, channels_->vehicle);
    }
  } catch (const CLI::CallForHelp&) {
    std::fputs(app_->help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\nRun with --help for the options.\n", app_->get_name().c_str(),
                 e.what());
    return 2;
  }
  return -1;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    if (comma > start) parts.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return parts;
}

bool parse_numbers(const std::string& text, std::vector<double>& values, int min_count,
                   int max_count) {
  std::vector<double> parsed;
  const char* cursor = text.c_str();
  while (true) {
    while (*cursor == ' ')
      ++cursor;
    if (*cursor == '\0') break;
    if (!parsed.empty()) {
      if (*cursor == ',') ++cursor;
      while (*cursor == ' ')
        ++cursor;
      if (*cursor == '\0') return false;  // a trailing comma
    }
    char* end = nullptr;
    const double value = std::strtod(cursor, &end);
    if (end == cursor || !std::isfinite(value)) return false;
    parsed.push_back(value);
    cursor = end;
    if (*cursor != '\0' && *cursor != ',' && *cursor != ' ') return false;
  }
  if (static_cast<int>(parsed.size()) < min_count || static_cast<int>(parsed.size()) > max_count)
    return false;
  values = std::move(parsed);
  return true;
}

std::int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double resident_megabytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0;
}

void install_stop_handler() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

bool stop_requested() {
  return stop_flag != 0;
}

bool Log::set_level(const std::string& name) {
  static const char* names[] = {"error", "warn", "info", "debug"};
  for (int level = error; level <= debug; ++level) {
    if (name == names[level]) {
      level_ = level;
      return true;
    }
  }
  return false;
}

void Log::operator()(int level, const char* format, ...) const {
  if (level > level_) return;
  static const char* names[] = {"error", "warn", "info", "debug"};
  std::fprintf(stderr, "%s [%s] ", program_,
               names[level < error   ? error
                     : level > debug ? debug
                                     : level]);
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fputc('\n', stderr);
}

bool write_json_file(const std::string& path, const nlohmann::json& value) {
  std::ofstream out(path);
  out << value.dump(2) << '\n';
  out.close();
  return static_cast<bool>(out);
}

}  // namespace dmoc::process
