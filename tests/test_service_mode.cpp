// The planner service's modes: the transition function against its table (tools/README.md
// draws the same), and the service moving through them as goals, maps and plans come.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <sstream>
#include <string>
#include <vector>

#include "dmoc/daemon/planner_service.hpp"

namespace {

using namespace dmoc;
using daemon::ServiceEvent;
using daemon::ServiceMode;
using messages::encode;

TEST(ServiceMode, TheTransitionFunctionIsItsTable) {
  constexpr ServiceMode I = ServiceMode::idle, P = ServiceMode::planning, F = ServiceMode::flying;
  const ServiceEvent events[] = {ServiceEvent::goal,           ServiceEvent::map,
                                 ServiceEvent::hold,           ServiceEvent::plan_accepted,
                                 ServiceEvent::plan_refused,   ServiceEvent::goal_refused,
                                 ServiceEvent::windows_failing};
  // Rows: idle, planning, flying; columns: the events above, in order.
  const ServiceMode table[3][7] = {
      {P, I, P, I, I, I, I},
      {P, P, P, F, P, I, P},
      {P, P, F, F, F, F, P},
  };
  const ServiceMode modes[] = {I, P, F};
  for (int m = 0; m < 3; ++m)
    for (int e = 0; e < 7; ++e)
      EXPECT_EQ(daemon::next_mode(modes[m], events[e]), table[m][e]) << m << " " << e;
}

class ServiceModes : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(
        config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml",
                              scenario_, config::LoadOptions{DMOC_TEST_MAP_CACHE})
            .ok);
    daemon::ServiceOutput output;
    output.status = [&](const planner_status_t& s) { statuses_.push_back(s); };
    service_ = std::make_unique<daemon::PlannerService>(
        daemon::lockstep_options(daemon::ServiceOptions{}), scenario_, output);
  }
  void send_state(std::int64_t utime) {
    ContinuousState state;
    state.p = scenario_.problem.boundary.p_initial;
    ControlInput hover;
    hover.u = Vector2(scenario_.problem.vehicle.m * scenario_.problem.vehicle.g, 0.0);
    vehicle_state_t message;
    messages::from_state(state, hover, utime, message);
    const auto bytes = encode(message);
    service_->on_state(bytes.data(), static_cast<int>(bytes.size()));
  }
  void send_goal(std::int64_t id, double x, double y) {  // on the canyon's centre line

    goal_t goal{};
    goal.utime = 1000000;
    goal.goal_id = id;
    goal.p[0] = x;
    goal.p[1] = y;
    goal.p[2] = 3.0;
    const auto bytes = encode(goal);
    service_->on_goal(bytes.data(), static_cast<int>(bytes.size()));
  }
  void send_map() {  // the scenario's own map, as an update
    std::ostringstream blob;
    ASSERT_TRUE(scenario_.map->writeBinary(blob));
    const std::string data = blob.str();
    map_update_t update{};
    update.utime = 1000000;
    update.map_id = 3;
    update.data.assign(data.begin(), data.end());
    update.size = static_cast<int>(update.data.size());
    const auto bytes = encode(update);
    service_->on_map(bytes.data(), static_cast<int>(bytes.size()));
  }

  config::Scenario scenario_;  // its own copy: a map update replaces the map and the field
  std::vector<planner_status_t> statuses_;
  std::unique_ptr<daemon::PlannerService> service_;
};

TEST_F(ServiceModes, AHoldThenAGoalThenAMapEachPlanFullThenFly) {
  EXPECT_EQ(service_->mode(), ServiceMode::idle);
  send_state(1000000);
  service_->cycle(1000000);  // holds: the hold's full plan
  EXPECT_EQ(service_->mode(), ServiceMode::flying);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
  EXPECT_EQ(service_->goal_id(), 0);
  send_goal(4, 60.0, 0.0);
  EXPECT_EQ(service_->mode(), ServiceMode::planning);
  send_state(1050000);
  service_->cycle(1050000);
  EXPECT_EQ(service_->mode(), ServiceMode::flying);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
  EXPECT_EQ(statuses_.back().goal_id, 4);
  send_state(1100000);
  service_->cycle(1100000);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_WINDOW});
  send_map();
  EXPECT_EQ(service_->mode(), ServiceMode::planning);
  send_state(1150000);
  service_->cycle(1150000);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
  EXPECT_EQ(statuses_.back().goal_id, 4);
  EXPECT_EQ(service_->mode(), ServiceMode::flying);
}

TEST_F(ServiceModes, AMapThatComesWhileAGoalWaitsForItsPlanKeepsTheGoal) {
  send_state(1000000);
  service_->cycle(1000000);  // the hold
  send_goal(5, 20.0, 10.392);
  send_map();  // before the goal's cycle: the goal's full plan is made on the new map
  EXPECT_EQ(service_->mode(), ServiceMode::planning);
  EXPECT_EQ(service_->goal_id(), 5);
  send_state(1050000);
  service_->cycle(1050000);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
  EXPECT_EQ(statuses_.back().goal_id, 5);
  EXPECT_EQ(service_->planner().goal().x(), 20.0);
}

}  // namespace
