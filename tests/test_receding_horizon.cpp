// Receding-horizon replanning in closed loop with the simulated vehicle (in process, in
// lockstep): it arrives, replans warm, and replans allocate nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "closed_loop_flight.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/planner/verify/separation_check.hpp"
#include "dmoc/sim/simulator.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;
using dmoc::planner::testing::Flight;
using dmoc::planner::testing::FlightSetup;
using dmoc::planner::testing::fly;
using dmoc::planner::testing::median;
using dmoc::planner::testing::scenario_a_setup;

class WindowModes : public ::testing::TestWithParam<WindowMode> {};

// The planner's own closed loop: the vehicle flies the plans' controls open loop, so only
// the planner's feedback (replanning from the measured state) brings it to the goal.
sim::SimulatorOptions open_loop(sim::SimulatorOptions options) {
  options.control = sim::VehicleControl::open_loop;
  return options;
}

TEST_P(WindowModes, ArrivesInClosedLoopWithWarmReplansThatAllocateNothing) {
  const sim::SimulatorOptions calm = open_loop(sim::SimulatorOptions{});
  const Flight f = fly(calm, scenario_a_setup(6.0, GetParam()));
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("max_tracking_error_m", std::to_string(f.max_tracking_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  RecordProperty("median_iterations", std::to_string(median(f.iterations)) + " against " +
                                          std::to_string(f.full_plan_iterations) + " cold");
  // Warm: every window takes a few iterations (measured at most 6, median 1 in real time and
  // 3 converged) where the cold full plan took 37.
  ASSERT_FALSE(f.iterations.empty());
  EXPECT_LE(*std::max_element(f.iterations.begin(), f.iterations.end()), 10);
  EXPECT_GE(f.full_plan_iterations, 20);
  EXPECT_EQ(f.new_plans, f.replans);  // measured 120 of 120 in both modes
  EXPECT_LT(f.final_error, 0.2);      // measured 0.14 (real time), 0.15 m (converged)
  EXPECT_LE(f.worst_dynamics_residual, 1e-6);
  EXPECT_EQ(f.replan_allocations, 0);
  if (GetParam() == WindowMode::real_time) {
    // One QP iteration on the prepared factor is the rule; every window after the first
    // was prepared before its state arrived.
    EXPECT_EQ(median(f.iterations), 1);
    EXPECT_EQ(f.prepared, f.new_plans - 1);
  }
}

TEST_P(WindowModes, RejectsWindAndModelMismatch) {
  sim::SimulatorOptions gusty = open_loop(sim::SimulatorOptions{});
  gusty.wind.steady = Vector3(1.0, -0.5, 0.0);
  gusty.wind.gust_amplitude = 0.5;
  gusty.wind.drag = 0.3;
  gusty.mass_scale = 1.05;
  gusty.inertia_scale = 1.1;
  const Flight f = fly(gusty, scenario_a_setup(7.0, GetParam()));
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  EXPECT_EQ(f.replan_allocations, 0);
  EXPECT_EQ(f.new_plans, f.replans);  // measured 140 of 140
  EXPECT_LT(f.final_error, 0.3);      // measured 0.19 m
  EXPECT_LE(f.worst_dynamics_residual, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(RecedingHorizon, WindowModes,
                         ::testing::Values(WindowMode::real_time, WindowMode::converged),
                         [](const auto& mode) { return std::string(to_string(mode.param)); });

class VehicleControls : public ::testing::TestWithParam<sim::VehicleControl> {};

TEST_P(VehicleControls, FliesTheCanyonInWindWithRealTimeIterationsEveryPlanCheckedExactly) {
  config::Scenario scenario;
  const config::LoadResult loaded =
      config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml",
                            scenario, config::LoadOptions{DMOC_TEST_MAP_CACHE});
  ASSERT_TRUE(loaded.ok) << loaded.error;
  FlightSetup setup;
  setup.base = scenario.problem;
  setup.options.window_mode = WindowMode::real_time;
  setup.initial.p = scenario.problem.boundary.p_initial;
  setup.goal = scenario.problem.boundary.p_final;
  setup.seconds = 26.0;
  setup.map = scenario.map.get();
  setup.safety_distance = scenario.problem.terrain.safety_distance;
  sim::SimulatorOptions windy = sim::default_weather();
  windy.control = GetParam();
  const Flight f = fly(windy, setup);
  RecordProperty("final_error_m", std::to_string(f.final_error));
  RecordProperty("max_tracking_error_m", std::to_string(f.max_tracking_error));
  RecordProperty("new_plans", std::to_string(f.new_plans) + " of " + std::to_string(f.replans));
  RecordProperty("median_iterations", median(f.iterations));
  RecordProperty("min_flown_clearance_m", std::to_string(f.min_flown_clearance));
  const double d_s = setup.safety_distance;
  // Every plan flown passed the exact check; the path flown clears the terrain.
  EXPECT_GE(f.min_flown_plan_check, d_s);
  EXPECT_GT(f.min_flown_clearance, 0.8 * d_s);  // measured 0.54-0.60 m (d_s = 0.5)
  // Windows from the refined full plan (N = 128): measured 519-520 of 520 (0 rejected).
  EXPECT_GE(f.new_plans, f.replans * 19 / 20);
  EXPECT_LE(f.rejected, f.replans / 50);
  EXPECT_LT(f.final_error, 0.35);              // measured 0.02-0.06 m
  EXPECT_LT(f.max_tracking_error, 3.0);        // from the full plan; measured 2.0-2.6 m
  EXPECT_LE(f.worst_dynamics_residual, 1e-6);  // re-integrated: measured ~1e-12
  EXPECT_EQ(median(f.iterations), 1);
  EXPECT_GE(f.prepared, f.new_plans * 9 / 10);
  EXPECT_EQ(f.replan_allocations, 0);
}

INSTANTIATE_TEST_SUITE_P(RecedingHorizon, VehicleControls,
                         ::testing::Values(sim::VehicleControl::open_loop,
                                           sim::VehicleControl::tracking),
                         [](const auto& control) {
                           return control.param == sim::VehicleControl::open_loop ? "open_loop"
                                                                                  : "tracking";
                         });

TEST(RecedingHorizon, FliesThroughTheWallsGapOnTheGuidesRouteAndNotWithoutIt) {
  // wall_gap.yaml gives no route: the full plan starts from the global guide's.
  config::Scenario scenario;
  const config::LoadResult loaded =
      config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/wall_gap.yaml",
                            scenario, config::LoadOptions{DMOC_TEST_MAP_CACHE});
  ASSERT_TRUE(loaded.ok) << loaded.error;
  FlightSetup setup;
  setup.base = scenario.problem;
  setup.initial.p = scenario.problem.boundary.p_initial;
  setup.goal = scenario.problem.boundary.p_final;
  setup.seconds = 16.0;
  setup.map = scenario.map.get();
  setup.safety_distance = scenario.problem.terrain.safety_distance;
  const Flight f = fly(sim::default_weather(), setup);
  EXPECT_GE(f.min_flown_plan_check, setup.safety_distance);
  EXPECT_GT(f.min_flown_clearance, 0.8 * setup.safety_distance);
  EXPECT_GE(f.new_plans, f.replans * 19 / 20);
  EXPECT_LT(f.final_error, 0.35);
  // Without the guide the same goal gets no plan (from the straight line into the wall).
  RecedingHorizonOptions options = setup.options;
  options.full_deadline = 1e3;
  ContinuousState start;
  start.p = setup.initial.p;
  RecedingHorizonPlanner guided(setup.base, options);
  const ReplanResult with_guide = guided.set_goal(setup.goal, 0.0, start, 0.0);
  EXPECT_EQ(with_guide.guide.status, GuideStatus::routed);
  EXPECT_EQ(with_guide.source, PlanSource::new_plan);
  options.use_guide = false;
  RecedingHorizonPlanner unguided(setup.base, options);
  const ReplanResult without = unguided.set_goal(setup.goal, 0.0, start, 0.0);
  EXPECT_EQ(without.guide.status, GuideStatus::not_run);
  EXPECT_NE(without.source, PlanSource::new_plan);
}

TEST(RecedingHorizon, PlansAreCayleyDmocWhateverTheScenariosTranscription) {
  // The real-time steps re-integrate the discrete equations: a base that asks for
  // collocation still gets DMOC plans (knot velocities are not the plan's), which fly.
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  ProblemDefinition base = dmoc::testing::scenario_a(16);
  base.transcription = Transcription::trapezoidal;
  RecedingHorizonPlanner planner(base, options);
  ContinuousState state;
  ASSERT_EQ(planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0).source, PlanSource::new_plan);
  EXPECT_FALSE(planner.plan().knot_velocities());
  EXPECT_EQ(planner.plan().N, options.full_N);
  const ReplanResult window = planner.replan(state, 0.05);
  EXPECT_EQ(window.source, PlanSource::new_plan);
  EXPECT_FALSE(planner.plan().knot_velocities());
  EXPECT_LT(window.dynamics_residual, 1e-6);
}

TEST(RecedingHorizon, AFullPlanAboveTheDefectToleranceIsRefinedAtTwiceN) {
  // Scenario A's full plan at N = 16 flies ~20 deg off its knots; with refinement (the
  // default) it is solved again at N = 32 and is what the windows are cut from (with its
  // multipliers).
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  options.full_N = 16;
  options.refine_full_plans = false;
  ContinuousState state;
  ReplanResult plain;
  {
    RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
    plain = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
    ASSERT_EQ(plain.source, PlanSource::new_plan);
    EXPECT_FALSE(plain.refined);
    EXPECT_EQ(plain.defect.status, Status::ok);
    EXPECT_FALSE(plain.defect.ok);
    EXPECT_EQ(planner.plan().N, 16);
  }
  options.refine_full_plans = true;
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
  const ReplanResult refined = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
  ASSERT_EQ(refined.source, PlanSource::new_plan);
  EXPECT_TRUE(refined.refined);
  EXPECT_EQ(planner.plan().N, 32);
  EXPECT_LT(refined.defect.max_attitude, plain.defect.max_attitude / 3);
  EXPECT_GT(refined.summary.iterations, plain.summary.iterations);  // the totals
  for (int i = 1; i <= 10; ++i) {
    const ReplanResult window = planner.replan(state, 0.05 * i);
    EXPECT_EQ(window.source, PlanSource::new_plan)
        << i << ": " << window.reason << " miss " << window.terminal_miss << " it "
        << window.summary.iterations << " " << to_string(window.summary.status);
    EXPECT_LT(window.dynamics_residual, 1e-6);
  }
}

TEST(RecedingHorizon, WindowsMayOutrunTheSpeedBoundAndAFasterVehicleStillGetsPlans) {
  // Nominal plans keep speed_max; windows get speed_margin more (to catch up with a plan at
  // its bound), and a vehicle measured faster than that gets a plan that slows it down.
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::converged).options;
  // Iteration caps only: a loaded machine (sanitizers, a soak beside it) cut the recovery
  // window at its 40 ms deadline, and the test is about the bounds, not the time.
  options.replan_deadline = options.first_window_deadline = std::numeric_limits<double>::infinity();
  ProblemDefinition base = dmoc::testing::scenario_a(16);
  base.speed_max = 4.0;
  RecedingHorizonPlanner planner(base, options);
  ContinuousState state;
  const ReplanResult full = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
  ASSERT_EQ(full.source, PlanSource::new_plan) << full.reason;
  const Trajectory& plan = planner.plan();
  double fastest = 0.0;
  for (int k = 0; k < plan.N; ++k)
    fastest = std::max(fastest, (plan.knots[k + 1].p - plan.knots[k].p).norm() / plan.h);
  EXPECT_LE(fastest, 4.0 + 1e-6);
  EXPECT_GT(fastest, 3.9);  // at its bound: the window rows below are what lets it catch up
  ASSERT_EQ(planner.replan(state, 0.05).source, PlanSource::new_plan);
  EXPECT_NEAR(planner.window_solver().nlp().problem().speed_max, 4.0 * (1.0 + options.speed_margin),
              1e-12);
  // Measured at 6 m/s along the route (faster than any bound): a plan, not a refusal.
  ContinuousState fast = state;
  fast.p = Vector3(2.0, 1.0, 0.4);
  fast.v = 6.0 * Vector3(10, 5, 2).normalized();
  const ReplanResult window = planner.replan(fast, 0.10);
  EXPECT_EQ(window.source, PlanSource::new_plan) << window.reason;
  EXPECT_GE(planner.window_solver().nlp().problem().speed_max, 6.0);
}

