// The simulated vehicle's onboard controller: the inverse torque map, the plan reference
// between knots, tracking a plan under wind and model error, and the position-hold
// failsafe when plans stop or end.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/sim/simulator.hpp"
#include "dmoc/sim/tracking_controller.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;

constexpr std::int64_t kStart = 1000000;
// The message's modes as values (lcm-gen declares them without a definition).
constexpr std::int8_t kTracking = vehicle_state_t::MODE_TRACKING;
constexpr std::int8_t kHolding = vehicle_state_t::MODE_HOLDING;
constexpr std::int8_t kOpenLoop = vehicle_state_t::MODE_OPEN_LOOP;

plan_t plan_of_scenario_a(int N) {
  planner::InteriorPointSolver solver(dmoc::testing::scenario_a(N));
  planner::Trajectory x(N);
  solver.nlp().initial_guess(x);
  EXPECT_EQ(solver.solve(x).status, planner::SolveStatus::converged);
  plan_t plan;
  EXPECT_TRUE(messages::to_plan(x, 1, 1, kStart, plan_t::STATUS_OK, plan));
  return plan;
}

Vector3 knot_position(const plan_knot_t& k) {
  return Vector3(k.p[0], k.p[1], k.p[2]);
}

TEST(TrackingController, ControlsForTorqueInvertTheTorqueMap) {
  const HelicopterParameters vehicle;
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector2 u(5.0 + 10.0 * (unit(random) + 1.0), 1.9 * unit(random));
    const Vector2 alpha(0.49 * unit(random), 0.49 * unit(random));
    const Vector3 tau = F_Omega(vehicle, alpha) * u;
    Vector2 alpha_found;
    double u_psi = 0.0;
    ASSERT_TRUE(sim::controls_for_torque(vehicle, u.x(), tau, alpha_found, u_psi));
    EXPECT_NEAR((alpha_found - alpha).norm(), 0.0, 1e-12);
    EXPECT_NEAR(u_psi, u.y(), 1e-12);
  }
  // Beyond what the rotor can give: each value at its bound, none past it.
  Vector2 alpha;
  double u_psi = 0.0;
  ASSERT_TRUE(sim::controls_for_torque(vehicle, 9.8, Vector3(100.0, -100.0, 100.0), alpha, u_psi));
  EXPECT_DOUBLE_EQ(alpha.y(), vehicle.bounds.alpha_r_max);
  EXPECT_DOUBLE_EQ(alpha.x(), -vehicle.bounds.alpha_p_max);
  EXPECT_DOUBLE_EQ(u_psi, vehicle.bounds.u_psi_max);
  // No collective: no roll or pitch torque to be had.
  EXPECT_FALSE(sim::controls_for_torque(vehicle, 0.0, Vector3(0.1, 0.1, 0.0), alpha, u_psi));
  EXPECT_EQ(alpha, Vector2::Zero());
}

TEST(TrackingController, PlanReferenceMeetsTheKnotsAndIsConsistent) {
  const HelicopterParameters vehicle = dmoc::testing::scenario_a(32).vehicle;
  const plan_t plan = plan_of_scenario_a(32);
  for (int k = 0; k + 1 < plan.n; ++k) {
    const plan_knot_t& knot = plan.knots[k];
    const sim::TrackingReference r = sim::plan_reference(vehicle, plan, knot.t);
    EXPECT_NEAR((r.p - knot_position(knot)).norm(), 0.0, 1e-12) << k;
    EXPECT_LT(so3::angle_between(r.R, messages::rotation(knot.q)), 1e-12) << k;
    EXPECT_NEAR(r.u.x(), knot.u_c, 1e-12);
    // v is the derivative of p (central differences inside the segment).
    const double h = plan.knots[k + 1].t - knot.t, t = knot.t + 0.37 * h, d = 1e-6;
    const Vector3 derivative = (sim::plan_reference(vehicle, plan, t + d).p -
                                sim::plan_reference(vehicle, plan, t - d).p) /
                               (2 * d);
    EXPECT_NEAR((derivative - sim::plan_reference(vehicle, plan, t).v).norm(), 0.0, 1e-6) << k;
  }
  // The knot velocities come from the plan's forces: continuous across a knot to O(h^2).
  const int k = plan.n / 2;
  const double t = plan.knots[k].t, h = plan.knots[k + 1].t - t;
  const Vector3 before = sim::plan_reference(vehicle, plan, t - 1e-9).v;
  const Vector3 after = sim::plan_reference(vehicle, plan, t + 1e-9).v;
  EXPECT_LT((before - after).norm(), 0.5 * h * h * 10.0);
  // Past the end: the last knot, at rest.
  const sim::TrackingReference end =
      sim::plan_reference(vehicle, plan, plan.knots[plan.n - 1].t + 5);
  EXPECT_EQ(end.p, knot_position(plan.knots[plan.n - 1]));
  EXPECT_EQ(end.v, Vector3::Zero());
}

