// dmoc-bench-replan: the receding-horizon replan latency over the canyon flight (window
// N = 40 with terrain clearance, 20 Hz, in process with the simulated vehicle in wind and
// model mismatch, no wall-clock deadline so every replan is measured to completion).
// Reports the median, p99 and max of the replan time, the exact check time, iterations,
// heap allocations per replan, and the CPU share of one core that 20 Hz implies.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "dmoc/planner/exact_check.hpp"
#include "dmoc/planner/receding_horizon.hpp"
#include "messages.hpp"
#include "scenario_config.hpp"
#include "simulator.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;
using Clock = std::chrono::steady_clock;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - 1)];
}

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "config/scenarios/canyon.yaml";
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(path, scenario);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-bench-replan: %s\n", loaded.error.c_str());
    return 2;
  }
  RecedingHorizonOptions options;  // the daemon's defaults: full N 64, window N 40 over 3 s
  options.replan_deadline = 1e3;
  options.full_deadline = 1e3;
  RecedingHorizonPlanner planner(scenario.problem, options);
  sim::SimulatorOptions wind;  // config/sim/default.yaml
  wind.wind.steady = Vector3(0.5, 0.0, 0.0);
  wind.wind.gust_amplitude = 0.3;
  wind.wind.drag = 0.2;
  wind.mass_scale = 1.03;
  wind.inertia_scale = 1.05;
  ContinuousState initial;
  initial.p = scenario.problem.boundary.p_initial;
  const std::int64_t t0 = 1000000;
  sim::Simulator simulator(scenario.problem.vehicle, wind, initial, t0);
  plan_t plan;
  messages::reserve(plan);
  auto publish = [&](const ReplanResult& r) {
    messages::to_plan(planner.plan(), simulator.utime(), 1,
                      t0 + static_cast<std::int64_t>(std::llround(r.start_time * 1e6)), 0, plan);
    simulator.set_plan(plan);
  };
  const ReplanResult first =
      planner.set_goal(scenario.problem.boundary.p_final, scenario.problem.boundary.yaw_final,
                       simulator.state(), 0.0);
  publish(first);
  std::vector<double> replan_ms, check_ms, iterations;
  long allocations_max = 0, new_plans = 0;
  double replan_cpu = 0.0;
  ExactCheckOptions check;
  check.substeps = 2;
  const int steps = static_cast<int>(20.0 / wind.dt);  // a 20 s flight, arrival and hold
  for (int i = 1; i <= steps; ++i) {
    if (!simulator.step()) return 1;
    if (i % 50 != 0) continue;
    const double t = 1e-6 * static_cast<double>(simulator.utime() - t0);
    const long before = diagnostics::allocation_count();
    const double cpu_before = cpu_seconds();
    const auto start = Clock::now();
    const ReplanResult r = planner.replan(simulator.state(), t);
    const auto solved = Clock::now();
    replan_cpu += cpu_seconds() - cpu_before;
    if (replan_ms.size() >= 3)
      allocations_max = std::max(allocations_max, diagnostics::allocation_count() - before);
    check_plan(planner.plan(), scenario.problem.vehicle.body, *scenario.map,
               scenario.problem.terrain.safety_distance, check);
    const auto checked = Clock::now();
    replan_ms.push_back(std::chrono::duration<double, std::milli>(solved - start).count());
    check_ms.push_back(std::chrono::duration<double, std::milli>(checked - solved).count());
    iterations.push_back(r.summary.iterations);
    if (r.source == PlanSource::new_plan) ++new_plans;
    publish(r);
  }
  const double cycles = static_cast<double>(replan_ms.size());
  double check_total = 0.0;
  for (double v : check_ms)
    check_total += v;
  std::printf(
      "replan over the canyon flight (window N = %d over %.1f s, terrain, 20 Hz), %zu "
      "replans, %ld new plans\n",
      options.horizon_N, options.window, replan_ms.size(), new_plans);
  std::printf("| | median | p99 | max |\n|---|---|---|---|\n");
  std::printf("| replan (ms) | %.2f | %.2f | %.2f |\n", percentile(replan_ms, 0.5),
              percentile(replan_ms, 0.99), percentile(replan_ms, 1.0));
  std::printf("| exact check (ms) | %.2f | %.2f | %.2f |\n", percentile(check_ms, 0.5),
              percentile(check_ms, 0.99), percentile(check_ms, 1.0));
  std::printf("| iterations | %.0f | %.0f | %.0f |\n", percentile(iterations, 0.5),
              percentile(iterations, 0.99), percentile(iterations, 1.0));
  std::printf("heap allocations per replan (max after the first 3): %ld\n", allocations_max);
  std::printf("CPU at 20 Hz: replans %.1f %% of one core, with the exact check %.1f %%\n",
              100.0 * replan_cpu / cycles * 20.0,
              100.0 * (replan_cpu + 1e-3 * check_total) / cycles * 20.0);
  return 0;
}
