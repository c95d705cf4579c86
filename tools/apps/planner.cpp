// dmoc-planner: the long-running planner daemon. Loads a scenario file (vehicle, weights,
// bounds, terrain), subscribes to vehicle state, goals and map updates, replans at a fixed
// rate warm-started from its last plan, publishes plans and a status every cycle, and
// survives bad messages.
#include <octomap/OcTree.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <thread>

#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/messages/safe_bus.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

process::Log logger("dmoc-planner");

struct Options {
  daemon::ServiceOptions service;
  std::string config = "config/scenarios/canyon.yaml";
  config::LoadOptions load;  // --map-cache
  std::string url;
  process::Channels channels;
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
    logger(1, "mlockall failed (%s); memory stays pageable", std::strerror(errno));
  if (options.priority > 0) {
    sched_param parameter{};
    parameter.sched_priority = options.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &parameter) != 0)
      logger(1, "SCHED_FIFO %d refused (%s); normal scheduling", options.priority,
             std::strerror(errno));
  }
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(options.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      logger(1, "affinity to CPU %d refused (%s); not pinned", options.cpu, std::strerror(errno));
  }
  if (options.lock_memory || options.priority > 0 || options.cpu >= 0) {
    logger(2, "real time: memory %s, policy %s, cpu %d",
           options.lock_memory ? "locked" : "pageable",
           sched_getscheduler(0) == SCHED_FIFO ? "SCHED_FIFO" : "normal", sched_getcpu());
  }
}