struct Flown {
  double max_error = 0.0;  ///< m, |p - reference p| over the plan
  double end_error = 0.0;  ///< m, at the plan's end
};

Flown fly(const plan_t& plan, const HelicopterParameters& vehicle, sim::SimulatorOptions options,
          sim::VehicleControl control, ContinuousState initial) {
  options.control = control;
  options.plan_timeout = 0.0;  // one plan, flown to its end
  sim::Simulator simulator(vehicle, options, initial, kStart);
  simulator.set_plan(plan);
  const double duration = plan.knots[plan.n - 1].t;
  Flown flown;
  const int steps = static_cast<int>(std::lround(duration / options.dt));
  for (int i = 0; i < steps; ++i) {
    EXPECT_TRUE(simulator.step());
    const double t = 1e-6 * static_cast<double>(simulator.utime() - kStart);
    const double error = (simulator.state().p - sim::plan_reference(vehicle, plan, t).p).norm();
    flown.max_error = std::max(flown.max_error, error);
    flown.end_error = error;
  }
  EXPECT_EQ(simulator.mode(), control == sim::VehicleControl::tracking ? kTracking : kOpenLoop);
  return flown;
}

TEST(TrackingController, TracksAPlanThroughWindAndModelErrorWhereOpenLoopDrifts) {
  const HelicopterParameters vehicle = dmoc::testing::scenario_a(32).vehicle;
  const plan_t plan = plan_of_scenario_a(32);
  ContinuousState initial;
  initial.p = knot_position(plan.knots[0]);
  initial.R = messages::rotation(plan.knots[0].q);
  sim::SimulatorOptions weather = sim::default_weather();
  weather.wind.steady = Vector3(1.5, -1.0, 0.0);  // 0.36 N of drag the plan knows nothing of
  const Flown tracked = fly(plan, vehicle, weather, sim::VehicleControl::tracking, initial);
  const Flown open = fly(plan, vehicle, weather, sim::VehicleControl::open_loop, initial);
  RecordProperty("tracking_max_error_m", std::to_string(tracked.max_error));
  RecordProperty("open_loop_max_error_m", std::to_string(open.max_error));
  // Open loop, the plan's controls (at their bounds much of the time) diverge by metres
  // (2.4 m); tracked, the flight stays within 0.2 m (0.15 measured), limited by those
  // bounds.
  EXPECT_GT(open.end_error, 1.0);
  EXPECT_LT(tracked.max_error, 0.2);
  EXPECT_LT(tracked.max_error, 0.1 * open.max_error);
  // Started 0.52 m off the plan, it converges onto it.
  initial.p += Vector3(0.3, -0.3, 0.3);
  const Flown offset = fly(plan, vehicle, weather, sim::VehicleControl::tracking, initial);
  EXPECT_LT(offset.end_error, 0.2);
}