TEST(RecedingHorizon, AHugeVelocityIsForgottenNotLatchedInTheDisturbanceEstimate) {
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
  ContinuousState state;
  ASSERT_EQ(planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0).source, PlanSource::new_plan);
  ASSERT_EQ(planner.replan(state, 0.05).source, PlanSource::new_plan);
  const Vector3 before = planner.disturbance();
  ContinuousState hostile = state;
  hostile.v = Vector3(std::numeric_limits<double>::max(), 0.0, 0.0);  // finite, absurd
  planner.replan(hostile, 0.10);
  // The estimate did not move: the state was forgotten, not filtered in or kept.
  EXPECT_EQ(planner.disturbance(), before);
  // The next states are estimated against the last plausible one; everything stays finite.
  for (int i = 3; i < 8; ++i) {
    planner.replan(state, 0.05 * i);
    EXPECT_TRUE(planner.disturbance().allFinite());
    const HelicopterParameters& vehicle = dmoc::testing::scenario_a(16).vehicle;
    EXPECT_LE(planner.disturbance().norm(),
              options.disturbance_max * vehicle.m * vehicle.g + 1e-12);
    EXPECT_TRUE(planner.plan_external_force().allFinite());
    for (int k = 0; k <= planner.plan().N; ++k)
      EXPECT_TRUE(all_finite(planner.plan().knots[k]));
  }
}

