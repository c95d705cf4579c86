// Receding-horizon replanning in closed loop with the simulated vehicle (in process, in
// lockstep): it arrives, replans warm, and replans allocate nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include "allocation_counter.hpp"
#include "dmoc/planner/receding_horizon.hpp"
#include "messages.hpp"
#include "planner_scenarios.hpp"
#include "scenario_config.hpp"
#include "simulator.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

struct Flight {
  int replans = 0, new_plans = 0, fallbacks = 0, max_iterations = 0;
  long replan_allocations = 0;
  double final_error = 0.0, max_tracking_error = 0.0;
  double min_plan_clearance = 1e9;
  std::vector<int> iterations;
};

struct FlightSetup {
  ProblemDefinition base = dmoc::testing::scenario_a(16);
  RecedingHorizonOptions options;
  ContinuousState initial;
  Vector3 goal = Vector3(10, 5, 2);
  double seconds = 6.0;
  std::function<double(const Trajectory&)> min_clearance;  // optional, per new plan
};

FlightSetup scenario_a_setup(double seconds) {
  FlightSetup setup;
  setup.options.full_N = 32;
  setup.options.horizon_N = 24;
  setup.options.window = 2.0;
  setup.seconds = seconds;
  return setup;
}

Flight fly(const sim::SimulatorOptions& sim_options, FlightSetup setup) {
  // No wall-clock deadlines in tests: the iteration caps bound the work, deterministically.
  setup.options.replan_deadline = 1e3;
  setup.options.full_deadline = 1e3;
  RecedingHorizonPlanner planner(setup.base, setup.options);
  HelicopterParameters vehicle = setup.base.vehicle;
  const std::int64_t t0 = 1000000;
  sim::Simulator simulator(vehicle, sim_options, setup.initial, t0);
  auto now = [&] { return 1e-6 * static_cast<double>(simulator.utime() - t0); };
  auto publish = [&](const ReplanResult& r, plan_t& plan) {
    messages::to_plan(planner.plan(), simulator.utime(), 1,
                      t0 + static_cast<std::int64_t>(std::llround(r.start_time * 1e6)), 0, plan);
    simulator.set_plan(plan);
  };
  if (std::getenv("DMOC_TRACE_IT"))
    planner.window_solver().set_iteration_callback([](const IterationInfo& i) {
      std::fprintf(stderr, "   %3d f %.6e pr %.2e du %.2e co %.2e mu %.1e dw %.1e st %.2e ls %d\n",
                   i.iteration, i.cost, i.primal, i.dual, i.complementarity, i.mu, i.delta_w,
                   i.step, i.line_search_trials);
    });
  plan_t plan;
  const ReplanResult first = planner.set_goal(setup.goal, 0.0, simulator.state(), now());
  EXPECT_EQ(first.source, PlanSource::new_plan);
  publish(first, plan);
  double last_start = first.start_time;
  Flight f;
  const int steps_per_replan = 50;  // 20 Hz at 1 kHz
  const int total = static_cast<int>(setup.seconds / sim_options.dt);
  for (int i = 1; i <= total; ++i) {
    EXPECT_TRUE(simulator.step());
    if (i % steps_per_replan != 0) continue;
    const double t = now();
    const Knot predicted = sample(planner.plan(), t - last_start);
    const double prediction_error = (predicted.p - simulator.state().p).norm();
    const long before = dmoc::diagnostics::allocation_count();
    const ReplanResult r = planner.replan(simulator.state(), t);
    last_start = r.start_time;
    if (f.replans >= 3) f.replan_allocations += dmoc::diagnostics::allocation_count() - before;
    ++f.replans;
    if (r.source == PlanSource::new_plan) {
      ++f.new_plans;
      f.max_iterations = std::max(f.max_iterations, r.summary.iterations);
      f.iterations.push_back(r.summary.iterations);
      if (setup.min_clearance)
        f.min_plan_clearance = std::min(f.min_plan_clearance, setup.min_clearance(planner.plan()));
    } else {
      ++f.fallbacks;
    }
    publish(r, plan);
    const Knot expected = sample(planner.full_plan(), t - planner.full_plan_start());
    if (std::getenv("DMOC_TRACE"))  // a per-replan trace for diagnosis
      std::fprintf(stderr, "t %6.2f %-22s %-18s it %3d error %6.3f prediction %.4f\n", t,
                   to_string(r.source), to_string(r.summary.status), r.summary.iterations,
                   (simulator.state().p - expected.p).norm(), prediction_error);
    f.max_tracking_error =
        std::max(f.max_tracking_error, (simulator.state().p - expected.p).norm());
  }
  f.final_error = (simulator.state().p - setup.goal).norm();
  return f;
}

