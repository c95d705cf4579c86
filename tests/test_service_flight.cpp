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
#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/messages/messages.hpp"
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
  void start_vehicle(const Vector3* at = nullptr) {
    ContinuousState initial;
    initial.p = at ? *at : scenario_->problem.boundary.p_initial;
    simulator_ = std::make_unique<sim::Simulator>(scenario_->problem.vehicle,
                                                  sim::default_weather(), initial, 1000000);
  }

  // A planner (re)started, as the daemon starts: no plan, no goal, no estimate. full_lead:
  // every full plan made that far ahead (s; lockstep otherwise makes none ahead).
  void start_planner(const daemon::ServiceOptions& options, double full_lead = 0.0) {
    daemon::ServiceOutput output;
    output.plan = [this](const plan_t& plan) {
      if (!messages::check(plan).empty()) ++invalid_plans_;
      made_ = plan;
    };
    output.status = [this](const planner_status_t& status) {
      if (std::getenv("DMOC_TEST_LOG") &&
          std::string(reinterpret_cast<const char*>(status.text)) != "ok")
        std::fprintf(stderr, "status of plan %lld: %s\n", static_cast<long long>(status.plan_id),
                     status.text);
      if (status.kind == planner_status_t::KIND_FULL && status.goal_id != 0) {
        goal_status_ = reinterpret_cast<const char*>(status.text);
        if (status.plan_id == made_.plan_id) goal_plan_knots_ = made_.n;
      }
      if (status.plan_id != made_.plan_id || status.plan_id == 0) return;  // no plan made
      pending_statuses_ += status.kind == planner_status_t::KIND_PENDING;
      if (status.kind == planner_status_t::KIND_FULL && full_solve_delay_ > 0.0) {
        delayed_ = true;  // it reaches the vehicle when its solve is over
        deliver_at_ = simulator_->utime() + std::llround(full_solve_delay_ * 1e6);
      } else {
        simulator_->set_plan(made_);
      }
    };
    output.log = [this](int level, const char* text) {  // DMOC_TEST_LOG=1: print them
      if (std::getenv("DMOC_TEST_LOG")) std::fprintf(stderr, "%s\n", text);
      if (level == 0) errors_.push_back(text);
    };
    daemon::ServiceOptions lockstep = daemon::lockstep_options(options);
    lockstep.full_lead_min = lockstep.full_lead_max = full_lead;
    planner_ = std::make_unique<daemon::PlannerService>(lockstep, *scenario_, output);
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
      if (delayed_ && simulator_->utime() >= deliver_at_) {
        simulator_->set_plan(made_);
        delayed_ = false;
      }
      ASSERT_TRUE(simulator_->step());
      const Vector3 b3 = simulator_->state().R.col(2);
      max_tilt_ = std::max(max_tilt_, std::acos(std::clamp(b3.z(), -1.0, 1.0)));
      const sim::TrackingReference& reference = simulator_->reference();
      if (i > 1) {
        reference_jump_ = std::max(reference_jump_, (reference.p - last_reference_.p).norm());
        velocity_jump_ = std::max(velocity_jump_, (reference.v - last_reference_.v).norm());
      }
      last_reference_ = reference;
      // While a full plan is being solved, the planner takes no state.
      if (i % 10 != 0 || !planner_ || delayed_) continue;
      simulator_->state_message(state);
      const auto bytes = encode(state);
      planner_->on_state(bytes.data(), static_cast<int>(bytes.size()));
      planner_->cycle_on_state_time();
    }
  }

  double distance_to(const Vector3& p) const { return (simulator_->state().p - p).norm(); }

  static config::Scenario* scenario_;
  std::unique_ptr<sim::Simulator> simulator_;
  std::unique_ptr<daemon::PlannerService> planner_;
  int invalid_plans_ = 0;
  double max_tilt_ = 0.0;  ///< rad, over every step flown
  /// The largest change of the vehicle's reference (position m, velocity m/s) in one 1 ms
  /// step: ~v dt and ~a dt when it is continuous.
  double reference_jump_ = 0.0, velocity_jump_ = 0.0;
  sim::TrackingReference last_reference_;
  /// A full plan's solve takes this long on the vehicle's clock (s): it reaches the vehicle
  /// that much later, and the planner sees no state meanwhile.
  double full_solve_delay_ = 0.0;
  plan_t made_{};  ///< the plan just published
  bool delayed_ = false;
  std::int64_t deliver_at_ = 0;
  int pending_statuses_ = 0;         ///< cycles that published a plan made ahead again
  std::string goal_status_;          ///< the status text of the last full plan to a goal
  std::vector<std::string> errors_;  ///< the daemon's error-level log lines
  int goal_plan_knots_ = 0;          ///< and its knots as published
};