// A tilt bound holds at every knot, knot 0 included, which the measurement fixes: a
// vehicle tilted past it (a gust, its own braking) would make every plan infeasible. The
// bound is widened to contain it for that solve.
TEST(RecedingHorizon, AVehicleTiltedPastTheTiltBoundStillGetsPlans) {
  ProblemDefinition base = dmoc::testing::scenario_a(16);
  base.tilt_max = 0.3;
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  RecedingHorizonPlanner planner(base, options);
  ContinuousState state;
  state.R = so3::exp(Vector3(0.7, 0.0, 0.0));  // 0.7 rad of roll: past 0.3 + the margin
  const ReplanResult full = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
  ASSERT_EQ(full.source, PlanSource::new_plan) << full.reason;
  const ReplanResult window = planner.replan(state, 0.05);
  EXPECT_EQ(window.source, PlanSource::new_plan) << window.reason;
  // The plan rights the vehicle: within the bound (and its window margin) by its end.
  const Trajectory& plan = planner.plan();
  EXPECT_GT(plan.knots[plan.N].R(2, 2), std::cos(0.3 + options.tilt_margin) - 1e-9);
}

// The floor's rows hold at knot 0 too: a vehicle below the floor (it dived around a
// neighbour and its tracking overshot) made every plan infeasible, and it hovered there
// for good. The floor is lowered at knot 0 to where the vehicle is, less a slack for its
// sink rate, and regained by a quarter of the plan, or later in a window too short to
// stop and climb in a quarter of it.
TEST(RecedingHorizon, AVehicleBelowTheFloorPlansItsWayBackAboveIt) {
  ProblemDefinition base = dmoc::testing::scenario_a(16);
  base.floor = {true, 0.0, 0.0, 0.0, 0.5};  // z >= 0.5
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  RecedingHorizonPlanner planner(base, options);
  ContinuousState state;
  state.p = Vector3(0.0, 0.0, 0.3);
  state.v = Vector3(1.0, 0.0, -1.0);  // sinking at 1 m/s
  // No lower than the slack below the start: 1 m/s stopped at 2 m/s^2 takes 0.3 m, capped
  // at 0.4 of the height above the ground (0.12 m).
  const double lowest = 0.3 - 0.12;
  const ReplanResult full = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
  ASSERT_EQ(full.source, PlanSource::new_plan) << full.reason;
  const Trajectory& plan = planner.plan();
  for (int k = 0; k <= plan.N; ++k) {
    EXPECT_GT(plan.knots[k].p.z(), lowest - 1e-6) << "knot " << k;
    if (k >= plan.N / 4) {
      EXPECT_GT(plan.knots[k].p.z(), 0.5 - 1e-6) << "knot " << k;
    }
  }
  // Windows from the same state (one that does not track): real-time steps, each holding
  // the rows linearized (to a centimetre), every one above the floor by its end.
  for (int cycle = 1; cycle <= 6; ++cycle) {
    SCOPED_TRACE("cycle " + std::to_string(cycle));
    const ReplanResult window = planner.replan(state, 0.05 * cycle);
    ASSERT_EQ(window.source, PlanSource::new_plan) << window.reason;
    EXPECT_NEAR(plan.knots[0].p.z(), 0.3, 0.02);  // extrapolated over the latency
    for (int k = 0; k <= plan.N; ++k)
      EXPECT_GT(plan.knots[k].p.z(), lowest - 0.01) << "knot " << k;
    EXPECT_GT(plan.knots[plan.N].p.z(), 0.5 - 1e-3);
  }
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

// A stop from 8 m/s brakes along the velocity at stop_deceleration and hovers where the
// vehicle comes to rest (v^2 / 2a ahead), tilted against the velocity meanwhile; stopped
// again there, at rest, it keeps that point.
TEST(RecedingHorizon, AStopFromSpeedBrakesAlongTheVelocityThenHoversWhereItComesToRest) {
  const ProblemDefinition P = dmoc::testing::scenario_a(16);
  const RecedingHorizonOptions options;
  RecedingHorizonPlanner planner(P, options);
  ContinuousState state;
  state.p = Vector3(1, 2, 3);
  state.v = Vector3(6.4, -4.8, 0.0);  // 8 m/s
  const ReplanResult stop = planner.stop(state, 0.0, "test");
  EXPECT_EQ(stop.source, PlanSource::hover);
  EXPECT_DOUBLE_EQ(stop.start_time, options.latency);
  const Trajectory& plan = planner.plan();
  const double a = options.stop_deceleration, speed = 8.0;
  const Vector3 d = state.v / speed;
  ASSERT_GT(plan.duration(), speed / a);  // at rest before the plan ends
  EXPECT_LT((plan.knots[plan.N].p - (state.p + speed * speed / (2 * a) * d)).norm(), 1e-12);
  EXPECT_LT((plan.knots[0].p - (state.p + options.latency * state.v)).norm(), 1e-3);
  // Tilted against the velocity at atan(a / g), at the thrust that decelerates; level at rest.
  const Vector3 z_braking = plan.knots[1].R.col(2);
  EXPECT_NEAR(std::acos(z_braking.z()), std::atan(a / P.vehicle.g), 1e-9);
  EXPECT_NEAR(z_braking.head<2>().normalized().dot(-d.head<2>()), 1.0, 1e-9);
  EXPECT_NEAR(plan.knots[1].u[0], P.vehicle.m * std::hypot(P.vehicle.g, a), 1e-9);
  EXPECT_NEAR(plan.knots[plan.N].R(2, 2), 1.0, 1e-12);
  EXPECT_NEAR(plan.knots[plan.N].u[0], P.vehicle.m * P.vehicle.g, 1e-12);
  // Its velocity falls at a along d (the discrete velocities of (15)-(17), to O(h)).
  double last_speed = 1e9;
  for (double t = 0.0; t < speed / a - 0.2; t += 0.1) {
    const ContinuousState at = state_at(P.vehicle, plan, t);
    EXPECT_NEAR(at.v.dot(d), speed - a * (t + options.latency), 0.05 * speed) << t;
    EXPECT_LT(at.v.norm(), last_speed);
    last_speed = at.v.norm();
  }
  // At rest near that point later: the same point, level, at hover thrust.
  ContinuousState rest;
  rest.p = plan.knots[plan.N].p + Vector3(0.3, 0.0, -0.2);
  const Vector3 kept = plan.knots[plan.N].p;
  planner.stop(rest, 5.0, "test");
  for (int k = 0; k <= planner.plan().N; ++k)
    ASSERT_EQ(planner.plan().knots[k].p, kept) << k;
  // From 0.5 m/s the stop takes 1 s, at 0.5 m/s^2 and its small tilt (no pulse of 4 m/s^2).
  RecedingHorizonPlanner slow(P, options);
  ContinuousState drifting;
  drifting.v = Vector3(0.0, 0.0, 0.5);
  slow.stop(drifting, 0.0, "test");
  EXPECT_NEAR(std::acos(slow.plan().knots[1].R(2, 2)), 0.0, 1e-12);  // vertical: no tilt
  EXPECT_NEAR(slow.plan().knots[1].u[0], P.vehicle.m * (P.vehicle.g - 0.5), 1e-9);
  EXPECT_LT((slow.plan().knots[slow.plan().N].p - Vector3(0.0, 0.0, 0.25)).norm(), 1e-12);
  // A sink is stopped apart and sooner, at a: from 3 m/s across and 2 m/s down, 1.5 m on
  // and 0.5 m down (braked along the velocity over 1 s it sank 1 m), never lower on the way.
  RecedingHorizonPlanner sinking(P, options);
  ContinuousState falling;
  falling.p = Vector3(0, 0, 5);
  falling.v = Vector3(3.0, 0.0, -2.0);
  sinking.stop(falling, 0.0, "test");
  const Trajectory& braking = sinking.plan();
  EXPECT_LT((braking.knots[braking.N].p - Vector3(1.5, 0.0, 4.5)).norm(), 1e-12);
  for (int k = 0; k <= braking.N; ++k)
    EXPECT_GE(braking.knots[k].p.z(), 4.5 - 1e-12) << k;
  const Vector3 thrust(-3.0, 0.0, P.vehicle.g + a);  // per unit mass, both parts braking
  ASSERT_LT(options.latency + braking.h, 0.5);
  EXPECT_NEAR(braking.knots[1].u[0], P.vehicle.m * thrust.norm(), 1e-9);
  EXPECT_NEAR(braking.knots[1].R.col(2).dot(thrust.normalized()), 1.0, 1e-12);
}

// Scenario A's planner made small (full N 32, windows of 24 knots over 2 s, converged).
RecedingHorizonOptions small_converged_options() {
  RecedingHorizonOptions options;
  options.full_N = 32;
  options.horizon_N = 24;
  options.window = 2.0;
  options.window_mode = WindowMode::converged;
  return options;
}

TEST(RecedingHorizon, ARefusedGoalLeavesNoGoalForTheWindowsToAimAt) {
  RecedingHorizonOptions options = small_converged_options();
  options.full_deadline = 1e3;
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
  ContinuousState state;
  ASSERT_EQ(planner.set_goal(Vector3(10, 5, 2), 0.3, state, 0.0).source, PlanSource::new_plan);
  ASSERT_TRUE(planner.has_goal());
  // Each refusal (an invalid problem, an arrival the h range cannot meet) keeps the flown
  // plan and the accepted goal, and leaves no goal: windows hover instead of aiming at it.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [goal, arrival, reason] :
       {std::tuple{Vector3(nan, 5, 2), 0.0, "not finite"},
        std::tuple{Vector3(3, 1, 2), 0.3, "arrival time outside"}}) {
    ASSERT_EQ(planner.set_goal(Vector3(10, 5, 2), 0.3, state, 0.0).source, PlanSource::new_plan);
    const ReplanResult refused = planner.set_goal(goal, -1.0, state, 0.0, arrival);
    EXPECT_NE(std::string(refused.reason).find(reason), std::string::npos) << refused.reason;
    EXPECT_EQ(refused.source, PlanSource::previous_shifted) << refused.reason;
    EXPECT_FALSE(planner.has_goal()) << refused.reason;
    EXPECT_EQ(planner.goal(), Vector3(10, 5, 2));
    EXPECT_EQ(planner.goal_yaw(), 0.3);
    const ReplanResult window = planner.replan(state, 0.05);
    EXPECT_STREQ(window.reason, "no goal");
    EXPECT_TRUE(planner.plan().knots[planner.plan().N].p.allFinite());
  }
}

