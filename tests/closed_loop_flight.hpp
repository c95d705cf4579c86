// The planner in closed loop with the simulated vehicle, in process and in lockstep, as
// dmoc-planner runs it: the flight harness of the receding-horizon tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/flight/end_game.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/sim/simulator.hpp"
#include "planner_scenarios.hpp"

// In dmoc::planner's own test namespace, so the planner's names read as in its sources.
namespace dmoc::planner::testing {

struct Flight {
  int replans = 0, new_plans = 0, fallbacks = 0, rejected = 0, prepared = 0;
  long replan_allocations = 0;  // replans and preparations after the first 3
  double final_error = 0.0, max_tracking_error = 0.0;
  double min_plan_clearance = 1e9;         // distance field, knots of every new plan
  double min_flown_plan_check = 1e9;       // exact check of every plan flown
  double min_flown_clearance = 1e9;        // exact, along the flown path (10 ms)
  double worst_dynamics_residual = 0.0;    // of every new plan, (10), (16), (17)
  std::vector<int> iterations;             // of every new window plan
  int full_plan_iterations = 0;            // of the first full plan, cold (coarse-to-fine totals)
  std::vector<flight::EndGame> end_games;  // each goal's, against its first full plan
};

// A goal given during the flight, at time `at` (s).
struct LaterGoal {
  Vector3 p = Vector3::Zero();
  double yaw = 0.0;
  double at = 0.0;
};

struct FlightSetup {
  ProblemDefinition base = dmoc::testing::scenario_a(16);
  RecedingHorizonOptions options;
  ContinuousState initial;
  Vector3 goal = Vector3(10, 5, 2);
  double goal_yaw = 0.0;
  std::vector<LaterGoal> later_goals;
  double seconds = 6.0;
  std::function<double(const Trajectory&)> min_clearance;  // optional, per new plan
  const octomap::OcTree* map = nullptr;  // optional: every plan is checked exactly (d_s)
  double safety_distance = 0.0;
};

inline FlightSetup scenario_a_setup(double seconds, WindowMode mode) {
  FlightSetup setup;
  setup.options.full_N = 32;
  setup.options.horizon_N = 24;
  setup.options.window = 2.0;
  setup.options.window_mode = mode;
  setup.seconds = seconds;
  return setup;
}

// The full plan as timed poses (the flight's time), for the end-game.
inline std::vector<flight::TimedPose> full_plan_poses(const RecedingHorizonPlanner& planner) {
  std::vector<flight::TimedPose> poses;
  const Trajectory& full = planner.full_plan();
  for (int k = 0; k <= full.N; ++k)
    poses.push_back(
        {planner.full_plan_start() + k * full.h, full.knots[k].p, so3::heading(full.knots[k].R)});
  return poses;
}

// Each goal's end-game: the poses flown from its plan's start to the next goal's.
inline std::vector<flight::EndGame> end_games(
    const std::vector<std::vector<flight::TimedPose>>& plans, const std::vector<double>& starts,
    const std::vector<flight::TimedPose>& flown) {
  std::vector<flight::EndGame> games;
  for (std::size_t g = 0; g < plans.size(); ++g) {
    const double end = g + 1 < starts.size() ? starts[g + 1] : 1e300;
    std::vector<flight::TimedPose> leg;
    for (const flight::TimedPose& pose : flown)
      if (pose.t >= starts[g] && pose.t < end) leg.push_back(pose);
    games.push_back(flight::end_game(plans[g], leg, plans[g].back().p));
  }
  return games;
}

inline double dynamics_residual(const TrajectoryNlp& nlp, const Trajectory& x,
                                std::vector<double>& c, std::vector<double>& g) {
  // The dynamics rows: reconstruction (10), rotation (16), translation (17).
  if (nlp.evaluate_constraints(x, c, g) != Status::ok) return 1e9;
  double worst = 0.0;
  for (int i = nlp.rows().row(RowFamily::dynamics); i < nlp.rows().dynamics_end(); ++i)
    worst = std::max(worst, std::abs(c[i]));
  return worst;
}

// The planner in closed loop with the simulated vehicle, as dmoc-planner runs it: replan,
// exact check (a failing new plan falls back), publish, then prepare the next step.
inline Flight fly(const sim::SimulatorOptions& sim_options, FlightSetup setup) {
  // No wall-clock deadlines in tests: the iteration caps bound the work, deterministically.
  setup.options.replan_deadline = 1e3;
  setup.options.first_window_deadline = 1e3;
  setup.options.full_deadline = 1e3;
  RecedingHorizonPlanner planner(setup.base, setup.options);
  const TrajectoryNlp& window_nlp = planner.window_solver().nlp();
  std::vector<double> c(window_nlp.equality_count()), g(window_nlp.inequality_count());
  const std::int64_t t0 = 1000000;
  sim::Simulator simulator(setup.base.vehicle, sim_options, setup.initial, t0);
  auto now = [&] { return 1e-6 * static_cast<double>(simulator.utime() - t0); };
  auto publish = [&](const ReplanResult& r, plan_t& plan) {
    messages::to_plan(planner.plan(), simulator.utime(), 1,
                      t0 + static_cast<std::int64_t>(std::llround(r.start_time * 1e6)), 0, plan);
    simulator.set_plan(plan);
  };
  ExactCheckOptions check;
  check.substeps = 2;
  const BodyGeometry& body = setup.base.vehicle.body;
  plan_t plan;
  // As dmoc-planner does: the controls the vehicle applies come with its state.
  auto report_applied = [&] {
    planner.set_applied_controls(simulator.applied().u, simulator.applied().alpha,
                                 simulator.mode() == vehicle_state_t::MODE_TRACKING);
  };
  report_applied();
  const ReplanResult first = planner.set_goal(setup.goal, setup.goal_yaw, simulator.state(), now());
  EXPECT_EQ(first.source, PlanSource::new_plan);
  publish(first, plan);
  std::vector<std::vector<flight::TimedPose>> goal_plans{full_plan_poses(planner)};
  std::vector<double> goal_starts{planner.full_plan_start()};
  std::vector<flight::TimedPose> flown;
  std::size_t next_goal = 0;
  double last_start = first.start_time;
  Flight f;
  f.full_plan_iterations = first.summary.iterations;
  const int steps_per_replan = 50;  // 20 Hz at 1 kHz
  const int total = static_cast<int>(setup.seconds / sim_options.dt);
  for (int i = 1; i <= total; ++i) {
    EXPECT_TRUE(simulator.step());
    const ContinuousState& state = simulator.state();
    if (i % 10 == 0) flown.push_back({now(), state.p, so3::heading(state.R)});
    if (setup.map && i % 10 == 0) {
      f.min_flown_clearance = std::min(f.min_flown_clearance,
                                       hull_clearance(*setup.map, body, state.R, state.p, check));
    }
    if (i % steps_per_replan != 0) continue;
    const double t = now();
    if (next_goal < setup.later_goals.size() && t >= setup.later_goals[next_goal].at) {
      const LaterGoal& later = setup.later_goals[next_goal++];
      report_applied();
      const ReplanResult r = planner.set_goal(later.p, later.yaw, state, t);
      EXPECT_EQ(r.source, PlanSource::new_plan);
      publish(r, plan);
      goal_plans.push_back(full_plan_poses(planner));
      goal_starts.push_back(planner.full_plan_start());
      planner.prepare(t + 0.05);
      continue;
    }
    const long before = dmoc::diagnostics::allocation_count();
    report_applied();
    ReplanResult r = planner.replan(state, t);
    long allocations = dmoc::diagnostics::allocation_count() - before;
    ++f.replans;
    if (r.source == PlanSource::new_plan) {
      f.iterations.push_back(r.summary.iterations);
      f.worst_dynamics_residual =
          std::max(f.worst_dynamics_residual, dynamics_residual(window_nlp, planner.plan(), c, g));
      if (setup.min_clearance)
        f.min_plan_clearance = std::min(f.min_plan_clearance, setup.min_clearance(planner.plan()));
      if (r.prepared) ++f.prepared;
    }
    if (setup.map) {
      ExactCheckResult exact =
          check_plan(planner.plan(), body, *setup.map, setup.safety_distance, check);
      if (!exact.ok && r.source == PlanSource::new_plan) {
        ++f.rejected;
        r = planner.reject_new_plan(state, t, "new plan failed the exact clearance check");
        exact = check_plan(planner.plan(), body, *setup.map, setup.safety_distance, check);
      }
      f.min_flown_plan_check = std::min(f.min_flown_plan_check, exact.min_clearance);
    }
    if (r.source == PlanSource::new_plan)
      ++f.new_plans;
    else
      ++f.fallbacks;
    publish(r, plan);
    last_start = r.start_time;
    const long before_prepare = dmoc::diagnostics::allocation_count();
    planner.prepare(t + 0.05);
    allocations += dmoc::diagnostics::allocation_count() - before_prepare;
    if (f.replans > 3) f.replan_allocations += allocations;
    const Knot expected = sample(planner.full_plan(), t - planner.full_plan_start());
    if (std::getenv("DMOC_TRACE"))  // a per-replan trace for diagnosis
      std::fprintf(stderr, "t %6.2f %-22s %-15s it %3d error %6.3f miss %.4f %s\n", t,
                   to_string(r.source), to_string(r.summary.status), r.summary.iterations,
                   (state.p - expected.p).norm(), r.terminal_miss, r.reason);
    f.max_tracking_error = std::max(f.max_tracking_error, (state.p - expected.p).norm());
  }
  (void)last_start;
  const Vector3 last_goal = setup.later_goals.empty() ? setup.goal : setup.later_goals.back().p;
  f.final_error = (simulator.state().p - last_goal).norm();
  f.end_games = end_games(goal_plans, goal_starts, flown);
  return f;
}

inline int median(std::vector<int> v) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace dmoc::planner::testing
