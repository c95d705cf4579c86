// dmoc-planner: the long-running planner daemon. Loads a scenario file (vehicle, weights,
// bounds, terrain), subscribes to vehicle state, goals and map updates, replans at a fixed
// rate warm-started from its last plan, publishes plans and a status every cycle, and
// survives bad messages.
#include <octomap/OcTree.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <thread>

#include "planner_service.hpp"
#include "safe_bus.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

volatile std::sig_atomic_t stop = 0;
void on_signal(int) {
  stop = 1;
}

int log_level = 2;  // 0 error, 1 warn, 2 info, 3 debug
void log(int level, const char* format, ...) {
  if (level > log_level) return;
  static const char* names[] = {"error", "warn", "info", "debug"};
  std::fprintf(stderr, "dmoc-planner [%s] ", names[level]);
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fputc('\n', stderr);
}

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct Options {
  service::ServiceOptions service;
  std::string config = "config/scenarios/canyon.yaml";
  config::LoadOptions load;  // --map-cache
  std::string url;
  std::string state_channel = "DMOC_STATE", goal_channel = "DMOC_GOAL", plan_channel = "DMOC_PLAN",
              status_channel = "DMOC_PLANNER_STATUS", map_channel = "DMOC_MAP";
  bool lockstep = false;  // replan on state time, not wall time (deterministic runs)
  // Real-time process options (each falls back with a warning where not permitted).
  bool lock_memory = false;  // mlockall: no page faults on the hot path
  int priority = 0;          // > 0: SCHED_FIFO at this priority
  int cpu = -1;              // >= 0: pinned to this CPU
};

// mlockall, SCHED_FIFO and CPU affinity, before LCM starts its threads (they inherit
// them). Where the kernel refuses (no CAP_SYS_NICE, RLIMIT_MEMLOCK, a CPU not in the
// cgroup), the daemon warns and runs without.
void apply_realtime(const Options& options) {
  if (options.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    log(1, "mlockall failed (%s); memory stays pageable", std::strerror(errno));
  if (options.priority > 0) {
    sched_param parameter{};
    parameter.sched_priority = options.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &parameter) != 0)
      log(1, "SCHED_FIFO %d refused (%s); normal scheduling", options.priority,
          std::strerror(errno));
  }
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(options.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      log(1, "affinity to CPU %d refused (%s); not pinned", options.cpu, std::strerror(errno));
  }
  if (options.lock_memory || options.priority > 0 || options.cpu >= 0) {
    log(2, "real time: memory %s, policy %s, cpu %d", options.lock_memory ? "locked" : "pageable",
        sched_getscheduler(0) == SCHED_FIFO ? "SCHED_FIFO" : "normal", sched_getcpu());
  }
}