// A vehicle that tracks its plan with its own controller is replanned from the plan's
// state while it is close to it (its controller owns the error); one that is far off, or
// that flies open loop, from its measured state.
TEST(RecedingHorizon, ATrackingVehicleCloseToItsPlanIsReplannedFromThePlan) {
  const ProblemDefinition base = dmoc::testing::scenario_a(16);
  const RecedingHorizonOptions options = small_converged_options();
  struct Case {
    bool tracking;
    double offset;  // m, off the plan in y
    bool from_plan;
  };
  for (const Case c : {Case{true, 0.3, true}, Case{false, 0.3, false}, Case{true, 1.5, false}}) {
    SCOPED_TRACE(::testing::Message() << "tracking " << c.tracking << ", " << c.offset << " m off");
    RecedingHorizonPlanner planner(base, options);
    ContinuousState state;
    state.p = base.boundary.p_initial;
    const ReplanResult full = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0, 0.0);
    ASSERT_EQ(full.source, PlanSource::new_plan);
    const double t = 0.5;
    HelicopterParameters model = base.vehicle;
    model.external_force = planner.plan_external_force();
    const ContinuousState planned = state_at(model, planner.plan(), t - full.start_time);
    ASSERT_GT(planned.v.norm(), 0.5);  // under way
    ContinuousState measured = planned;
    measured.p.y() += c.offset;
    const Knot applied = sample(planner.plan(), t - full.start_time);
    planner.set_applied_controls(applied.u, applied.alpha, c.tracking);
    ASSERT_EQ(planner.replan(measured, t).source, PlanSource::new_plan);
    const ContinuousState& expected = c.from_plan ? planned : measured;
    const Vector3 start = expected.p + options.latency * expected.v;  // advanced by the latency
    EXPECT_LT((planner.plan().knots[0].p - start).norm(), 1e-9);
  }
}

