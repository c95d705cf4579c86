// Vehicles planned decentrally in lockstep, in process: each a planner service and a
// simulated vehicle, as dmoc-planner --vehicle N and dmoc-sim run, every message as bytes
// through the services' decoders; each planner's traffic goes to every other planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

struct Vehicle {
  std::unique_ptr<sim::Simulator> simulator;
  std::unique_ptr<daemon::PlannerService> planner;
  plan_t made{};
  int fallbacks = 0, plans = 0;
  int counted_replans = 0;     ///< window replans whose allocations were counted
  int allocating_replans = 0;  ///< those that allocated (with their preparation)
};

class Fleet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new config::Scenario;
    const config::LoadResult loaded =
        config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml",
                              *scenario_, config::LoadOptions{DMOC_TEST_MAP_CACHE});
    ASSERT_TRUE(loaded.ok) << loaded.error;
  }
  static void TearDownTestSuite() { delete scenario_; }

  // Vehicle `id` (from 1) at p with heading yaw, at rest, in the default weather.
  void add_vehicle(const Vector3& p, double yaw, int max_neighbours = 7) {
    const int id = static_cast<int>(vehicles_.size()) + 1;
    auto v = std::make_unique<Vehicle>();
    ContinuousState initial;
    initial.p = p;
    initial.R = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
    v->simulator = std::make_unique<sim::Simulator>(scenario_->problem.vehicle,
                                                    sim::default_weather(), initial, 1000000);
    daemon::ServiceOptions options = daemon::lockstep_options(daemon::ServiceOptions{});
    options.vehicle_id = id;
    options.horizon.max_neighbours = max_neighbours;
    Vehicle* self = v.get();
    daemon::ServiceOutput output;
    output.plan = [self](const plan_t& plan) { self->made = plan; };
    output.status = [self, id](const planner_status_t& status) {
      if (std::getenv("DMOC_TEST_LOG"))
        std::fprintf(stderr, "vehicle %d status: %s\n", id, status.text);
      if (status.kind == planner_status_t::KIND_WINDOW && status.allocations >= 0)
        ++self->counted_replans;
      if (status.kind == planner_status_t::KIND_WINDOW && status.allocations > 0)
        ++self->allocating_replans;
      if (status.plan_id != self->made.plan_id || status.plan_id == 0) return;
      ++self->plans;
      if (self->made.status != plan_t::STATUS_OK) ++self->fallbacks;
      self->simulator->set_plan(self->made);
    };
    output.traffic = [this, id](const traffic_t& traffic) {
      const auto bytes = encode(traffic);
      for (std::size_t j = 0; j < vehicles_.size(); ++j)
        if (static_cast<int>(j) + 1 != id)
          vehicles_[j]->planner->on_traffic(bytes.data(), static_cast<int>(bytes.size()));
    };
    output.log = [id](int, const char* text) {
      if (std::getenv("DMOC_TEST_LOG")) std::fprintf(stderr, "vehicle %d: %s\n", id, text);
    };
    v->planner = std::make_unique<daemon::PlannerService>(options, *scenario_, output);
    vehicles_.push_back(std::move(v));
  }

  void send_goal(int index, const Vector3& p, double yaw) {
    goal_t goal{};
    goal.utime = vehicles_[index]->simulator->utime();
    goal.goal_id = 1;
    for (int j = 0; j < 3; ++j)
      goal.p[j] = p[j];
    goal.yaw = yaw;
    const auto bytes = encode(goal);
    vehicles_[index]->planner->on_goal(bytes.data(), static_cast<int>(bytes.size()));
  }

  // Seconds of flight at 1 kHz; states at 100 Hz to each vehicle's planner. The closest
  // any two vehicles' centres come at any step, in the downwash metric (vertical lengths
  // halved): less both hulls' radii, a lower bound on their separation.
  void fly(double seconds) {
    const long steps = std::lround(seconds / 1e-3);
    vehicle_state_t state{};
    const double vertical_scale = daemon::ServiceOptions{}.horizon.separation_vertical_scale;
    const Vector3 downwash(1.0, 1.0, 1.0 / vertical_scale);
    for (long i = 1; i <= steps; ++i) {
      for (auto& v : vehicles_)
        ASSERT_TRUE(v->simulator->step());
      for (std::size_t a = 0; a < vehicles_.size(); ++a)
        for (std::size_t b = a + 1; b < vehicles_.size(); ++b)
          closest_ = std::min(closest_, downwash
                                            .cwiseProduct(vehicles_[a]->simulator->state().p -
                                                          vehicles_[b]->simulator->state().p)
                                            .norm());
      if (i % 10 != 0) continue;
      for (auto& v : vehicles_) {
        v->simulator->state_message(state);
        const auto bytes = encode(state);
        v->planner->on_state(bytes.data(), static_cast<int>(bytes.size()));
        v->planner->cycle_on_state_time();
      }
    }
  }

  const Vector3& position(int index) const { return vehicles_[index]->simulator->state().p; }

  static config::Scenario* scenario_;
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
  double closest_ = 1e9;
};

config::Scenario* Fleet::scenario_ = nullptr;

// The canyon both ways: two vehicles enter from its ends at 3 m and swap, head on in a
// canyon 14 m wide. Each plans around the other's traffic: both arrive, and at every 1 ms
// step their centres are far enough apart that the hulls keep d_v. Without the rows
// (max_neighbours 0) they pass closer than that.
TEST_F(Fleet, TwoVehiclesSwapEndsOfTheCanyonKeepingTheirDistance) {
  const Vector3 west(0.0, 0.0, 3.0), east(120.0, 0.0, 3.0);
  const Vector3 west_goal = west, east_goal = east;
  const double d_v = daemon::ServiceOptions{}.horizon.separation_distance;
  const double bound = d_v + 2.0 * hull_radius(scenario_->problem.vehicle.body);
  for (const int max_neighbours : {0, 7}) {
    SCOPED_TRACE(max_neighbours);
    vehicles_.clear();
    closest_ = 1e9;
    add_vehicle(west, 0.0, max_neighbours);
    add_vehicle(east, M_PI, max_neighbours);
    fly(1.0);
    send_goal(0, east_goal, 0.0);
    send_goal(1, west_goal, M_PI);
    if (max_neighbours == 0) {
      fly(8.0);  // past the middle
      std::printf("without the rows: closest %.2f m\n", closest_);
      EXPECT_LT(closest_, bound);  // deterministic (lockstep): 2.28 m against 2.42
      continue;
    }
    fly(15.0);
    EXPECT_GE(closest_, bound);
    EXPECT_LT((position(0) - east_goal).norm(), 0.1);
    EXPECT_LT((position(1) - west_goal).norm(), 0.1);
    for (const auto& v : vehicles_) {
      EXPECT_GT(v->counted_replans, 200);
      EXPECT_EQ(v->allocating_replans, 0);  // the rows' capacity is fixed
    }
    std::printf("closest %.2f m (downwash metric, bound %.2f); fallbacks %d of %d, %d of %d\n",
                closest_, bound, vehicles_[0]->fallbacks, vehicles_[0]->plans,
                vehicles_[1]->fallbacks, vehicles_[1]->plans);
  }
}

}  // namespace