config::Scenario* ServiceFlight::scenario_ = nullptr;

// The canyon's full plan at N = 64 flies 4.7 deg off its knots in its worst segment (the
// continuous equations at 1 kHz): its status says so, never "ok"; within a looser
// tolerance it is "ok". Either way it is flown (the windows, at their finer h, are what
// the vehicle tracks).
TEST_F(ServiceFlight, AFullPlanAboveTheDefectToleranceIsNeverReportedOk) {
  const Vector3 goal = scenario_->problem.boundary.p_final;
  struct Case {
    double attitude_degrees;
    bool refine;
    const char* status;  // the status text begins so
    int knots;           // of the published goal plan
  };
  // The canyon's goal plan flies 1.7 deg off its knots (N = 64), 0.5 deg refined.
  for (const Case& c : {Case{1.0, false, "defect above tolerance: ", 65},
                        Case{45.0, false, "ok", 65}, Case{1.0, true, "ok", 129}}) {
    start_vehicle();
    daemon::ServiceOptions options;
    options.horizon.defect.attitude_tolerance = c.attitude_degrees * M_PI / 180.0;
    options.horizon.refine_full_plans = c.refine;
    goal_status_.clear();
    goal_plan_knots_ = 0;
    start_planner(options);
    fly(0.5);
    send_goal(goal, 1);
    fly(2.0);
    SCOPED_TRACE(std::to_string(c.attitude_degrees) + (c.refine ? " deg, refined" : " deg"));
    EXPECT_EQ(goal_status_.rfind(c.status, 0), 0u) << goal_status_;
    EXPECT_EQ(goal_plan_knots_, c.knots);
    EXPECT_EQ(invalid_plans_, 0);
    EXPECT_GT(simulator_->state().v.norm(), 3.0);  // flown either way
    stop_planner();
  }
}

// The restart test's flight (tests/restart_test.sh, with a 5 s outage), in lockstep: the
// planner dies at ~20 m/s; the vehicle stops along its last plan and holds; a new planner
// gets the goal again. The vehicle's integrator wound up while it braked and held. Plans
// started at the measured state every cycle would hide the vehicle's error from that
// integrator, and it would never unwind: the vehicle stops short. Replanned from the plan's
// own state while the vehicle tracks it closely (the default), the vehicle arrives.
TEST_F(ServiceFlight, AVehicleInsideTheTerrainIsToldOnceWithWhereAndWhy) {
  // Half a metre below the canyon floor: no plan from there passes the exact check.
  const Vector3 buried(0.0, 0.0, -0.5);
  start_vehicle(&buried);
  start_planner(daemon::ServiceOptions{});
  fly(0.5);
  send_goal(scenario_->problem.boundary.p_final, 1);
  fly(0.5);
  ASSERT_EQ(errors_.size(), 1u);  // said once, not at every refused plan
  EXPECT_NE(errors_[0].find("the vehicle is inside the terrain at (0.0, 0.0, -0.5)"),
            std::string::npos)
      << errors_[0];
  EXPECT_NE(errors_[0].find("simulator.initial"), std::string::npos) << errors_[0];
  EXPECT_EQ(invalid_plans_, 0);
}