// A full plan made ahead (the expected solve time): it starts that much later, from the
// plan the tracking vehicle flies meanwhile, exactly; replans before then would undo it.
TEST(RecedingHorizon, AFullPlanMadeAheadStartsOnThePlanFlownUntilThen) {
  const ProblemDefinition base = dmoc::testing::scenario_a(16);
  const RecedingHorizonOptions options = small_converged_options();
  for (const bool tracking : {true, false}) {
    SCOPED_TRACE(::testing::Message() << "tracking " << tracking);
    RecedingHorizonPlanner planner(base, options);
    ContinuousState state;
    state.p = base.boundary.p_initial;
    const ReplanResult first = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0, 0.0);
    ASSERT_EQ(first.source, PlanSource::new_plan);
    HelicopterParameters model = base.vehicle;
    model.external_force = planner.plan_external_force();
    const Trajectory flown = planner.plan();
    const double t = 0.5, lead = 0.3;
    const ContinuousState measured = state_at(model, flown, t - first.start_time);
    const Knot applied = sample(flown, t - first.start_time);
    planner.set_applied_controls(applied.u, applied.alpha, tracking);
    planner.set_full_lead(lead);
    const ReplanResult second = planner.set_goal(Vector3(8, 7, 3), 0.0, measured, t, 0.0);
    ASSERT_EQ(second.source, PlanSource::new_plan);
    if (tracking) {
      EXPECT_DOUBLE_EQ(second.start_time, t + lead);
      const ContinuousState then = state_at(model, flown, t + lead - first.start_time);
      EXPECT_LT((planner.plan().knots[0].p - then.p).norm(), 1e-9);
      EXPECT_LT(so3::angle_between(planner.plan().knots[0].R, then.R), 1e-9);
      EXPECT_TRUE(planner.plan_pending(t + 0.05));  // the next cycles publish it again
      EXPECT_FALSE(planner.plan_pending(t + lead));
    } else {  // an open-loop vehicle: from its state now, advanced by the latency
      EXPECT_DOUBLE_EQ(second.start_time, t + options.latency);
      EXPECT_LT((planner.plan().knots[0].p - (measured.p + options.latency * measured.v)).norm(),
                1e-9);
      EXPECT_FALSE(planner.plan_pending(t + 0.05));
    }
  }
}

