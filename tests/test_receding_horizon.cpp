// Receding-horizon replanning in closed loop with the simulated vehicle (in process, in
// lockstep): it arrives, replans warm, and replans allocate nothing.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "dmoc/planner/receding_horizon.hpp"
#include "messages.hpp"
#include "planner_scenarios.hpp"
#include "simulator.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

struct Flight {
  int replans = 0, new_plans = 0, fallbacks = 0, max_iterations = 0;
  long replan_allocations = 0;
  double final_error = 0.0, max_tracking_error = 0.0;
};

Flight fly(const sim::SimulatorOptions& sim_options, double seconds) {
  ProblemDefinition base = dmoc::testing::scenario_a(16);
  RecedingHorizonOptions options;
  options.full_N = 32;
  options.horizon_N = 24;
  options.window = 2.0;
  // No wall-clock deadlines in tests: the iteration caps bound the work, deterministically.
  options.replan_deadline = 1e3;
  options.full_deadline = 1e3;
  RecedingHorizonPlanner planner(base, options);
  HelicopterParameters vehicle;
  ContinuousState initial;
  const std::int64_t t0 = 1000000;
  sim::Simulator simulator(vehicle, sim_options, initial, t0);
  auto now = [&] { return 1e-6 * static_cast<double>(simulator.utime() - t0); };
  auto publish = [&](const ReplanResult& r, plan_t& plan) {
    messages::to_plan(planner.plan(), simulator.utime(), 1,
                      t0 + static_cast<std::int64_t>(std::llround(r.start_time * 1e6)), 0, plan);
    simulator.set_plan(plan);
  };
  plan_t plan;
  const ReplanResult first = planner.set_goal(Vector3(10, 5, 2), 0.0, simulator.state(), now());
  EXPECT_EQ(first.source, PlanSource::new_plan);
  publish(first, plan);
  Flight f;
  const int steps_per_replan = 50;  // 20 Hz at 1 kHz
  const int total = static_cast<int>(seconds / sim_options.dt);
  for (int i = 1; i <= total; ++i) {
    EXPECT_TRUE(simulator.step());
    if (i % steps_per_replan != 0) continue;
    const double t = now();
    const long before = dmoc::testing::allocation_count();
    const ReplanResult r = planner.replan(simulator.state(), t);
    if (f.replans >= 3) f.replan_allocations += dmoc::testing::allocation_count() - before;
    ++f.replans;
    if (r.source == PlanSource::new_plan) {
      ++f.new_plans;
      f.max_iterations = std::max(f.max_iterations, r.summary.iterations);
    } else {
      ++f.fallbacks;
    }
    publish(r, plan);
    const Knot expected = sample(planner.full_plan(), t - planner.full_plan_start());
    f.max_tracking_error =
        std::max(f.max_tracking_error, (simulator.state().p - expected.p).norm());
  }
  f.final_error = (simulator.state().p - Vector3(10, 5, 2)).norm();
  return f;
}

TEST(RecedingHorizon, ArrivesInClosedLoopWithWarmReplansThatAllocateNothing) {
  sim::SimulatorOptions calm;
  const Flight f = fly(calm, 6.0);
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("max_tracking_error_m", std::to_string(f.max_tracking_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  EXPECT_GE(f.replans, 100);
  EXPECT_GE(f.new_plans,
            f.replans * 3 / 4);  // measured 98 of 120; the rest fly the previous plan, shifted
  EXPECT_LE(f.max_iterations, 50);
  EXPECT_LT(f.final_error, 0.2);
  EXPECT_EQ(f.replan_allocations, 0);
}

TEST(RecedingHorizon, RejectsWindAndModelMismatch) {
  sim::SimulatorOptions gusty;
  gusty.wind.steady = Vector3(1.0, -0.5, 0.0);
  gusty.wind.gust_amplitude = 0.5;
  gusty.wind.drag = 0.3;
  gusty.mass_scale = 1.05;
  gusty.inertia_scale = 1.1;
  const Flight f = fly(gusty, 7.0);
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  EXPECT_EQ(f.replan_allocations, 0);
  EXPECT_LT(f.final_error, 0.5);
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
