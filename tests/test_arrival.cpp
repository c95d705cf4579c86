// Arriving as planned: the lockstep canyon flight in process (real-time windows at 20 Hz,
// every plan checked exactly) follows its full plan to the goal and settles when the plan
// arrives, in calm air, in the default weather (wind, gusts, drag, mass and inertia
// error), and flying to the goal and back. The end-game: dmoc/flight/end_game.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "closed_loop_flight.hpp"
#include "dmoc/config/scenario_config.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;
using namespace dmoc::planner::testing;

const config::Scenario& canyon() {
  static const config::Scenario scenario = [] {
    config::Scenario s;
    const config::LoadResult loaded =
        config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml", s,
                              config::LoadOptions{DMOC_TEST_MAP_CACHE});
    EXPECT_TRUE(loaded.ok) << loaded.error;
    return s;
  }();
  return scenario;
}

FlightSetup canyon_setup(double seconds) {
  const config::Scenario& scenario = canyon();
  FlightSetup setup;
  setup.base = scenario.problem;
  setup.options.window_mode = WindowMode::real_time;
  setup.initial.p = scenario.problem.boundary.p_initial;
  setup.goal = scenario.problem.boundary.p_final;
  setup.goal_yaw = scenario.problem.boundary.yaw_final;
  setup.seconds = seconds;
  setup.map = scenario.map.get();
  setup.safety_distance = scenario.problem.terrain.safety_distance;
  return setup;
}

void record(const flight::EndGame& e, const std::string& leg) {
  ::testing::Test::RecordProperty(leg + "from_plan_m",
                                  std::to_string(e.max_distance_at_equal_times));
  ::testing::Test::RecordProperty(leg + "sink_m", std::to_string(e.max_sink));
  ::testing::Test::RecordProperty(leg + "heading_deg",
                                  std::to_string(e.max_heading_deviation * 180.0 / M_PI));
  ::testing::Test::RecordProperty(leg + "settle_s", std::to_string(e.settle_delay));
}

// The bounds every leg keeps: within 0.3 m of the full plan at equal times, no more than
// 0.2 m below the goal, the heading within 10 deg of the plan's, settled within 0.1 m of the
// goal no later than 1 s after the plan's arrival.
void expect_arrives_as_planned(const flight::EndGame& e) {
  EXPECT_LE(e.max_distance_at_equal_times, 0.3);
  EXPECT_LE(e.max_sink, 0.2);
  EXPECT_LE(e.max_heading_deviation, 10.0 * M_PI / 180.0);
  ASSERT_TRUE(e.settled);
  EXPECT_LE(e.settle_delay, 1.0);
}

void expect_safe(const Flight& f, double d_s) {
  EXPECT_GE(f.min_flown_plan_check, d_s);
  EXPECT_GT(f.min_flown_clearance, 0.8 * d_s);
  EXPECT_LE(f.worst_dynamics_residual, 1e-6);
  EXPECT_EQ(f.fallbacks, 0);
}

// A synthetic flight along a straight plan: 0.25 m low from t = 9 s to 11.5 s (the plan
// arrives at 10 s), the nose 0.2 rad off from 2 s to 3 s.
TEST(EndGame, MeasuresASyntheticFlight) {
  std::vector<flight::TimedPose> plan, flown;
  for (int k = 0; k <= 10; ++k)
    plan.push_back({double(k), Vector3(k, 0.0, 3.0), 0.0});
  for (int i = 0; i <= 1400; ++i) {
    const double t = 0.01 * i;
    const double low = t >= 9.0 && t < 11.5 ? 0.25 : 0.0;
    const double yaw = t >= 2.0 && t < 3.0 ? 0.2 : 0.0;
    flown.push_back({t, Vector3(std::min(t, 10.0), 0.0, 3.0 - low), yaw});
  }
  const flight::EndGame e = flight::end_game(plan, flown, Vector3(10.0, 0.0, 3.0));
  EXPECT_EQ(e.planned_arrival, 10.0);
  EXPECT_TRUE(e.arrived);
  EXPECT_TRUE(e.settled);
  EXPECT_NEAR(e.arrival_delay, 1.5, 1e-9);
  EXPECT_NEAR(e.settle_delay, 1.5, 1e-9);
  EXPECT_NEAR(e.max_distance_at_equal_times, 0.25, 1e-12);
  EXPECT_NEAR(e.max_distance_in_space, 0.25, 1e-12);
  EXPECT_NEAR(e.max_sink, 0.25, 1e-12);
  EXPECT_NEAR(e.max_heading_deviation, 0.2, 1e-12);
  // Leaving the goal again: arrived, not settled.
  flown.push_back({14.01, Vector3(10.5, 0.0, 3.0), 0.0});
  const flight::EndGame left = flight::end_game(plan, flown, Vector3(10.0, 0.0, 3.0));
  EXPECT_TRUE(left.arrived);
  EXPECT_FALSE(left.settled);
  // Headings wrap: 3.1 and -3.1 rad are 0.083 rad apart.
  const flight::EndGame wrapped =
      flight::end_game({{0.0, Vector3::Zero(), 3.1}, {1.0, Vector3::Zero(), 3.1}},
                       {{0.5, Vector3::Zero(), -3.1}}, Vector3::Zero());
  EXPECT_NEAR(wrapped.max_heading_deviation, 2.0 * M_PI - 6.2, 1e-12);
}

TEST(Arrival, InCalmAirTheFlightIsThePlan) {
  const FlightSetup setup = canyon_setup(16.0);
  const Flight f = fly(sim::SimulatorOptions{}, setup);
  ASSERT_EQ(f.end_games.size(), 1u);
  record(f.end_games[0], "");
  expect_arrives_as_planned(f.end_games[0]);
  expect_safe(f, setup.safety_distance);
}

TEST(Arrival, InTheDefaultWeatherTheFlightIsThePlan) {
  const FlightSetup setup = canyon_setup(16.0);
  const Flight f = fly(sim::default_weather(), setup);
  ASSERT_EQ(f.end_games.size(), 1u);
  record(f.end_games[0], "");
  expect_arrives_as_planned(f.end_games[0]);
  expect_safe(f, setup.safety_distance);
}

TEST(Arrival, ToTheGoalAndBackBothLegsAreThePlan) {
  FlightSetup setup = canyon_setup(32.0);
  // Back to the start, nose first, once the first leg has settled.
  setup.later_goals.push_back({canyon().problem.boundary.p_initial, M_PI, 14.0});
  const Flight f = fly(sim::default_weather(), setup);
  ASSERT_EQ(f.end_games.size(), 2u);
  record(f.end_games[0], "out_");
  record(f.end_games[1], "back_");
  expect_arrives_as_planned(f.end_games[0]);
  expect_arrives_as_planned(f.end_games[1]);
  expect_safe(f, setup.safety_distance);
}

}  // namespace