// The goal integral (windows' end moved by the integrated error once the full plan has
// ended) waits until the vehicle is slow (anti-windup: a vehicle swinging past the goal
// would build it up against the swing's return).
TEST(RecedingHorizon, TheGoalIntegralWaitsUntilTheVehicleIsSlow) {
  const ProblemDefinition base = dmoc::testing::scenario_a(16);
  const RecedingHorizonOptions options = small_converged_options();
  RecedingHorizonPlanner planner(base, options);
  ContinuousState state;
  state.p = base.boundary.p_initial;
  const Vector3 goal(10, 5, 2);
  const ReplanResult full = planner.set_goal(goal, 0.0, state, 0.0, 0.0);
  ASSERT_EQ(full.source, PlanSource::new_plan);
  double t = full.start_time + planner.full_plan().duration() + 0.1;  // the full plan ended
  auto hold_for = [&](double seconds, const Vector3& v) {
    for (int i = 0; i < std::lround(seconds * 20); ++i, t += 0.05) {
      state.p = goal + Vector3(0.5, 0.0, 0.0);  // 0.5 m past the goal in x
      state.v = v;
      planner.replan(state, t);
    }
  };
  hold_for(1.0, Vector3(0.6, 0.0, 0.0));  // swinging past it
  EXPECT_EQ(planner.goal_correction(), Vector3::Zero());
  hold_for(1.0, Vector3::Zero());  // at rest there
  // 0.3 /s x 0.5 m x 1 s (20 cycles of 0.05 s), towards the goal
  EXPECT_NEAR(planner.goal_correction().x(), -options.goal_integral_gain * 0.5 * 1.0, 1e-9);
  EXPECT_NEAR(planner.goal_correction().tail<2>().norm(), 0.0, 1e-12);
  hold_for(10.0, Vector3::Zero());
  EXPECT_NEAR(planner.goal_correction().norm(), options.goal_integral_limit, 1e-12);
}