TEST(TrackingController, HoldsTheLastCommandedPositionWhenThePlanEnds) {
  const HelicopterParameters vehicle = dmoc::testing::scenario_a(32).vehicle;
  plan_t plan = plan_of_scenario_a(32);
  // Cut the plan in the middle of the flight: it ends in motion.
  plan.n = plan.n / 2;
  plan.knots.resize(static_cast<std::size_t>(plan.n));
  const Vector3 last = knot_position(plan.knots[plan.n - 1]);
  const double yaw = so3::heading(messages::rotation(plan.knots[plan.n - 1].q));
  ContinuousState initial;
  initial.p = knot_position(plan.knots[0]);
  initial.R = messages::rotation(plan.knots[0].q);
  sim::SimulatorOptions options = sim::default_weather();
  options.plan_timeout = 0.0;  // one plan, flown to its end
  sim::Simulator simulator(vehicle, options, initial, kStart);
  simulator.set_plan(plan);
  const double end = plan.knots[plan.n - 1].t;
  auto seconds = [&] { return 1e-6 * static_cast<double>(simulator.utime() - kStart); };
  double worst = 0.0;
  while (seconds() < end + 30.0) {
    ASSERT_TRUE(simulator.step());
    const double t = seconds() - options.dt;  // the mode was chosen at the step's start
    const bool holding = t > end + options.hold_after;
    ASSERT_EQ(simulator.mode(), holding ? kHolding : kTracking) << t;
    if (t > end + 10.0) worst = std::max(worst, (simulator.state().p - last).norm());
  }
  EXPECT_EQ(simulator.hold_position(), last);
  RecordProperty("hold_error_m", std::to_string(worst));
  EXPECT_LT(worst, 0.05);  // offset-free in steady wind and mass error, gusts of 0.3 m/s
  EXPECT_LT(std::abs(std::remainder(so3::heading(simulator.state().R) - yaw, 2 * M_PI)), 0.02);
  vehicle_state_t message;
  simulator.state_message(message);
  EXPECT_EQ(message.mode, kHolding);
  EXPECT_EQ(messages::check(message), "");
}

// The plans stop coming (a planner killed, a link lost) while the vehicle flies a plan
// at speed: it stops along that plan, inside the part the plan covers (which the planner
// checked clear), instead of flying to its end and braking beyond it.
TEST(TrackingController, WhenPlansStopItStopsAlongThePlanWithinItsCover) {
  const HelicopterParameters vehicle = dmoc::testing::scenario_a(32).vehicle;
  plan_t plan = plan_of_scenario_a(32);
  const double end = plan.knots[plan.n - 1].t;
  ContinuousState initial;
  initial.p = knot_position(plan.knots[0]);
  initial.R = messages::rotation(plan.knots[0].q);
  sim::SimulatorOptions options = sim::default_weather();
  // The stream stops at 0.35 of the plan (at speed), the last plan received then.
  const double stop_at = 0.35 * end;
  const std::int64_t received = kStart + static_cast<std::int64_t>(stop_at * 1e6);
  sim::Simulator simulator(vehicle, options, initial, kStart);
  simulator.set_plan(plan);
  auto seconds = [&] { return 1e-6 * static_cast<double>(simulator.utime() - kStart); };
  while (simulator.utime() < received) {
    ASSERT_TRUE(simulator.step());
    if (simulator.utime() % 50000 == 0) simulator.set_plan(plan);  // 20 Hz, the same plan
  }
  simulator.set_plan(plan);  // the last one
  const double speed = simulator.state().v.norm();
  ASSERT_GT(speed, 1.0);
  // The plan's path, finely sampled, and the plan time nearest to a point.
  std::vector<std::pair<double, Vector3>> path;
  for (double t = 0.0; t <= end; t += 0.002)
    path.emplace_back(t, sim::plan_reference(vehicle, plan, t).p);
  auto nearest = [&](const Vector3& p) {
    std::pair<double, double> best{0.0, 1e9};  // plan time, distance
    for (const auto& [t, q] : path)
      if ((p - q).norm() < best.second) best = {t, (p - q).norm()};
    return best;
  };
  double off_path = 0.0, furthest = 0.0;
  while (seconds() < stop_at + options.plan_timeout + 15.0) {
    ASSERT_TRUE(simulator.step());
    const double t = seconds() - options.dt;
    const bool stopping = t > stop_at + options.plan_timeout + 0.01;
    if (stopping) {
      ASSERT_EQ(simulator.mode(), kHolding) << t;
    } else if (t < stop_at + options.plan_timeout - 0.01) {
      ASSERT_EQ(simulator.mode(), kTracking) << t;
    }
    const auto [plan_time, distance] = nearest(simulator.state().p);
    off_path = std::max(off_path, distance);
    furthest = std::max(furthest, plan_time);
  }
  RecordProperty("off_path_m", std::to_string(off_path));
  RecordProperty("stopped_at_plan_time_s", std::to_string(furthest));
  RecordProperty("plan_end_s", std::to_string(end));
  // On the checked path throughout, to within the tracking error of a 6 m/s stop on a
  // curving, climbing plan (0.51 m measured).
  EXPECT_LT(off_path, 0.55);
  EXPECT_LT(furthest, end - 0.1);               // stopped inside what the plan covers
  EXPECT_LT(simulator.state().v.norm(), 0.05);  // at rest, holding
  EXPECT_LT((simulator.state().p - simulator.hold_position()).norm(), 0.05);
  // A new plan resumes tracking.
  plan.start_utime = simulator.utime();
  simulator.set_plan(plan);
  ASSERT_TRUE(simulator.step());
  EXPECT_NE(simulator.mode(), kHolding);
}