void usage() {
  std::fprintf(stderr,
               "usage: dmoc-planner [--config SCENARIO.yaml] [--lcm-url URL] [--rate Hz]\n"
               "  [--lockstep] [--map-cache DIR] [--no-hold] [--full-N n] [--horizon-N n]\n"
               "  [--window s]\n"
               "  [--latency s] [--deadline s] [--full-deadline s]\n"
               "  [--window-solver real_time|converged] [--mlockall] [--priority p] [--cpu c]\n"
               "  [--log-level error|warn|info|debug]\n"
               "  [--state-channel C] [--goal-channel C] [--plan-channel C]\n"
               "  [--status-channel C] [--map-channel C]\n");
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
    else if (arg == "--rate" && has_value)
      options.service.rate = std::atof(argv[++i]);
    else if (arg == "--lockstep")
      options.lockstep = true;
    else if (arg == "--map-cache" && has_value)
      options.load.map_cache = argv[++i];
    else if (arg == "--no-hold")
      options.service.hold = false;
    else if (arg == "--full-N" && has_value)
      options.service.horizon.full_N = std::atoi(argv[++i]);
    else if (arg == "--horizon-N" && has_value)
      options.service.horizon.horizon_N = std::atoi(argv[++i]);
    else if (arg == "--window" && has_value)
      options.service.horizon.window = std::atof(argv[++i]);
    else if (arg == "--latency" && has_value)
      options.service.horizon.latency = std::atof(argv[++i]);
    else if (arg == "--full-deadline" && has_value)
      options.service.horizon.full_deadline = std::atof(argv[++i]);
    else if (arg == "--deadline" && has_value)
      options.service.horizon.replan_deadline = std::atof(argv[++i]);
    else if (arg == "--window-solver" && has_value) {
      if (!planner::parse_window_mode(argv[++i], options.service.horizon.window_mode)) {
        usage();
        return 2;
      }
    } else if (arg == "--mlockall")
      options.lock_memory = true;
    else if (arg == "--priority" && has_value)
      options.priority = std::atoi(argv[++i]);
    else if (arg == "--cpu" && has_value)
      options.cpu = std::atoi(argv[++i]);
    else if (arg == "--state-channel" && has_value)
      options.state_channel = argv[++i];
    else if (arg == "--goal-channel" && has_value)
      options.goal_channel = argv[++i];
    else if (arg == "--plan-channel" && has_value)
      options.plan_channel = argv[++i];
    else if (arg == "--status-channel" && has_value)
      options.status_channel = argv[++i];
    else if (arg == "--map-channel" && has_value)
      options.map_channel = argv[++i];
    else if (arg == "--log-level" && has_value) {
      const std::string level = argv[++i];
      log_level = level == "error" ? 0 : level == "warn" ? 1 : level == "debug" ? 3 : 2;
    } else {
      usage();
      return 2;
    }
  }
  if (!(options.service.rate > 0.0 && options.service.rate <= 1000.0) ||
      options.service.horizon.full_N < 4 || options.service.horizon.horizon_N < 4 ||
      options.service.horizon.full_N > plan_t::MAX_KNOTS - 1 ||
      options.service.horizon.horizon_N > plan_t::MAX_KNOTS - 1 ||
      !(options.service.horizon.window > 0.0)) {
    std::fprintf(stderr, "dmoc-planner: need 0 < rate <= 1000, 4 <= N < %d, window > 0\n",
                 plan_t::MAX_KNOTS);
    return 2;
  }
  if (options.lockstep) options.service = service::lockstep_options(options.service);
  config::Scenario scenario;
  const auto load_start = std::chrono::steady_clock::now();
  const config::LoadResult loaded = config::load_scenario(options.config, scenario, options.load);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-planner: %s\n", loaded.error.c_str());
    return 2;
  }
  apply_realtime(options);
  // Received on dmoc's own checked path for udpm:// (liblcm's trusts fragment offsets).
  messages::SafeBus bus(options.url);
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-planner: cannot open LCM at '%s' %s\n", options.url.c_str(),
                 bus.error().c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  service::ServiceOutput output;
  output.plan = [&](const plan_t& plan) { bus.publish(options.plan_channel, &plan); };
  output.status = [&](const planner_status_t& status) {
    bus.publish(options.status_channel, &status);
  };
  output.log = [](int level, const char* text) { log(level, "%s", text); };
  service::PlannerService daemon(options.service, scenario, output);
  bus.subscribe(options.state_channel,
                [&](const std::uint8_t* data, int size) { daemon.on_state(data, size); });
  bus.subscribe(options.goal_channel,
                [&](const std::uint8_t* data, int size) { daemon.on_goal(data, size); });
  bus.subscribe(options.map_channel,
                [&](const std::uint8_t* data, int size) { daemon.on_map(data, size); });
  const auto& horizon = options.service.horizon;
  log(2, "ready: %s, %.0f Hz, full N = %d, window N = %d over %.1f s, %s windows%s",
      scenario.name.c_str(), options.service.rate, horizon.full_N, horizon.horizon_N,
      horizon.window, to_string(horizon.window_mode), options.lockstep ? ", lockstep" : "");
  if (scenario.map) {
    log(2, "map %s in %.2f s, distance field in %.2f s; started in %.2f s",
        scenario.map_from_cache ? "read from the cache" : "built", scenario.map_build_seconds,
        scenario.field_build_seconds,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count());
  }

  const std::int64_t started_us = now_us();
  const auto period_us = static_cast<std::int64_t>(std::llround(1e6 / options.service.rate));
  std::int64_t next = 0;
  while (!stop) {
    if (options.lockstep) {
      // Replan when the vehicle's clock passes the next cycle time (one message at a time,
      // as playback tests replay them).
      if (bus.handle_timeout(100, 1) > 0) daemon.cycle_on_state_time();
      continue;
    }
    const std::int64_t now = now_us();
    if (next == 0) next = now;
    if (now >= next) {
      // Take every waiting message first (the freshest state, goals, maps): a cycle that
      // overran must not starve the inputs.
      while (bus.handle_timeout(0) > 0) {
      }
      daemon.cycle(now_us());
      next += period_us;
      const std::int64_t after = now_us();
      if (next < after) next = after + period_us;  // overran: skip, do not burst
      continue;
    }
    bus.handle_timeout(static_cast<int>(std::max<std::int64_t>(1, (next - now) / 1000)));
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  const double wall = 1e-6 * static_cast<double>(now_us() - started_us);
  log(2, "stopped; cpu %.1f %% of one core over %.1f s; %ld datagrams refused%s%s",
      100.0 * cpu / wall, wall, bus.refused(), bus.refused() > 0 ? ", last: " : "",
      bus.last_refusal());
  return 0;
}