// Recovery after failed real-time steps: the window solved to convergence warm from the
// plan flown (the steps' SQP iterate is not trusted), not a real-time step; warm from that
// plan it needs fewer iterations than from the full plan (another resolution).
TEST(RecedingHorizon, ARecoveryIsSolvedToConvergenceWarmFromThePlanFlown) {
  const ProblemDefinition base = dmoc::testing::scenario_a(16);
  RecedingHorizonOptions options = small_converged_options();
  options.window_mode = WindowMode::real_time;
  options.replan_deadline = options.first_window_deadline = options.full_deadline = 1e3;
  auto recovered = [&](Recovery recovery) {
    RecedingHorizonPlanner planner(base, options);
    ContinuousState state;
    state.p = base.boundary.p_initial;
    EXPECT_EQ(planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0, 0.0).source,
              PlanSource::new_plan);
    HelicopterParameters model = base.vehicle;
    double t = 0.0, start = 0.0;
    ReplanResult result;
    for (int cycle = 0; cycle <= 6; ++cycle, t += 0.05) {
      model.external_force = planner.plan_external_force();
      state = state_at(model, planner.plan(), t - start);  // flown exactly
      const Knot applied = sample(planner.plan(), t - start);
      planner.set_applied_controls(applied.u, applied.alpha, true);
      result = planner.replan(state, t, cycle == 6 ? recovery : Recovery::none);
      EXPECT_EQ(result.source, PlanSource::new_plan) << cycle;
      if (cycle > 0 && cycle < 6) {
        EXPECT_EQ(result.summary.status, SolveStatus::real_time_step) << cycle;
      }
      start = result.start_time;
      planner.prepare(t + 0.05);
    }
    return result.summary;
  };
  const SolveSummary warm = recovered(Recovery::converged);
  const SolveSummary from_full = recovered(Recovery::from_full_plan);
  RecordProperty("iterations_warm", warm.iterations);
  RecordProperty("iterations_from_full_plan", from_full.iterations);
  EXPECT_TRUE(warm.status == SolveStatus::converged || warm.status == SolveStatus::acceptable);
  EXPECT_TRUE(from_full.status == SolveStatus::converged ||
              from_full.status == SolveStatus::acceptable);
  EXPECT_LT(warm.iterations, from_full.iterations);  // measured 4 against 7
}

// A hover fallback for a vehicle caught tilted (braking hard, say) is level at its
// heading: the tilt, held at hover thrust, would accelerate it sideways and down.
TEST(RecedingHorizon, AHoverFallbackIsLevelAtTheVehiclesHeading) {
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), RecedingHorizonOptions{});
  ContinuousState state;
  state.p = Vector3(1, 2, 3);
  state.R = so3::exp(Vector3(0.0, 0.0, 0.7)) * so3::exp(Vector3(0.5, -0.3, 0.0));
  ASSERT_EQ(planner.replan(state, 0.0).source, PlanSource::hover);
  const double heading = so3::heading(state.R);  // of the body x axis
  ASSERT_GT(std::abs(heading), 0.5);
  for (int k = 0; k <= planner.plan().N; ++k) {
    const Matrix3& R = planner.plan().knots[k].R;
    EXPECT_NEAR(R(2, 2), 1.0, 1e-12) << k;  // body z up
    EXPECT_NEAR(so3::heading(R), heading, 1e-12) << k;
  }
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
  // 32 knots cannot span 0.3 s with h >= 0.02 s: refused with a reason; the plan being
  // flown goes on, and once it has run out, a hover.
  const ReplanResult impossible = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0, 0.3);
  EXPECT_EQ(impossible.source, PlanSource::previous_shifted);
  EXPECT_NE(std::string(impossible.reason).find("arrival time"), std::string::npos);
  const double later = planner.plan().duration() + 1.0;
  const ReplanResult after = planner.set_goal(Vector3(10, 5, 2), 0.0, state, later, 0.3);
  EXPECT_EQ(after.source, PlanSource::hover);
}

}  // namespace

namespace {

TEST(RecedingHorizon, AVehicleThatDriftedAboveTheCeilingStillGetsPlans) {
  planner::ProblemDefinition base = dmoc::testing::scenario_a(16);
  base.ceiling = 5.0;
  base.corridor = {true, -1.0, 11.0, -1.0, 6.0};
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  RecedingHorizonPlanner planner(base, options);
  ContinuousState state;
  state.p = Vector3(0.0, -2.0, 6.0);  // 1 m above the ceiling, 1 m outside the corridor
  const ReplanResult first = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
  EXPECT_EQ(first.source, PlanSource::new_plan) << first.reason;
  const ReplanResult window = planner.replan(state, 0.05);
  EXPECT_EQ(window.source, PlanSource::new_plan) << window.reason;
  // The plan starts where the vehicle is and comes back under the ceiling.
  EXPECT_NEAR((planner.plan().knots[0].p - state.p).norm(), 0.0, 0.1);
  EXPECT_LT(planner.full_plan().knots[planner.full_plan().N].p.z(), 5.0);
}

}  // namespace