TEST(TrackingController, WithoutAPlanItHoldsWhereItStarted) {
  const HelicopterParameters vehicle;
  ContinuousState initial;
  initial.p = Vector3(2.0, -1.0, 5.0);
  initial.R = so3::exp(Vector3(0.0, 0.0, 1.2));
  initial.v = Vector3(1.0, 0.5, -0.5);  // pushed off
  initial.Omega = Vector3(0.3, -0.2, 0.5);
  sim::Simulator simulator(vehicle, sim::default_weather(), initial, kStart);
  double worst = 0.0, worst_late = 0.0;
  for (int i = 0; i < 20000; ++i) {
    ASSERT_TRUE(simulator.step());
    const double error = (simulator.state().p - initial.p).norm();
    worst = std::max(worst, error);
    if (i > 10000) worst_late = std::max(worst_late, error);
  }
  EXPECT_EQ(simulator.mode(), kHolding);
  RecordProperty("excursion_m", std::to_string(worst));
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(worst_late, 0.05);
  EXPECT_LT(std::abs(std::remainder(so3::heading(simulator.state().R) - 1.2, 2 * M_PI)), 0.02);
}

TEST(TrackingController, AStalePlanIsHeldNotFlown) {
  const HelicopterParameters vehicle = dmoc::testing::scenario_a(32).vehicle;
  plan_t plan = plan_of_scenario_a(32);
  plan.start_utime = kStart - 60 * 1000000;  // ended a minute ago
  ContinuousState initial;
  initial.p = Vector3(1.0, 1.0, 4.0);
  sim::Simulator simulator(vehicle, sim::SimulatorOptions{}, initial, kStart);
  simulator.set_plan(plan);
  for (int i = 0; i < 5000; ++i)
    ASSERT_TRUE(simulator.step());
  EXPECT_EQ(simulator.mode(), kHolding);
  EXPECT_LT((simulator.state().p - initial.p).norm(), 0.01);  // did not fly to the plan
}

// A plan made ahead (a full plan solved while the vehicle flies the plan before) waits for
// its start; the plan before is flown until then. One that starts absurdly late is refused.
TEST(TrackingController, APlanThatStartsLaterWaitsForItsStart) {
  const HelicopterParameters vehicle = dmoc::testing::scenario_a(32).vehicle;
  const plan_t first = plan_of_scenario_a(32);
  ContinuousState initial;
  initial.p = knot_position(first.knots[0]);
  initial.R = messages::rotation(first.knots[0].q);
  sim::Simulator simulator(vehicle, sim::SimulatorOptions{}, initial, kStart);
  ASSERT_TRUE(simulator.set_plan(first));
  auto step_to = [&](std::int64_t utime) {
    while (simulator.utime() < utime)
      ASSERT_TRUE(simulator.step());
  };
  step_to(kStart + 500000);
  plan_t second = first;  // the same motion 1 m higher, from 0.3 s on
  second.plan_id = 2;
  second.start_utime = simulator.utime() + 300000;
  for (int k = 0; k < second.n; ++k)
    second.knots[k].p[2] += 1.0;
  ASSERT_TRUE(simulator.set_plan(second));
  auto reference_error = [&](const plan_t& plan) {
    const double t = 1e-6 * static_cast<double>(simulator.utime() - 1000 - plan.start_utime);
    return (simulator.reference().p - sim::plan_reference(vehicle, plan, t).p).norm();
  };
  step_to(second.start_utime - 1000);
  EXPECT_LT(reference_error(first), 1e-12);  // still the first plan
  EXPECT_EQ(simulator.mode(), kTracking);
  step_to(second.start_utime + 2000);
  EXPECT_LT(reference_error(second), 1e-12);  // the second from its start
  plan_t late = first;
  late.plan_id = 3;
  late.start_utime = simulator.utime() + 3000000;  // beyond max_plan_lead (2 s)
  EXPECT_FALSE(simulator.set_plan(late));
  step_to(simulator.utime() + 100000);
  EXPECT_LT(reference_error(second), 1e-12);  // refused: nothing changed
}

}  // namespace