// The command line (an option table), then the checks a plan_t and dmoc-sim need; -1 to go
// on, else the exit code.
int parse_options(int argc, char** argv, Options& options) {
  process::CommandLine command_line("dmoc-planner",
                                    "The planner daemon: replans at a fixed rate from the "
                                    "vehicle's state, publishes plans and a status every cycle.");
  auto& horizon = options.service.horizon;
  bool no_hold = false;
  double defect_attitude_degrees = horizon.defect.attitude_tolerance * 180.0 / M_PI;
  bool no_refine = false;
  std::string window_solver = "real_time", log_level = "info";
  command_line.option("--config", options.config, "scenario YAML");
  command_line.bus(options.url);
  command_line.option("--rate", options.service.rate, "replans per second (Hz)");
  command_line.flag("--lockstep", options.lockstep, "replan on the vehicle's clock, not wall time");
  options.load.map_cache = config::default_map_cache();
  command_line.option("--map-cache", options.load.map_cache,
                      "directory for built maps, so a restart reads them back (empty: none)");
  command_line.flag("--no-hold", no_hold, "publish no hold plan before the first goal");
  horizon.full_N = 0;  // the scenario's, once it is loaded
  command_line.option("--full-N", horizon.full_N,
                      "knots of a full plan (0: the scenario's N, at most 128 when refining)");
  command_line.option("--horizon-N", horizon.horizon_N, "knots of a window");
  command_line.option("--window", horizon.window, "window length (s)");
  command_line.option("--latency", horizon.latency, "solve latency allowed for (s)");
  command_line.option("--deadline", horizon.replan_deadline, "window solve deadline (s)");
  command_line.option("--first-window-deadline", horizon.first_window_deadline,
                      "deadline of the first window from a full plan (s)");
  command_line.option("--full-deadline", horizon.full_deadline, "full plan deadline (s)");
  command_line.option("--full-deadline-with-neighbours", horizon.full_deadline_with_neighbours,
                      "full plan deadline while neighbours are heard (s)");
  command_line.option("--defect-position", horizon.defect.position_tolerance,
                      "a full plan flying further off its knots (m per segment) is flagged in "
                      "its status and solved again at twice N (unless --no-refine)",
                      0.0, 1e3);
  command_line.option("--defect-attitude", defect_attitude_degrees,
                      "the same for the attitude (deg per segment)", 0.0, 180.0);
  command_line.flag("--no-refine", no_refine,
                    "fly a full plan above the defect tolerance as it is (flagged in its status) "
                    "instead of solving it again at twice N");
  command_line.option("--reference-margin", horizon.reference_clearance_margin,
                      "extra clearance of full plans over windows (m): windows end on the full "
                      "plan and need room for their real-time steps",
                      0.0, 1.0);
  command_line.option("--full-lead-factor", options.service.full_lead_factor,
                      "full plans made ahead by this times the recent solve times (0: none)");
  command_line.option("--full-lead-min", options.service.full_lead_min,
                      "least lead of a full plan (s)");
  command_line.option("--full-lead-max", options.service.full_lead_max,
                      "most lead of a full plan (s)");
  command_line.choice("--window-solver", window_solver, {"real_time", "converged"},
                      "window replans: one real-time iteration or converged");
  command_line.flag("--mlockall", options.lock_memory, "lock memory (no page faults)");
  command_line.option("--priority", options.priority, "SCHED_FIFO priority (0: normal)");
  command_line.option("--cpu", options.cpu, "pin to this CPU (-1: not pinned)");
  command_line.choice("--log-level", log_level, {"error", "warn", "info", "debug"},
                      "what the daemon logs");
  int max_neighbours = -1;
  command_line.option("--max-neighbours", max_neighbours,
                      "neighbours planned around (-1: 7 for a vehicle with an id, 0 alone)", -1,
                      planner::kMaxNeighbours);
  command_line.option("--separation", horizon.separation_distance,
                      "d_v: least distance hull to hull from any neighbour (m)", 0.0, 100.0);
  command_line.option("--commit-delay", options.service.commit_delay,
                      "s: windows are flown after this delay check among neighbours (-1: the "
                      "traffic's measured lateness p99 + 0.05 s, 0: none)",
                      -1.0, 10.0);
  command_line.channels(options.channels, process::uses_state | process::uses_goal |
                                              process::uses_plan | process::uses_status |
                                              process::uses_map | process::uses_traffic);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  // A vehicle with an id flies in a fleet: it sends its plans as traffic and plans around
  // its neighbours'.
  options.service.vehicle_id = options.channels.vehicle;
  horizon.max_neighbours = max_neighbours >= 0            ? max_neighbours
                           : options.channels.vehicle > 0 ? 7
                                                          : 0;
  if (no_hold) options.service.hold = false;
  horizon.defect.attitude_tolerance = defect_attitude_degrees * M_PI / 180.0;
  if (no_refine) horizon.refine_full_plans = false;
  planner::parse_window_mode(window_solver.c_str(), horizon.window_mode);
  logger.set_level(log_level);
  if (horizon.full_N != 0 && horizon.refine_full_plans &&
      2 * horizon.full_N > plan_t::MAX_KNOTS - 1 && horizon.full_N <= plan_t::MAX_KNOTS - 1) {
    std::fprintf(stderr,
                 "dmoc-planner: --full-N %d: a refined plan has %d knots, more than a plan "
                 "carries (%d); use --full-N <= %d or --no-refine\n",
                 horizon.full_N, 2 * horizon.full_N + 1, plan_t::MAX_KNOTS,
                 (plan_t::MAX_KNOTS - 1) / 2);
    return 2;
  }
  if (!(options.service.rate > 0.0 && options.service.rate <= 1000.0) ||
      (horizon.full_N != 0 && horizon.full_N < 4) || options.service.horizon.horizon_N < 4 ||
      options.service.horizon.full_N > plan_t::MAX_KNOTS - 1 ||
      options.service.horizon.horizon_N > plan_t::MAX_KNOTS - 1 ||
      !(options.service.horizon.window > 0.0) || !(options.service.full_lead_factor >= 0.0) ||
      !(options.service.full_lead_min >= 0.0) || !(options.service.full_lead_max <= 2.0)) {
    std::fprintf(stderr,
                 "dmoc-planner: need 0 < rate <= 1000, 4 <= N < %d, window > 0, full lead "
                 "factor and minimum >= 0, maximum <= 2 s (what dmoc-sim accepts)\n",
                 plan_t::MAX_KNOTS);
    return 2;
  }
  if (options.lockstep) options.service = daemon::lockstep_options(options.service);
  daemon::ServiceOptions checked = options.service;  // --full-N 0: the scenario's N, later
  if (checked.horizon.full_N == 0) checked.horizon.full_N = 64;
  if (const std::string error = checked.validate(); !error.empty()) {
    std::fprintf(stderr, "dmoc-planner: %s\n", error.c_str());
    return 2;
  }
  return -1;
}