// Vehicle 2's goal where vehicle 1 hovers (its plan ends at rest there): refused at once,
// without a solve. Where vehicle 3 hovers (no right of way over 2) it is planned; where
// vehicle 1's plan ends in flight (it may go on anywhere) it is not refused as taken but
// solved for (and no plan is found: at any arrival time the goal is within what vehicle 1
// may reach by then).
TEST(RecedingHorizon, AGoalWhereANeighbourWithTheRightOfWayStaysIsRefusedAtOnce) {
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  options.stage_taken_goals = false;
  options.vehicle_id = 2;
  options.max_neighbours = 3;
  options.full_deadline_with_neighbours = std::numeric_limits<double>::infinity();  // no clock
  const Vector3 goal(10, 5, 2);
  auto neighbour = [&](int id, const Vector3& velocity) {
    NeighbourPlan plan;
    plan.vehicle_id = id;
    plan.n = 2;
    plan.dt = 1.0;
    plan.p = {goal - velocity, goal};
    plan.v = {velocity, velocity};
    plan.R = {Matrix3::Identity(), Matrix3::Identity()};
    plan.hull = {Vector3(0.3, 0.3, 0.1), Vector3(-0.3, -0.3, -0.1)};
    plan.hull_count = 2;
    return plan;
  };
  struct Case {
    int id;
    Vector3 velocity;
    bool taken;
  };
  for (const Case& c : {Case{1, Vector3::Zero(), true}, Case{3, Vector3::Zero(), false},
                        Case{1, Vector3(0.0, 0.0, 3.0), false}}) {
    SCOPED_TRACE(c.id);
    RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
    ASSERT_TRUE(planner.update_neighbour(neighbour(c.id, c.velocity)));
    const ReplanResult result = planner.set_goal(goal, 0.0, ContinuousState{}, 0.0);
    const bool taken =
        std::string(result.reason) == "the goal is where a neighbour with the right of way stays";
    EXPECT_EQ(taken, c.taken) << result.reason;
    if (!c.taken) {
      EXPECT_GT(result.summary.iterations, 0);  // solved for, not refused
    }
    if (c.taken) {
      EXPECT_NE(result.source, PlanSource::new_plan);
      EXPECT_EQ(result.summary.iterations, 0);
    }
    if (c.id == 3) {
      EXPECT_EQ(result.source, PlanSource::new_plan) << result.reason;
    }
  }
}

// Staged (the default): a goal where vehicle 1 holds is flown to short of it, on the way
// in from the start, just outside what vehicle 1 may reach; the plan is checked clear of
// it, and goal() is the waiting point. Where vehicle 1 is only at rest, it is refused.
TEST(RecedingHorizon, AGoalWhereANeighbourHoldsIsFlownToShortOfIt) {
  RecedingHorizonOptions options = scenario_a_setup(1.0, WindowMode::real_time).options;
  options.vehicle_id = 2;
  options.max_neighbours = 3;
  options.full_deadline_with_neighbours = std::numeric_limits<double>::infinity();
  const Vector3 goal(10, 5, 2);
  NeighbourPlan holder;
  holder.vehicle_id = 1;
  holder.state = NeighbourState::holding;
  holder.n = 2;
  holder.dt = 1.0;
  holder.p = {goal, goal};
  holder.v = {Vector3::Zero(), Vector3::Zero()};
  holder.R = {Matrix3::Identity(), Matrix3::Identity()};
  holder.hull = {Vector3(0.3, 0.3, 0.1), Vector3(-0.3, -0.3, -0.1)};
  holder.hull_count = 2;
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
  ASSERT_TRUE(planner.update_neighbour(holder));
  const ReplanResult result = planner.set_goal(goal, 0.0, ContinuousState{}, 0.0);
  ASSERT_EQ(result.source, PlanSource::new_plan) << result.reason;
  EXPECT_TRUE(planner.staged());
  const Vector3 stage = planner.goal();
  const Trajectory& plan = planner.full_plan();
  EXPECT_LT((plan.knots[plan.N].p - stage).norm(), 1e-3);
  // Outside the holder's reach (hulls, d_v, the full plans' margin), by at most 4 m more.
  const Separation& rows = planner.full_plan_separation();
  EXPECT_FALSE(planner.goal_taken(stage, rows));
  const double apart = (stage - goal).head<2>().norm();
  EXPECT_GT(apart, rows.required(0, rows.start_time));
  EXPECT_LT(apart, rows.required(0, rows.start_time) + 4.5);
  EXPECT_NEAR(stage.z(), goal.z(), 1e-12);
  // On the way in: towards the start, from the goal.
  EXPECT_GT((stage - goal).head<2>().normalized().dot(-goal.head<2>().normalized()), 0.9);
  Separation later = rows;
  later.now = 0.0;
  EXPECT_TRUE(check_separation(plan, dmoc::testing::scenario_a(16).vehicle.body,
                               planner.neighbours(), later, options.separation_distance)
                  .ok);
  // Merely at rest there, at its plan's end (not holding): refused at once, as before.
  holder.state = NeighbourState::flying;
  RecedingHorizonPlanner at_rest(dmoc::testing::scenario_a(16), options);
  ASSERT_TRUE(at_rest.update_neighbour(holder));
  const ReplanResult refused = at_rest.set_goal(goal, 0.0, ContinuousState{}, 0.0);
  EXPECT_NE(refused.source, PlanSource::new_plan);
  EXPECT_FALSE(at_rest.staged());
  EXPECT_EQ(refused.summary.iterations, 0);
}