TEST_F(ServiceFlight, APlannerRestartedWhileTheVehicleHoldsArrivesBecausePlansStartFromThePlan) {
  const Vector3 goal = scenario_->problem.boundary.p_final;
  auto restarted_flight = [&](double plan_start_position_tolerance) {
    start_vehicle();
    daemon::ServiceOptions options;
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
  restarted_flight(daemon::ServiceOptions{}.horizon.plan_start_position_tolerance);
  RecordProperty("final_m_from_goal", std::to_string(distance_to(goal)));
  EXPECT_LT(distance_to(goal), 0.3);  // measured 0.01 m
  EXPECT_LT(simulator_->state().v.norm(), 0.2);
  EXPECT_EQ(invalid_plans_, 0);
  // Every plan from the measured state: the same flight stops short.
  restarted_flight(0.0);
  RecordProperty("final_m_from_goal_from_measured_states", std::to_string(distance_to(goal)));
  EXPECT_GT(distance_to(goal), 0.5);  // measured 0.77 m (1.8 m before the integral's speed gate)
}

// The restart test's flight with a short outage: the planner comes back while the
// vehicle still brakes from ~17 m/s. Its first plan holds position, and must not ask for
// a stop the vehicle cannot follow: a hold at the point where the vehicle is would take a
// violent reversal (it measured 67-90 deg of tilt and 6 rad/s in tests/restart_test.sh,
// and with the goal's plan cut in, the vehicle flipped). It holds where it can stop.
TEST_F(ServiceFlight, APlannerRestartedWhileTheVehicleBrakesHoldsWhereItCanStop) {
  const Vector3 goal = scenario_->problem.boundary.p_final;
  daemon::ServiceOptions options;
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

// A goal changed in flight whose full plan takes 0.3 s to solve (as on a loaded machine).
// Made 0.4 s ahead, it starts from the flown plan's state then; the vehicle flies its plan
// until then, and the new one takes over without a jump of the reference. Made from the
// measured state, it lands 0.3 s into itself, away from where the plan flown meanwhile has
// taken the vehicle: the reference jumps.
TEST_F(ServiceFlight, AFullPlanMadeAheadTakesOverWithoutAJumpOfTheReference) {
  const Vector3 goal = scenario_->problem.boundary.p_final;
  Vector3 second_goal = Vector3::Zero();
  double steady_jump = 0.0, steady_velocity_jump = 0.0;
  auto changed_goal = [&](double lead) {
    start_vehicle();
    full_solve_delay_ = 0.3;
    pending_statuses_ = 0;
    start_planner(daemon::ServiceOptions{}, lead);
    fly(1.0);
    send_goal(goal, 1);
    fly(1.0);
    reference_jump_ = velocity_jump_ = 0.0;
    fly(3.0);  // what the reference does in a step of flight
    steady_jump = std::max(steady_jump, reference_jump_);
    steady_velocity_jump = std::max(steady_velocity_jump, velocity_jump_);
    EXPECT_GT(simulator_->state().v.norm(), 8.0);  // in flight
    if (lead > 0.0) second_goal = simulator_->state().p + 2.0 * simulator_->state().v;
    reference_jump_ = velocity_jump_ = 0.0;
    send_goal(second_goal, 2);
    fly(3.0);
  };
  changed_goal(0.4);
  const double jump = reference_jump_, velocity_jump = velocity_jump_;
  const int pending = pending_statuses_;
  changed_goal(0.0);
  RecordProperty("reference_jump_made_ahead_m", std::to_string(jump));
  RecordProperty("velocity_jump_made_ahead_m_s", std::to_string(velocity_jump));
  RecordProperty("reference_jump_m", std::to_string(reference_jump_));
  RecordProperty("velocity_jump_m_s", std::to_string(velocity_jump_));
  RecordProperty("steady_reference_jump_m", std::to_string(steady_jump));
  RecordProperty("steady_velocity_jump_m_s", std::to_string(steady_velocity_jump));
  // Made ahead, the take-over is as smooth as steady flight (measured 0.021 m and 0.105 m/s
  // against 0.022 m and 0.100 m/s); from the measured state, it jumps (0.32 m, 2.0 m/s).
  EXPECT_GT(pending, 0);  // cycles before it started published it again
  EXPECT_LE(jump, 1.1 * steady_jump);
  EXPECT_LE(velocity_jump, 1.1 * steady_velocity_jump);
  EXPECT_EQ(pending_statuses_, 0);
  EXPECT_GT(reference_jump_, 3.0 * steady_jump);
  EXPECT_GT(velocity_jump_, 3.0 * steady_velocity_jump);
  EXPECT_EQ(invalid_plans_, 0);
}

}  // namespace