TEST(RecedingHorizon, ArrivesInClosedLoopWithWarmReplansThatAllocateNothing) {
  sim::SimulatorOptions calm;
  const Flight f = fly(calm, scenario_a_setup(6.0));
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("max_tracking_error_m", std::to_string(f.max_tracking_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  EXPECT_GE(f.replans, 100);
  EXPECT_GE(f.new_plans, f.replans * 19 / 20);  // measured 120 of 120
  EXPECT_LE(f.max_iterations, 50);
  EXPECT_LT(f.final_error, 0.2);  // measured 0.15 m
  EXPECT_EQ(f.replan_allocations, 0);
}

TEST(RecedingHorizon, RejectsWindAndModelMismatch) {
  sim::SimulatorOptions gusty;
  gusty.wind.steady = Vector3(1.0, -0.5, 0.0);
  gusty.wind.gust_amplitude = 0.5;
  gusty.wind.drag = 0.3;
  gusty.mass_scale = 1.05;
  gusty.inertia_scale = 1.1;
  const Flight f = fly(gusty, scenario_a_setup(7.0));
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  EXPECT_EQ(f.replan_allocations, 0);
  EXPECT_GE(f.new_plans, f.replans * 19 / 20);  // measured 140 of 140
  EXPECT_LT(f.final_error, 0.3);                // measured 0.19 m
}

TEST(RecedingHorizon, FliesTheCanyonInWindWithTerrainClearance) {
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(
      std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml", scenario);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  FlightSetup setup;
  setup.base = scenario.problem;
  setup.initial.p = scenario.problem.boundary.p_initial;
  setup.goal = scenario.problem.boundary.p_final;
  setup.seconds = 26.0;
  const SignedDistanceField& field = *scenario.field;
  const double d_s = scenario.problem.terrain.safety_distance;
  const BodyGeometry& body = scenario.problem.vehicle.body;
  setup.min_clearance = [&](const Trajectory& x) {
    double lowest = 1e9;
    for (int k = 0; k <= x.N; ++k)
      for (int s = 0; s < body.sphere_count; ++s) {
        const Vector3 centre = x.knots[k].p + x.knots[k].R * body.spheres[s].center;
        lowest = std::min(lowest, field.distance(centre) - body.spheres[s].radius - d_s);
      }
    return lowest;
  };
  sim::SimulatorOptions windy;  // as config/sim/default.yaml
  windy.wind.steady = Vector3(0.5, 0.0, 0.0);
  windy.wind.gust_amplitude = 0.3;
  windy.wind.drag = 0.2;
  windy.mass_scale = 1.03;
  windy.inertia_scale = 1.05;
  const Flight f = fly(windy, setup);
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("max_tracking_error_m", std::to_string(f.max_tracking_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  std::vector<int> sorted = f.iterations;
  std::sort(sorted.begin(), sorted.end());
  if (!sorted.empty()) {
    RecordProperty("median_iterations", sorted[sorted.size() / 2]);
    RecordProperty("p90_iterations", sorted[sorted.size() * 9 / 10]);
    RecordProperty("max_iterations", sorted.back());
  }
  RecordProperty("min_plan_clearance_m", std::to_string(f.min_plan_clearance));
  // Measured 516 of 520 new plans, final error 0.21 m, at most 2.6 m from the full plan
  // (the sim's air drag at ~13 m/s is not in the model; the estimator absorbs it).
  EXPECT_GE(f.new_plans, f.replans * 19 / 20);
  EXPECT_LT(f.final_error, 0.35);
  EXPECT_LT(f.max_tracking_error, 3.0);
  EXPECT_GE(f.min_plan_clearance, -0.05);  // the field's clearance of every new plan's knots
  EXPECT_EQ(f.replan_allocations, 0);
}

TEST(RecedingHorizon, HoversWithoutAGoal) {
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), RecedingHorizonOptions{});
  ContinuousState state;
  state.p = Vector3(1, 2, 3);
  const ReplanResult r = planner.replan(state, 0.0);
  EXPECT_EQ(r.source, PlanSource::hover);
  EXPECT_STREQ(r.reason, "no goal");
  EXPECT_EQ(planner.plan().knots[0].p, state.p);
  EXPECT_NEAR(planner.plan().knots[3].u[0], 9.8, 1e-12);
}

}  // namespace

namespace {

TEST(RecedingHorizon, GoalArrivalTimeFixesTheFullPlansDuration) {
  using namespace dmoc;
  using namespace dmoc::planner;
  RecedingHorizonOptions options;
  options.full_N = 32;
  options.horizon_N = 24;
  options.window = 2.0;
  options.full_deadline = 1e3;
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
  ContinuousState state;
  const ReplanResult timed = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0, 4.0);
  ASSERT_EQ(timed.source, PlanSource::new_plan) << timed.reason;
  EXPECT_NEAR(planner.full_plan().duration(), 4.0, 4.0 * kDurationPlay + 1e-12);
  const ReplanResult free = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
  ASSERT_EQ(free.source, PlanSource::new_plan);
  EXPECT_GT(std::abs(planner.full_plan().duration() - 4.0), 0.05);  // the optimum differs
  // 32 knots cannot span 0.3 s with h >= 0.02 s: refused with a reason, hover meanwhile.
  const ReplanResult impossible = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0, 0.3);
  EXPECT_EQ(impossible.source, PlanSource::hover);
  EXPECT_NE(std::string(impossible.reason).find("arrival time"), std::string::npos);
}

}  // namespace
