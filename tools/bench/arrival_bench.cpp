// dmoc-bench-arrival: how the scenario's flight ends against its full plan, in lockstep and
// in process (window replans at 20 Hz, every plan checked exactly as dmoc-planner does),
// under a choice of planner variants and weathers. One row per flight: the end-game
// (dmoc/flight/end_game.hpp) and the flight's tracking and clearance.
//   dmoc-bench-arrival [SCENARIO.yaml] [--variants a,b,...] [--weathers a,b,...]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/flight/end_game.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/sim/simulator.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

struct Row {
  flight::EndGame end;
  double final_error = 0.0, tracking_max = 0.0, clearance = 1e9;
  int replans = 0, fallbacks = 0;
};

// A planner variant by name: the daemon's defaults with one contributor changed; false
// when unknown.
bool variant_options(const std::string& name, RecedingHorizonOptions& o, ProblemDefinition& P) {
  if (name == "default") return true;
  if (name.find('+') != std::string::npos) {  // a+b: both
    const std::size_t plus = name.find('+');
    return variant_options(name.substr(0, plus), o, P) &&
           variant_options(name.substr(plus + 1), o, P);
  }
  if (name == "no_sideslip") {  // the scenario without its sideslip term (full plan too)
    P.weights.w_sideslip = 0.0;
    return true;
  }
  // NAME:VALUE sets one option.
  const std::pair<const char*, double*> numbers[] = {
      {"track_weight:", &o.track_weight},
      {"track_heading_weight:", &o.track_heading_weight},
      {"return:", &o.track_return_time},
      {"return_acceleration:", &o.track_return_acceleration},
      {"terminal_tolerance:", &o.terminal_tolerance},
      {"disturbance_max:", &o.disturbance_max}};
  for (const auto& [prefix, field] : numbers) {
    const std::size_t length = std::strlen(prefix);
    if (name.compare(0, length, prefix) == 0) {
      *field = std::atof(name.c_str() + length);
      return true;
    }
  }
  if (name == "converged") {
    o.window_mode = WindowMode::converged;
  } else if (name == "no_disturbance") {
    o.disturbance_max = 0.0;
  } else if (name == "no_goal_integral") {
    o.goal_integral_gain = 0.0;
  } else if (name == "no_tracking") {
    o.track_weight = o.track_heading_weight = 0.0;
  } else if (name == "no_disturbance_no_integral") {
    o.disturbance_max = 0.0;
    o.goal_integral_gain = 0.0;
  } else {
    return false;
  }
  return true;
}

// A weather by name: calm (no wind, no drag, the model's mass), drag (calm air with the
// simulator's drag), mass (calm, 3 % heavier), default (config/sim/default.yaml).
bool weather_options(const std::string& name, sim::SimulatorOptions& o) {
  const sim::SimulatorOptions full = sim::default_weather();
  o = sim::SimulatorOptions{};
  if (name == "calm") return true;
  if (name == "drag") {
    o.wind.drag = full.wind.drag;
  } else if (name == "mass") {
    o.mass_scale = full.mass_scale;
  } else if (name == "default") {
    o = full;
  } else {
    return false;
  }
  return true;
}

flight::TimedPose pose_of(double t, const Vector3& p, const Matrix3& R) {
  return {t, p, so3::heading(R)};
}

