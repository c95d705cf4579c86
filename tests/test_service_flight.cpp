// The planner daemon's core and the simulated vehicle in lockstep, as dmoc-planner and
// dmoc-sim run over LCM (every message as bytes through the service's decoders): what
// happens to a flight when the planner goes away and comes back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/service/planner_service.hpp"
#include "dmoc/sim/simulator.hpp"

namespace {

using namespace dmoc;
using messages::encode;

class ServiceFlight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new config::Scenario;
    const config::LoadResult loaded =
        config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml",
                              *scenario_, config::LoadOptions{DMOC_TEST_MAP_CACHE});
    ASSERT_TRUE(loaded.ok) << loaded.error;
  }
  static void TearDownTestSuite() { delete scenario_; }

  void SetUp() override {
    ASSERT_TRUE(scenario_ && scenario_->map);
    start_vehicle();
  }
  // The vehicle at the scenario's start, at rest, in the default weather.
  void start_vehicle() {
    ContinuousState initial;
    initial.p = scenario_->problem.boundary.p_initial;
    simulator_ = std::make_unique<sim::Simulator>(scenario_->problem.vehicle,
                                                  sim::default_weather(), initial, 1000000);
  }

  // A planner (re)started, as the daemon starts: no plan, no goal, no estimate.
  void start_planner(const service::ServiceOptions& options) {
    service::ServiceOutput output;
    output.plan = [this](const plan_t& plan) {
      if (!messages::check(plan).empty()) ++invalid_plans_;
      simulator_->set_plan(plan);
    };
    output.status = [](const planner_status_t&) {};
    output.log = [](int, const char* text) {  // DMOC_TEST_LOG=1: the daemon's log lines
      if (std::getenv("DMOC_TEST_LOG")) std::fprintf(stderr, "%s\n", text);
    };
    planner_ = std::make_unique<service::PlannerService>(service::lockstep_options(options),
                                                         *scenario_, output);
  }
  void stop_planner() { planner_.reset(); }

  void send_goal(const Vector3& p, std::int64_t id) {
    goal_t goal{};
    goal.utime = simulator_->utime();
    goal.goal_id = id;
    for (int j = 0; j < 3; ++j)
      goal.p[j] = p[j];
    const auto bytes = encode(goal);
    planner_->on_goal(bytes.data(), static_cast<int>(bytes.size()));
  }

  // seconds of simulated flight: the state at 100 Hz to the planner (if it runs), which
  // cycles at its rate on the state's clock.
  void fly(double seconds) {
    const long steps = std::lround(seconds / 1e-3);
    vehicle_state_t state{};
    for (long i = 1; i <= steps; ++i) {
      ASSERT_TRUE(simulator_->step());
      const Vector3 b3 = simulator_->state().R.col(2);
      max_tilt_ = std::max(max_tilt_, std::acos(std::clamp(b3.z(), -1.0, 1.0)));
      if (i % 10 != 0 || !planner_) continue;
      simulator_->state_message(state);
      const auto bytes = encode(state);
      planner_->on_state(bytes.data(), static_cast<int>(bytes.size()));
      planner_->cycle_on_state_time();
    }
  }

  double distance_to(const Vector3& p) const { return (simulator_->state().p - p).norm(); }

  static config::Scenario* scenario_;
  std::unique_ptr<sim::Simulator> simulator_;
  std::unique_ptr<service::PlannerService> planner_;
  int invalid_plans_ = 0;
  double max_tilt_ = 0.0;  ///< rad, over every step flown
};

config::Scenario* ServiceFlight::scenario_ = nullptr;

// The restart test's flight (tests/restart_test.sh, with a 5 s outage), in lockstep: the
// planner dies at ~20 m/s; the vehicle stops along its last plan and holds; a new planner
// gets the goal again. The vehicle's integrator wound up while it braked and held. Plans
// started at the measured state every cycle would hide the vehicle's error from that
// integrator, and it would never unwind: the vehicle stops short. Replanned from the plan's
// own state while the vehicle tracks it closely (the default), the vehicle arrives.
TEST_F(ServiceFlight, APlannerRestartedWhileTheVehicleHoldsArrivesBecausePlansStartFromThePlan) {
  const Vector3 goal = scenario_->problem.boundary.p_final;
  auto restarted_flight = [&](double plan_start_position_tolerance) {
    start_vehicle();
    service::ServiceOptions options;
    options.horizon.plan_start_position_tolerance = plan_start_position_tolerance;
    start_planner(options);
    fly(1.0);
    send_goal(goal, 1);
    fly(5.0);
    EXPECT_GT(simulator_->state().v.norm(), 10.0);  // in flight
    stop_planner();
    fly(5.0);
    EXPECT_EQ(int{simulator_->mode()}, int{vehicle_state_t::MODE_HOLDING});
    EXPECT_GT(distance_to(goal), 2.0);  // stopped short, along the plan: measured 3.3 m
    start_planner(options);
    fly(0.5);
    send_goal(goal, 1);  // the mission resends it
    fly(20.0);
  };
  restarted_flight(service::ServiceOptions{}.horizon.plan_start_position_tolerance);
  RecordProperty("final_m_from_goal", std::to_string(distance_to(goal)));
  EXPECT_LT(distance_to(goal), 0.3);  // measured 0.01 m
  EXPECT_LT(simulator_->state().v.norm(), 0.2);
  EXPECT_EQ(invalid_plans_, 0);
  // Every plan from the measured state: the same flight stops short.
  restarted_flight(0.0);
  RecordProperty("final_m_from_goal_from_measured_states", std::to_string(distance_to(goal)));
  EXPECT_GT(distance_to(goal), 1.0);  // measured 1.8 m
}

// The restart test's flight with a short outage: the planner comes back while the
// vehicle still brakes from ~17 m/s. Its first plan holds position, and must not ask for
// a stop the vehicle cannot follow: a hold at the point where the vehicle is would take a
// violent reversal (it measured 67-90 deg of tilt and 6 rad/s in tests/restart_test.sh,
// and with the goal's plan cut in, the vehicle flipped). It holds where it can stop.
TEST_F(ServiceFlight, APlannerRestartedWhileTheVehicleBrakesHoldsWhereItCanStop) {
  const Vector3 goal = scenario_->problem.boundary.p_final;
  service::ServiceOptions options;
  start_planner(options);
  fly(1.0);
  send_goal(goal, 1);
  fly(5.0);
  stop_planner();
  fly(1.0);
  EXPECT_EQ(int{simulator_->mode()}, int{vehicle_state_t::MODE_HOLDING});
  const double speed = simulator_->state().v.norm();
  EXPECT_GT(speed, 10.0);  // still braking: measured 17 m/s
  max_tilt_ = 0.0;
  start_planner(options);
  fly(0.5);
  const double hold_tilt = max_tilt_;
  send_goal(goal, 1);
  fly(15.0);
  RecordProperty("speed_at_restart", std::to_string(speed));
  RecordProperty("max_tilt_deg_holding", std::to_string(hold_tilt * 180.0 / M_PI));
  RecordProperty("max_tilt_deg", std::to_string(max_tilt_ * 180.0 / M_PI));
  RecordProperty("final_m_from_goal", std::to_string(distance_to(goal)));
  EXPECT_LT(max_tilt_, 45.0 * M_PI / 180.0);
  EXPECT_LT(distance_to(goal), 0.3);
  EXPECT_EQ(invalid_plans_, 0);
}

}  // namespace