// The planner's stop from 8 m/s, flown by the tracking controller from that state: the
// vehicle follows the braking and comes to rest where the plan does, within 0.1 m (a level
// hover at the point where the stop began was overshot by 6.8 m).
TEST(TrackingController, AStopFromSpeedIsFlownAlongItsBrakingToItsPoint) {
  const planner::ProblemDefinition P = dmoc::testing::scenario_a(16);
  const planner::RecedingHorizonOptions options;
  planner::RecedingHorizonPlanner planner(P, options);
  ContinuousState moving;
  moving.p = Vector3(0.0, 0.0, 5.0);
  moving.v = Vector3(8.0, 0.0, 0.0);
  ASSERT_EQ(planner.stop(moving, -options.latency, "test").source, planner::PlanSource::hover);
  plan_t plan;
  ASSERT_TRUE(messages::to_plan(planner.plan(), kStart, 1, kStart, plan_t::STATUS_HOVER, plan));
  const Flown flown =
      fly(plan, P.vehicle, sim::default_weather(), sim::VehicleControl::tracking, moving);
  RecordProperty("stop_max_error_m", std::to_string(flown.max_error));
  RecordProperty("stop_end_error_m", std::to_string(flown.end_error));
  EXPECT_LT(flown.max_error, 0.25);
  EXPECT_LT(flown.end_error, 0.2);
}

// Upset recovery: a vehicle pitched far from what it is asked to do must keep thrust, as
// this model's roll and pitch torques come only from the main rotor's (F_Omega): cutting
// it to the wanted force's small projection leaves no way to turn back, and it falls.
TEST(TrackingController, RecoversFromALargeTiltWithoutFalling) {
  const HelicopterParameters vehicle;
  for (const double tilt_deg : {60.0, 75.0, 90.0, 110.0}) {
    for (const double sign : {-1.0, 1.0}) {
      ContinuousState initial;
      initial.p = Vector3(0.0, 0.0, 20.0);
      initial.R = so3::exp(Vector3(0.0, sign * tilt_deg * M_PI / 180.0, 0.0));
      initial.v = Vector3(7.0, 0.0, -0.5);  // as a plan that braked hard left it
      sim::Simulator simulator(vehicle, sim::SimulatorOptions{}, initial, kStart);
      double lowest = initial.p.z();
      for (int i = 0; i < 15000; ++i) {
        ASSERT_TRUE(simulator.step());
        lowest = std::min(lowest, simulator.state().p.z());
      }
      SCOPED_TRACE(::testing::Message() << "tilt " << sign * tilt_deg << " deg");
      RecordProperty("altitude_lost_m_" + std::to_string(static_cast<int>(sign * tilt_deg)),
                     std::to_string(initial.p.z() - lowest));
      EXPECT_GT(lowest, initial.p.z() - 6.0);  // before: 42 m at 60 deg, 300 m at 90
      const Vector3 b3 = simulator.state().R.col(2);
      EXPECT_GT(b3.z(), std::cos(0.1));  // upright again
      EXPECT_LT(simulator.state().v.norm(), 0.3);
      EXPECT_LT((simulator.state().p - initial.p).norm(), 0.5);  // back where it holds
    }
  }
}
