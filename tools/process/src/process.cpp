#include "dmoc/process/process.hpp"

#include "dmoc/process/json.hpp"

#include <chrono>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <fstream>

namespace dmoc::process {

namespace {
volatile std::sig_atomic_t stop_flag = 0;
void on_stop_signal(int) {
  stop_flag = 1;
}
}  // namespace

void add_bus_option(CLI::App& app, std::string& url) {
  app.add_option("--lcm-url", url, "LCM URL (default: LCM's, or $LCM_DEFAULT_URL)");
}

void add_channel_options(CLI::App& app, Channels& channels, unsigned which) {
  const struct {
    unsigned bit;
    const char* option;
    std::string* name;
  } all[] = {{uses_state, "--state-channel", &channels.state},
             {uses_goal, "--goal-channel", &channels.goal},
             {uses_plan, "--plan-channel", &channels.plan},
             {uses_status, "--status-channel", &channels.status},
             {uses_map, "--map-channel", &channels.map},
             {uses_sim_step, "--step-channel", &channels.sim_step}};
  for (const auto& c : all) {
    if (which & c.bit) app.add_option(c.option, *c.name, "channel name")->capture_default_str();
  }
}

int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\nRun with --help for the options.\n", app.get_name().c_str(),
                 e.what());
    return 2;
  }
  return -1;
}

std::int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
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

void add_log_option(CLI::App& app, Log& log) {
  app.add_option_function<std::string>(
         "--log-level",
         [&log](const std::string& name) {
           if (!log.set_level(name))
             throw CLI::ValidationError("--log-level", "error|warn|info|debug");
         },
         "error, warn, info (default) or debug")
      ->check(CLI::IsMember({"error", "warn", "info", "debug"}));
}

bool write_json_file(const std::string& path, const nlohmann::json& value) {
  std::ofstream out(path);
  out << value.dump(2) << '\n';
  out.close();
  return static_cast<bool>(out);
}

}  // namespace dmoc::process