// Cycles until SIGINT or SIGTERM: on the vehicle's clock in lockstep, else at the rate.
void run(const Options& options, messages::SafeBus& bus, daemon::PlannerService& daemon) {
  const auto period_us = static_cast<std::int64_t>(std::llround(1e6 / options.service.rate));
  std::int64_t next = 0;
  while (!process::stop_requested()) {
    if (options.lockstep) {
      // Replan when the vehicle's clock passes the next cycle time (one message at a time,
      // as playback tests replay them).
      if (bus.handle_timeout(100, 1) > 0) daemon.cycle_on_state_time();
      continue;
    }
    const std::int64_t now = process::wall_utime();
    if (next == 0) next = now;
    if (now >= next) {
      // Take every waiting message first (the freshest state, goals, maps): a cycle that
      // overran must not starve the inputs.
      while (bus.handle_timeout(0) > 0) {
      }
      daemon.cycle(process::wall_utime());
      next += period_us;
      const std::int64_t after = process::wall_utime();
      if (next < after) next = after + period_us;  // overran: skip, do not burst
      continue;
    }
    bus.handle_timeout(static_cast<int>(std::max<std::int64_t>(1, (next - now) / 1000)));
  }
}

// What the daemon used: CPU over its run, and the datagrams its bus refused.
void report_stop(const messages::SafeBus& bus, std::int64_t started_us) {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  const double wall = 1e-6 * static_cast<double>(process::wall_utime() - started_us);
  logger(2, "stopped; cpu %.1f %% of one core over %.1f s; %ld datagrams refused%s%s",
         100.0 * cpu / wall, wall, bus.refused(), bus.refused() > 0 ? ", last: " : "",
         bus.last_refusal());
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const int code = parse_options(argc, argv, options); code >= 0) return code;
  auto& horizon = options.service.horizon;
  config::Scenario scenario;
  const auto load_start = std::chrono::steady_clock::now();
  const config::LoadResult loaded = config::load_scenario(options.config, scenario, options.load);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-planner: %s\n", loaded.error.c_str());
    return 2;
  }
  for (const std::string& warning : scenario.warnings)
    std::fprintf(stderr, "dmoc-planner: warning: %s\n", warning.c_str());
  if (horizon.full_N == 0) {  // the scenario's N, within what a (refined) plan carries
    const int most = (plan_t::MAX_KNOTS - 1) / (horizon.refine_full_plans ? 2 : 1);
    horizon.full_N = std::clamp(scenario.problem.N, 4, most);
  }
  if (scenario.problem.transcription != planner::Transcription::cayley_dmoc) {
    std::fprintf(stderr,
                 "dmoc-planner: the scenario's transcription %s is for offline solves; the "
                 "real-time planner flies cayley_dmoc plans (its real-time steps re-integrate "
                 "the discrete equations)\n",
                 planner::to_string(scenario.problem.transcription));
  }
  apply_realtime(options);
  // Received on dmoc's own checked path for udpm:// (liblcm's trusts fragment offsets).
  messages::SafeBus bus(options.url);
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-planner: cannot open LCM at '%s' %s\n", options.url.c_str(),
                 bus.error().c_str());
    return 1;
  }
  process::install_stop_handler();
  daemon::ServiceOutput output;
  output.plan = [&](const plan_t& plan) { bus.publish(options.channels.plan, &plan); };
  output.status = [&](const planner_status_t& status) {
    bus.publish(options.channels.status, &status);
  };
  output.traffic = [&](const traffic_t& traffic) {
    bus.publish(options.channels.traffic, &traffic);
  };
  output.log = [](int level, const char* text) { logger(level, "%s", text); };
  daemon::PlannerService daemon(options.service, scenario, output);
  bus.subscribe(options.channels.state,
                [&](const std::uint8_t* data, int size) { daemon.on_state(data, size); });
  bus.subscribe(options.channels.goal,
                [&](const std::uint8_t* data, int size) { daemon.on_goal(data, size); });
  bus.subscribe(options.channels.map,
                [&](const std::uint8_t* data, int size) { daemon.on_map(data, size); });
  if (options.service.vehicle_id > 0)
    bus.subscribe(options.channels.traffic,
                  [&](const std::uint8_t* data, int size) { daemon.on_traffic(data, size); });
  logger(2, "ready: %s, %.0f Hz, full N = %d, window N = %d over %.1f s, %s windows%s",
         scenario.name.c_str(), options.service.rate, horizon.full_N, horizon.horizon_N,
         horizon.window, to_string(horizon.window_mode), options.lockstep ? ", lockstep" : "");
  if (scenario.map) {
    logger(2, "map %s in %.2f s, distance field in %.2f s; started in %.2f s",
           scenario.map_from_cache ? "read from the cache" : "built", scenario.map_build_seconds,
           scenario.field_build_seconds,
           std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count());
  }

  const std::int64_t started_us = process::wall_utime();
  run(options, bus, daemon);
  report_stop(bus, started_us);
  return 0;
}
