// dmoc-soak: the planner service and the simulated vehicle in lockstep, in process, for a
// long simulated flight: goals cycled through the canyon (to the far end and back), each
// sent once the vehicle has settled at the last one. Every message goes through the
// service's decoders as bytes, every plan published is checked (message checks, discrete
// dynamics to 1e-6). Reports replans, fallbacks, invalid plans, arrivals, and the
// process's resident memory at start, after warm-up, at its maximum and at the end.
//   dmoc-soak [SCENARIO.yaml] [--minutes m (simulated, default 60)] [--json FILE]
// Each goal's outcome is printed to stderr. Exit status 0 only with no invalid plan and
// every goal reached.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/sim/simulator.hpp"

namespace {

using namespace dmoc;
using messages::encode;

double resident_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0;
}

struct Report {
  long replans = 0, plans = 0, fallbacks = 0, invalid = 0;
  int goals = 0, arrived = 0;
  double worst_residual = 0.0;
  double rss_start = 0.0, rss_warm = 0.0, rss_max = 0.0, rss_end = 0.0;
  double wall_s = 0.0, simulated_s = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string path = "config/scenarios/canyon.yaml", json;
  double minutes = 60.0;
  daemon::ServiceOptions options;
  std::string window_solver = "real_time";
  process::CommandLine command_line(
      "dmoc-soak",
      "A lockstep soak: goals cycled through the canyon for an hour of simulated flight; RSS, "
      "replans, fallbacks, invalid plans, arrivals.");
  command_line.positional("scenario", path, "scenario YAML", false);
  command_line.option("--minutes", minutes, "simulated minutes", 1e-3);
  command_line.choice("--window-solver", window_solver, {"real_time", "converged"},
                      "window replans");
  command_line.option("--json", json, "write the report here");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  planner::parse_window_mode(window_solver.c_str(), options.horizon.window_mode);
  if (const std::string error = options.validate(); !error.empty()) {
    std::fprintf(stderr, "dmoc-soak: %s\n", error.c_str());
    return 2;
  }
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(path, scenario);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-soak: %s\n", loaded.error.c_str());
    return 2;
  }
  Report report;
  report.rss_start = resident_mb();
  const HelicopterParameters& vehicle = scenario.problem.vehicle;
  const sim::SimulatorOptions wind = sim::default_weather();
  ContinuousState initial;
  initial.p = scenario.problem.boundary.p_initial;
  const std::int64_t t0 = 1000000;
  sim::Simulator simulator(vehicle, wind, initial, t0);
  planner::Trajectory decoded(plan_t::MAX_KNOTS);
  daemon::ServiceOutput output;
  plan_t last_plan;
  messages::reserve(last_plan);
  output.plan = [&](const plan_t& plan) {
    ++report.plans;
    if (plan.status != plan_t::STATUS_OK) ++report.fallbacks;
    const double residual = plan.status == plan_t::STATUS_OK
                                ? messages::plan_dynamics_residual(vehicle, plan, decoded)
                                : 0.0;
    report.worst_residual = std::max(report.worst_residual, residual);
    if (!messages::check(plan).empty() || !(residual <= 1e-6)) ++report.invalid;
    simulator.set_plan(plan);
    last_plan = plan;
  };
  std::vector<std::pair<std::string, long>> reasons;        // why plans fell back
  const bool trace = std::getenv("DMOC_TRACE") != nullptr;  // per-cycle lines, for diagnosis
  output.status = [&](const planner_status_t& status) {
    if (trace) {
      const ContinuousState& s = simulator.state();
      const plan_knot_t& first = last_plan.knots[0];
      const plan_knot_t& end = last_plan.knots[last_plan.n - 1];
      std::fprintf(stderr,
                   "%9.2f goal %lld mode %d p (%6.2f %5.2f %5.2f) |v| %.2f it %3d %d plan "
                   "(%6.2f %5.2f %5.2f) -> (%6.2f %5.2f %5.2f) in %.2f s, d (%.3f %.3f %.3f) "
                   "tracking error %.3f m, %s\n",
                   1e-6 * static_cast<double>(status.utime - 1000000),
                   static_cast<long long>(status.goal_id), simulator.mode(), s.p.x(), s.p.y(),
                   s.p.z(), s.v.norm(), status.iterations, status.status, first.p[0], first.p[1],
                   first.p[2], end.p[0], end.p[1], end.p[2], end.t, last_plan.external_force[0],
                   last_plan.external_force[1], last_plan.external_force[2],
                   (s.p - simulator.reference().p).norm(),
                   reinterpret_cast<const char*>(status.text));
    }
    if (status.status == plan_t::STATUS_OK) return;
    const std::string text(reinterpret_cast<const char*>(status.text));
    auto found = std::find_if(reasons.begin(), reasons.end(),
                              [&](const auto& r) { return r.first == text; });
    if (found == reasons.end())
      reasons.emplace_back(text, 1);
    else
      ++found->second;
  };
  daemon::PlannerService planner(daemon::lockstep_options(options), scenario, output);
  const Vector3 ends[2] = {scenario.problem.boundary.p_final, scenario.problem.boundary.p_initial};
  goal_t goal{};
  std::int64_t settled_since = 0, goal_sent = 0;
  bool flying = false;
  vehicle_state_t state{};
  const auto wall_start = std::chrono::steady_clock::now();
  const long steps = static_cast<long>(minutes * 60.0 / wind.dt);
  for (long i = 1; i <= steps; ++i) {
    if (!simulator.step()) break;
    if (i % 10 != 0) continue;  // the state at 100 Hz
    simulator.state_message(state);
    const auto bytes = encode(state);
    planner.on_state(bytes.data(), static_cast<int>(bytes.size()));
    if (planner.cycle_on_state_time()) ++report.replans;
    // Goals: the next end of the canyon once the vehicle has held the last one for 2 s.
    const ContinuousState& s = simulator.state();
    const Vector3 target = ends[report.goals % 2];
    const bool at_rest =
        s.v.norm() < 0.3 && (!flying || (s.p - ends[(report.goals + 1) % 2]).norm() < 0.5);
    settled_since = at_rest ? (settled_since == 0 ? state.utime : settled_since) : 0;
    const bool timed_out = flying && state.utime - goal_sent > 90000000;  // 90 s
    if ((settled_since != 0 && state.utime - settled_since >= 2000000) || timed_out ||
        (!flying && i > 1000)) {
      if (flying && !timed_out) ++report.arrived;
      if (flying)
        std::fprintf(stderr, "goal %d %s after %.1f s at (%.1f, %.1f, %.1f), %ld replans\n",
                     report.goals, timed_out ? "timed out" : "reached",
                     1e-6 * static_cast<double>(state.utime - goal_sent), s.p.x(), s.p.y(), s.p.z(),
                     report.replans);
      goal.utime = state.utime;
      goal.goal_id = ++report.goals;
      for (int j = 0; j < 3; ++j)
        goal.p[j] = target[j];
      goal.yaw = report.goals % 2 == 1 ? 0.0 : 3.14159265358979;
      const auto goal_bytes = encode(goal);
      planner.on_goal(goal_bytes.data(), static_cast<int>(goal_bytes.size()));
      goal_sent = state.utime;
      settled_since = 0;
      flying = true;
    }
    if (i % 60000 == 0) {  // every simulated minute
      const double rss = resident_mb();
      report.rss_max = std::max(report.rss_max, rss);
      if (i == 5 * 60000) report.rss_warm = rss;
    }
  }
  report.rss_end = resident_mb();
  report.rss_max = std::max(report.rss_max, report.rss_end);
  if (report.rss_warm == 0.0) report.rss_warm = report.rss_end;
  report.simulated_s = 1e-6 * static_cast<double>(simulator.utime() - t0);
  report.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const int reached_needed = std::max(0, report.goals - 1);  // the last one may be in flight
  std::printf(
      "soak: %.0f s simulated in %.0f s, %ld replans, %ld plans, %ld fallbacks, %ld invalid "
      "(worst dynamics residual %.2g), goals %d, arrived %d\n"
      "resident memory (MB): start %.1f, after 5 min %.1f, max %.1f, end %.1f (growth after "
      "warm-up %.2f MB/h)\n",
      report.simulated_s, report.wall_s, report.replans, report.plans, report.fallbacks,
      report.invalid, report.worst_residual, report.goals, report.arrived, report.rss_start,
      report.rss_warm, report.rss_max, report.rss_end,
      (report.rss_end - report.rss_warm) / std::max(1e-9, (report.simulated_s - 300.0) / 3600.0));
  for (const auto& [text, count] : reasons)
    std::printf("  fallback: %ld x %s\n", count, text.c_str());
  const nlohmann::json summary = {{"simulated_s", report.simulated_s},
                                  {"wall_s", report.wall_s},
                                  {"replans", report.replans},
                                  {"plans", report.plans},
                                  {"fallbacks", report.fallbacks},
                                  {"invalid", report.invalid},
                                  {"worst_dynamics_residual", report.worst_residual},
                                  {"goals", report.goals},
                                  {"arrived", report.arrived},
                                  {"rss_mb",
                                   {{"start", report.rss_start},
                                    {"warm", report.rss_warm},
                                    {"max", report.rss_max},
                                    {"end", report.rss_end}}}};
  if (!json.empty() && !process::write_json_file(json, summary)) {
    std::fprintf(stderr, "dmoc-soak: cannot write %s\n", json.c_str());
    return 1;
  }
  return report.invalid == 0 && report.arrived >= reached_needed ? 0 : 1;
}