Row fly(const config::Scenario& scenario, const ProblemDefinition& P,
        const RecedingHorizonOptions& options, const sim::SimulatorOptions& weather,
        double extra_seconds, bool trace) {
  RecedingHorizonPlanner planner(P, options);
  ContinuousState initial;
  initial.p = P.boundary.p_initial;
  const std::int64_t t0 = 1000000;
  sim::Simulator simulator(P.vehicle, weather, initial, t0);
  auto now = [&] { return 1e-6 * static_cast<double>(simulator.utime() - t0); };
  plan_t plan;
  messages::reserve(plan);
  auto publish = [&](const ReplanResult& r) {
    messages::to_plan(planner.plan(), simulator.utime(), 1,
                      t0 + static_cast<std::int64_t>(std::llround(r.start_time * 1e6)), 0, plan);
    simulator.set_plan(plan);
  };
  const Vector3 goal = P.boundary.p_final;
  publish(planner.set_goal(goal, P.boundary.yaw_final, simulator.state(), now()));
  // The goal's full plan, as flown from its start.
  std::vector<flight::TimedPose> planned, flown;
  const Trajectory& full = planner.full_plan();
  for (int k = 0; k <= full.N; ++k) {
    const Knot knot = sample(full, k * full.h);
    planned.push_back(pose_of(planner.full_plan_start() + k * full.h, knot.p, knot.R));
  }
  ExactCheckOptions check;
  check.substeps = 2;
  Row row;
  const int steps = static_cast<int>((full.duration() + extra_seconds) / weather.dt);
  for (int i = 1; i <= steps; ++i) {
    if (!simulator.step()) break;
    const ContinuousState& state = simulator.state();
    if (i % 10 == 0) {
      flown.push_back(pose_of(now(), state.p, state.R));
      row.clearance = std::min(
          row.clearance, hull_clearance(*scenario.map, P.vehicle.body, state.R, state.p, check));
    }
    if (i % 50 != 0) continue;
    const double t = now();
    planner.set_applied_controls(simulator.applied().u, simulator.applied().alpha,
                                 simulator.mode() == vehicle_state_t::MODE_TRACKING);
    ReplanResult r = planner.replan(state, t);
    if (r.source == PlanSource::new_plan &&
        !check_plan(planner.plan(), P.vehicle.body, *scenario.map, P.terrain.safety_distance, check)
             .ok)
      r = planner.reject_new_plan(state, t, "new plan failed the exact clearance check");
    ++row.replans;
    if (r.source != PlanSource::new_plan) ++row.fallbacks;
    publish(r);
    planner.prepare(t + 0.05);
    const Knot expected = sample(full, t - planner.full_plan_start());
    row.tracking_max = std::max(row.tracking_max, (state.p - expected.p).norm());
    double window_off = 0.0, window_dz = 0.0;
    const Trajectory& w = planner.plan();
    for (int j = 0; j <= w.N; ++j) {
      const Knot f = sample(full, r.start_time + j * w.h - planner.full_plan_start());
      if ((w.knots[j].p - f.p).norm() > window_off) {
        window_off = (w.knots[j].p - f.p).norm();
        window_dz = w.knots[j].p.z() - f.p.z();
      }
    }
    if (trace)
      std::fprintf(stderr, "window off %.2f dz %.2f (T %.2f) ", window_off, window_dz,
                   w.duration());
    if (trace)
      std::fprintf(stderr,
                   "t %6.2f p %7.2f %6.2f %5.2f plan %7.2f %6.2f %5.2f off %.2f yaw %6.1f plan "
                   "%6.1f %s %s\n",
                   t, state.p.x(), state.p.y(), state.p.z(), expected.p.x(), expected.p.y(),
                   expected.p.z(), (state.p - expected.p).norm(),
                   so3::heading(state.R) * 180.0 / M_PI, so3::heading(expected.R) * 180.0 / M_PI,
                   to_string(r.source), r.reason);
  }
  row.final_error = (simulator.state().p - goal).norm();
  row.end = flight::end_game(planned, flown, goal);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "config/scenarios/canyon.yaml";
  std::string variants = "default,converged,no_disturbance,no_goal_integral";
  std::string weathers = "default";
  double extra = 8.0;
  bool trace = false;
  process::CommandLine command_line(
      "dmoc-bench-arrival",
      "How a lockstep flight ends against its full plan, per planner variant and weather.");
  command_line.positional("scenario", path, "scenario YAML with a terrain map", false);
  command_line.option("--variants", variants,
                      "comma-separated: default, converged, no_disturbance, no_goal_integral, "
                      "no_disturbance_no_integral, no_tracking, no_sideslip, track_weight:W, "
                      "track_heading_weight:W, return:S, return_acceleration:A, "
                      "terminal_tolerance:M, disturbance_max:F, a+b (both)");
  command_line.option("--weathers", weathers, "comma-separated: calm, drag, mass, default");
  command_line.option("--extra-seconds", extra, "flown past the full plan's end (s)", 0.0, 600.0);
  command_line.flag("--trace", trace, "a line per replan on stderr");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(path, scenario);
  if (!loaded.ok || !scenario.map) {
    std::fprintf(stderr, "dmoc-bench-arrival: %s\n",
                 loaded.ok ? "the scenario has no terrain map" : loaded.error.c_str());
    return 2;
  }
  std::printf(
      "| variant | weather | arrival delay (s) | settle delay (s) | from plan, equal times (m) | "
      "from plan's path (m) | sink (m) | heading off (deg) | tracking max (m) | final error "
      "(m) | clearance (m) | fallbacks |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
      "---:|\n");
  for (const std::string& v : process::split_list(variants)) {
    for (const std::string& w : process::split_list(weathers)) {
      RecedingHorizonOptions options;
      sim::SimulatorOptions weather;
      ProblemDefinition P = scenario.problem;
      if (!variant_options(v, options, P) || !weather_options(w, weather)) {
        std::fprintf(stderr, "dmoc-bench-arrival: unknown variant '%s' or weather '%s'\n",
                     v.c_str(), w.c_str());
        return 2;
      }
      options.full_N = std::clamp(scenario.problem.N, 4, 128);
      options.replan_deadline = options.first_window_deadline = options.full_deadline = 1e3;
      const Row r = fly(scenario, P, options, weather, extra, trace);
      const flight::EndGame& e = r.end;
      std::printf(
          "| %s | %s | %s | %s | %.2f | %.2f | %.2f | %.1f | %.2f | %.3f | %.2f | %d of %d |\n",
          v.c_str(), w.c_str(),
          e.arrived ? std::to_string(e.arrival_delay).substr(0, 5).c_str() : "never",
          e.settled ? std::to_string(e.settle_delay).substr(0, 5).c_str() : "never",
          e.max_distance_at_equal_times, e.max_distance_in_space, e.max_sink,
          e.max_heading_deviation * 180.0 / M_PI, r.tracking_max, r.final_error, r.clearance,
          r.fallbacks, r.replans);
      std::fflush(stdout);
    }
  }
  return 0;
}
