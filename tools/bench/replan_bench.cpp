// dmoc-bench-replan: window replans over the canyon flight (window N = 40 with terrain
// clearance, 20 Hz, in process with the simulated vehicle in wind and model mismatch),
// flown once with real-time-iteration windows and once with converged windows, every plan
// checked exactly before it is flown (as dmoc-planner does). No wall-clock deadline, so
// every replan is measured to completion. Reports medians, p99 and max of the replan
// (preparation + feedback), each phase, the exact check, iterations, heap allocations,
// the CPU share at 20 Hz, and the flight's quality: final error, tracking error, the flown
// path's exact clearance and the cost of the flown controls.
//   dmoc-bench-replan [SCENARIO.yaml] [--window-solver real_time|converged|both]
//                     [--seconds s] [--json FILE]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/planner/verify/separation_check.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/process/statistics.hpp"
#include "dmoc/sim/simulator.hpp"
#include "profile_table.hpp"

namespace {

using namespace dmoc;
using process::percentile;
using namespace dmoc::planner;
using Clock = std::chrono::steady_clock;

double milliseconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

struct Flight {
  WindowMode mode = WindowMode::real_time;
  std::vector<double> replan_ms, prepare_ms, feedback_ms, check_ms, iterations, factorizations;
  std::vector<double> step_ms;  // real time: replans that were real-time steps (prepared)
  long allocations_max = 0;
  int replans = 0, new_plans = 0, fallbacks = 0, rejected = 0, unprepared = 0;
  double cpu_seconds = 0.0;
  double final_error = 0.0, tracking_error_max = 0.0, min_clearance = 1e9, control_cost = 0.0;
  double published_min_clearance = 1e9;  // exact, of every plan flown
  // --profile: the solver's time by category, summed over the windows solved (real time:
  // the prepared steps' feedback, per QP iteration) and the preparations.
  planner::SolveProfile window_profile, prepare_profile;
  double window_seconds = 0.0, prepare_seconds = 0.0;
  int window_iterations = 0, preparations = 0;
  double last_prepare_ms = 0.0;  // the solve time of the step the next replan feeds back
};

void add(planner::SolveProfile& to, const planner::SolveProfile& from) {
  for (int c = 0; c < planner::kProfileCategories; ++c)
    to.seconds[c] += from.seconds[c];
}

// The daemon's defaults (window N 40 over 3 s) and, as dmoc-planner, the full plan at the
// scenario's N, at most 128 (refined to 256); no deadlines, so that times are measured.
RecedingHorizonOptions bench_options(const config::Scenario& scenario, WindowMode mode,
                                     int neighbours) {
  RecedingHorizonOptions options;
  options.max_neighbours = neighbours;
  options.full_N = std::clamp(scenario.problem.N, 4, 128);
  options.window_mode = mode;
  options.replan_deadline = 1e3;
  options.first_window_deadline = 1e3;
  options.full_deadline = 1e3;
  return options;
}

// One replan's counts and times (ms): the feedback solve, the preparation, the check.
void record(const ReplanResult& r, double feedback, double preparation, double check_ms,
            double fed_back_ms, Flight& f) {
  f.factorizations.push_back(r.summary.factorizations);
  ++f.replans;
  if (r.source == PlanSource::new_plan) ++f.new_plans;
  if (r.source != PlanSource::new_plan) ++f.fallbacks;
  f.check_ms.push_back(check_ms);
  f.iterations.push_back(r.summary.iterations);
  const bool step = r.summary.status == SolveStatus::real_time_step;
  if (r.source == PlanSource::new_plan &&
      (f.mode == WindowMode::converged || (r.prepared && step))) {
    // A feedback's solve_ms includes its preparation's.
    add(f.window_profile, r.summary.profile);
    f.window_seconds += 1e-3 * (r.summary.solve_ms - (step ? fed_back_ms : 0.0));
    f.window_iterations += r.summary.iterations;
  }
  if (f.mode == WindowMode::real_time) {
    if (!r.prepared) ++f.unprepared;
    f.feedback_ms.push_back(feedback);
    f.prepare_ms.push_back(preparation);
    f.replan_ms.push_back(feedback + (f.prepare_ms.size() > 1 ? f.prepare_ms.rbegin()[1] : 0.0));
    if (r.prepared) f.step_ms.push_back(f.replan_ms.back());
  } else {
    f.replan_ms.push_back(feedback);
  }
}

// Neighbour j flies the vehicle's own full plan 6 + 3 j m above it (3 m and more in the
// downwash metric, clear of the rows' 2.4 m): every row evaluated, none binding. Each
// sends, at every replan, as a fleet's 20 Hz traffic, the next 3 s of its plan (41
// samples; at rest at its end once it has ended).
void update_neighbours(RecedingHorizonPlanner& planner, const HelicopterParameters& vehicle,
                       int count, double t, std::int64_t sequence) {
  NeighbourPlan q;
  const Trajectory& full = planner.full_plan();
  q.n = kMaxNeighbourSamples;
  q.dt = 3.0 / (q.n - 1);
  q.start = t;
  q.sent = t;
  q.sequence = sequence;
  q.hull_count = vehicle.body.hull_vertex_count;
  for (int i = 0; i < q.hull_count; ++i)
    q.hull[i] = vehicle.body.hull_vertices[i];
  for (int j = 0; j < count; ++j) {
    q.vehicle_id = j + 2;
    for (int k = 0; k < q.n; ++k) {
      const double along = t - planner.full_plan_start() + k * q.dt;
      const ContinuousState s = state_at(vehicle, full, along);
      q.p[k] = s.p + Vector3(0.0, 0.0, 6.0 + 3.0 * j);
      q.v[k] = along < full.duration() ? s.v : Vector3::Zero();
      q.R[k] = s.R;
    }
    planner.update_neighbour(q);
  }
}

Flight fly(const config::Scenario& scenario, WindowMode mode, double seconds, int neighbours,
           bool profile) {
  Flight f;
  f.mode = mode;
  RecedingHorizonOptions options = bench_options(scenario, mode, neighbours);
  options.profile = profile;
  RecedingHorizonPlanner planner(scenario.problem, options);
  const sim::SimulatorOptions wind = sim::default_weather();
  ContinuousState initial;
  initial.p = scenario.problem.boundary.p_initial;
  const std::int64_t t0 = 1000000;
  sim::Simulator simulator(scenario.problem.vehicle, wind, initial, t0);
  plan_t plan;
  messages::reserve(plan);
  double start_time = 0.0;
  auto publish = [&](const ReplanResult& r) {
    start_time = r.start_time;
    messages::to_plan(planner.plan(), simulator.utime(), 1,
                      t0 + static_cast<std::int64_t>(std::llround(r.start_time * 1e6)), 0, plan);
    simulator.set_plan(plan);
  };
  const Vector3 goal = scenario.problem.boundary.p_final;
  publish(planner.set_goal(goal, scenario.problem.boundary.yaw_final, simulator.state(), 0.0));
  ExactCheckOptions check;
  check.substeps = 2;
  const BodyGeometry& body = scenario.problem.vehicle.body;
  const double d_s = scenario.problem.terrain.safety_distance;
  const double period = 0.05;
  const int steps = static_cast<int>(seconds / wind.dt);
  for (int i = 1; i <= steps; ++i) {
    if (!simulator.step()) break;
    const double t = 1e-6 * static_cast<double>(simulator.utime() - t0);
    const ContinuousState& state = simulator.state();
    f.control_cost += wind.dt * scenario.problem.weights.w_u * simulator.applied().u.squaredNorm();
    if (i % 10 == 0) {
      f.tracking_error_max = std::max(f.tracking_error_max,
                                      (state.p - sample(planner.plan(), t - start_time).p).norm());
      f.min_clearance =
          std::min(f.min_clearance, hull_clearance(*scenario.map, body, state.R, state.p, check));
    }
    if (i % 50 != 0) continue;
    if (neighbours > 0) update_neighbours(planner, scenario.problem.vehicle, neighbours, t, i);
    const long before = diagnostics::allocation_count();
    const double cpu_before = cpu_seconds();
    const auto start = Clock::now();
    ReplanResult r = planner.replan(state, t);
    const auto solved = Clock::now();
    long allocations = diagnostics::allocation_count() - before;
    ExactCheckResult exact = check_plan(planner.plan(), body, *scenario.map, d_s, check);
    if (neighbours > 0) {  // and hull to hull against the neighbours, as the daemon checks
      Separation separation = planner.plan_separation();
      separation.start_time = r.start_time;
      separation.now = t;
      if (!check_separation(planner.plan(), body, planner.neighbours(), separation,
                            options.separation_distance)
               .ok)
        exact.ok = false;
    }
    if (!exact.ok && r.source == PlanSource::new_plan) {
      ++f.rejected;
      r = planner.reject_new_plan(state, t, "new plan failed the exact clearance check");
      exact = check_plan(planner.plan(), body, *scenario.map, d_s, check);
    }
    const auto checked = Clock::now();
    publish(r);
    f.published_min_clearance = std::min(f.published_min_clearance, exact.min_clearance);
    const auto prepare_start = Clock::now();
    const long before_prepare = diagnostics::allocation_count();
    const double fed_back_ms = f.last_prepare_ms;
    const SolveSummary preparation = planner.prepare(t + period);  // the next step, early
    const auto prepared = Clock::now();
    f.last_prepare_ms = preparation.solve_ms;
    if (preparation.status == SolveStatus::real_time_step) {
      add(f.prepare_profile, preparation.profile);
      f.prepare_seconds += 1e-3 * preparation.solve_ms;
      ++f.preparations;
    }
    allocations += diagnostics::allocation_count() - before_prepare;
    f.cpu_seconds += cpu_seconds() - cpu_before;
    if (f.replans >= 3) f.allocations_max = std::max(f.allocations_max, allocations);
    record(r, milliseconds(start, solved), milliseconds(prepare_start, prepared),
           milliseconds(solved, checked), fed_back_ms, f);
  }
  f.final_error = (simulator.state().p - goal).norm();
  return f;
}

void print_row(const char* name, const std::vector<double>& v, const char* format) {
  char line[160];
  std::snprintf(line, sizeof line, "| %%s | %s | %s | %s |\n", format, format, format);
  std::printf(line, name, percentile(v, 0.5), percentile(v, 0.99), percentile(v, 1.0));
}

void print_profile(const Flight& f) {
  std::printf("\nms per unit (share), summed over the flight's windows\n\n");
  bench::print_profile_header("windows | unit", "---|---|");
  if (f.mode == WindowMode::real_time) {
    bench::print_profile_row("real time | preparation", f.prepare_profile, f.prepare_seconds,
                             f.preparations);
    bench::print_profile_row("real time | QP iteration of a prepared step's feedback",
                             f.window_profile, f.window_seconds, f.window_iterations);
  } else {
    bench::print_profile_row("converged | SQP iteration", f.window_profile, f.window_seconds,
                             f.window_iterations);
  }
}

void print(const Flight& f, double seconds) {
  std::printf("\n%s windows: %d replans, %d new plans, %d fallbacks (%d failed the exact check)",
              to_string(f.mode), f.replans, f.new_plans, f.fallbacks, f.rejected);
  if (f.mode == WindowMode::real_time) std::printf(", %d prepared in the replan", f.unprepared);
  std::printf("\n| | median | p99 | max |\n|---|---|---|---|\n");
  print_row("replan (ms)", f.replan_ms, "%.3f");
  if (f.mode == WindowMode::real_time) {
    print_row("replan, prepared real-time steps (ms)", f.step_ms, "%.3f");
    print_row("feedback (ms)", f.feedback_ms, "%.3f");
    print_row("preparation (ms)", f.prepare_ms, "%.3f");
  }
  print_row("exact check (ms)", f.check_ms, "%.3f");
  print_row("iterations", f.iterations, "%.0f");
  print_row("factorizations", f.factorizations, "%.0f");
  std::printf("heap allocations per replan and preparation (max after the first 3): %ld\n",
              f.allocations_max);
  std::printf("CPU at 20 Hz (replan, check, preparation): %.1f %% of one core\n",
              100.0 * f.cpu_seconds / std::max(1, f.replans) * 20.0);
  std::printf(
      "flight (%.0f s): final error %.3f m, tracking error max %.3f m, flown exact clearance "
      "%.3f m, published plans' exact clearance >= %.3f m, flown control cost %.2f\n",
      seconds, f.final_error, f.tracking_error_max, f.min_clearance, f.published_min_clearance,
      f.control_cost);
}

nlohmann::json flight_json(const Flight& f) {
  auto stats = [](const std::vector<double>& v) {
    return nlohmann::json{
        {"p50", percentile(v, 0.5)}, {"p99", percentile(v, 0.99)}, {"max", percentile(v, 1.0)}};
  };
  nlohmann::json out = {
      {"replan_ms", stats(f.replan_ms)},
      {"exact_check_ms", stats(f.check_ms)},
      {"iterations", stats(f.iterations)},
      {"factorizations", stats(f.factorizations)},
      {"replans", f.replans},
      {"new_plans", f.new_plans},
      {"fallbacks", f.fallbacks},
      {"rejected", f.rejected},
      {"allocations_per_cycle", f.allocations_max},
      {"cpu_percent_at_20hz", 100.0 * f.cpu_seconds / std::max(1, f.replans) * 20.0},
      {"final_error_m", f.final_error},
      {"tracking_error_max_m", f.tracking_error_max},
      {"flown_min_clearance_m", f.min_clearance},
      {"published_min_clearance_m", f.published_min_clearance},
      {"control_cost", f.control_cost}};
  if (f.mode == WindowMode::real_time) {
    out["step_ms"] = stats(f.step_ms);
    out["feedback_ms"] = stats(f.feedback_ms);
    out["prepare_ms"] = stats(f.prepare_ms);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "config/scenarios/canyon.yaml", json, modes = "both";
  double seconds = 20.0;
  int neighbours = 0;
  process::CommandLine command_line(
      "dmoc-bench-replan",
      "Window replans over the canyon flight, real-time iteration against converged.");
  command_line.positional("scenario", path, "scenario YAML", false);
  command_line.choice("--window-solver", modes, {"real_time", "converged", "both"},
                      "window replans");
  command_line.option("--seconds", seconds, "simulated flight", 1e-3);
  command_line.option("--json", json, "write the results here");
  bool profile = false;
  command_line.flag("--profile", profile,
                    "the solver's time by category (SolverOptions::profile), per iteration");
  command_line.option("--neighbours", neighbours,
                      "neighbours the windows plan around (each 6 + 3 j m above the vehicle)", 0,
                      kMaxNeighbours);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::vector<WindowMode> run;
  WindowMode one{};
  if (modes == "both") {
    run = {WindowMode::real_time, WindowMode::converged};
  } else if (parse_window_mode(modes.c_str(), one)) {
    run = {one};
  } else {
    std::fprintf(stderr, "dmoc-bench-replan: unknown window solver '%s'\n", modes.c_str());
    return 2;
  }
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(path, scenario);
  if (!loaded.ok || !scenario.map) {
    std::fprintf(stderr, "dmoc-bench-replan: %s\n",
                 loaded.ok ? "the scenario has no terrain map" : loaded.error.c_str());
    return 2;
  }
  std::printf("window replans over %s (window N = 40 over 3.0 s, 20 Hz, %d neighbours)\n",
              scenario.name.c_str(), neighbours);
  std::vector<Flight> flights;
  for (WindowMode mode : run) {
    flights.push_back(fly(scenario, mode, seconds, neighbours, profile));
    print(flights.back(), seconds);
    if (profile) print_profile(flights.back());
  }
  if (flights.size() == 2) {
    const Flight &rti = flights[0], &converged = flights[1];
    std::printf(
        "\nratios (real time / converged): replan median %.3f, p99 %.3f; control cost %.4f\n",
        percentile(rti.replan_ms, 0.5) / percentile(converged.replan_ms, 0.5),
        percentile(rti.replan_ms, 0.99) / percentile(converged.replan_ms, 0.99),
        rti.control_cost / converged.control_cost);
  }
  nlohmann::json results = {{"seconds", seconds}};
  for (const Flight& f : flights)
    results[to_string(f.mode)] = flight_json(f);
  if (!json.empty() && !process::write_json_file(json, results)) {
    std::fprintf(stderr, "dmoc-bench-replan: cannot write %s\n", json.c_str());
    return 1;
  }
  return 0;
}
