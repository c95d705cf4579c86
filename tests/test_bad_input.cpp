// Every kind of bad input the planner daemon can receive, sent to its transport-free core
// (the code dmoc-planner runs on each LCM message): each is rejected or handled with a
// status and a log line, nothing crashes, and a valid plan is still published every cycle.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <octomap/OcTree.h>

#include <sstream>

#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/planner/verify/exact_check.hpp"

namespace {

using namespace dmoc;
using messages::encode;

const std::string kScenario = std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml";

class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shared_ = new config::Scenario;
    const config::LoadResult loaded =
        config::load_scenario(kScenario, *shared_, config::LoadOptions{DMOC_TEST_MAP_CACHE});
    ASSERT_TRUE(loaded.ok) << loaded.error;
  }
  static void TearDownTestSuite() { delete shared_; }
  void SetUp() override {
    ASSERT_TRUE(shared_ && shared_->map);
    config::Scenario& scenario_ = *shared_;  // loaded once: terrain and field take a second
    daemon::ServiceOutput output;
    output.plan = [this](const plan_t& plan) { plans_.push_back(plan); };
    output.status = [this](const planner_status_t& status) { statuses_.push_back(status); };
    output.log = [this](int level, const char* text) {
      if (level <= 1) warnings_.push_back(text);
    };
    // Iteration caps, no wall-clock deadlines: the test is deterministic.
    service_ = std::make_unique<daemon::PlannerService>(
        daemon::lockstep_options(daemon::ServiceOptions{}), scenario_, output);
    state_.p = scenario_.problem.boundary.p_initial;
    vehicle_ = scenario_.problem.vehicle;
  }

  std::vector<std::uint8_t> state_bytes(std::int64_t utime, const ContinuousState& s) {
    vehicle_state_t message;
    ControlInput hover;
    hover.u = Vector2(vehicle_.m * vehicle_.g, 0.0);
    messages::from_state(s, hover, utime, message, mode_);
    return encode(message);
  }
  std::int8_t mode_ = vehicle_state_t::MODE_TRACKING;  ///< what the states say
  void send_state(const std::vector<std::uint8_t>& bytes) {
    service_->on_state(bytes.data(), static_cast<int>(bytes.size()));
  }
  // A good state at utime, then a cycle there.
  void fly_to(std::int64_t utime) {
    send_state(state_bytes(utime, state_));
    service_->cycle(utime);
  }
  // A warning since the last call contains text (each expectation needs a fresh one).
  bool warned(const std::string& text) {
    bool found = false;
    for (std::size_t i = checked_; i < warnings_.size(); ++i)
      found = found || warnings_[i].find(text) != std::string::npos;
    checked_ = warnings_.size();
    return found;
  }
  goal_t goal(double x, double y, double z) const {
    goal_t g{};
    g.utime = 5;
    g.goal_id = 9;
    g.p[0] = x;
    g.p[1] = y;
    g.p[2] = z;
    return g;
  }
  void send_goal(const goal_t& g) {
    const auto bytes = encode(g);
    service_->on_goal(bytes.data(), static_cast<int>(bytes.size()));
  }

  static config::Scenario* shared_;
  HelicopterParameters vehicle_;
  std::unique_ptr<daemon::PlannerService> service_;
  std::vector<plan_t> plans_;
  std::vector<planner_status_t> statuses_;
  std::vector<std::string> warnings_;
  std::size_t checked_ = 0;  // warnings already looked at by warned()
  ContinuousState state_;
};

config::Scenario* BadInput::shared_ = nullptr;

TEST_F(BadInput, UndecodableBytesOnEveryChannelAreRejected) {
  const std::vector<std::uint8_t> junk(97, 0x5A);
  service_->on_state(junk.data(), static_cast<int>(junk.size()));
  EXPECT_TRUE(warned("rejected state"));
  service_->on_goal(junk.data(), static_cast<int>(junk.size()));
  EXPECT_TRUE(warned("rejected goal"));
  service_->on_map(junk.data(), static_cast<int>(junk.size()));
  EXPECT_TRUE(warned("rejected map"));
  service_->on_state(nullptr, 0);
  EXPECT_TRUE(warned("rejected state"));
  const std::vector<std::uint8_t> one(1, 0);
  service_->on_goal(one.data(), 1);
  EXPECT_TRUE(warned("rejected goal"));
  EXPECT_FALSE(service_->has_state());
  // Without a state the cycle publishes a status and no plan.
  service_->cycle(1000000);
  EXPECT_TRUE(plans_.empty());
  ASSERT_EQ(statuses_.size(), 1u);
  EXPECT_STREQ(reinterpret_cast<const char*>(statuses_[0].text), "waiting for a vehicle state");
}

TEST_F(BadInput, BadStatesAreRejectedAndTheLastGoodOneKept) {
  fly_to(1000000);
  ASSERT_EQ(plans_.size(), 1u);  // holding position
  auto good = state_bytes(1010000, state_);
  // NaN and inf fields.
  ContinuousState nan_state = state_;
  nan_state.v.x() = NAN;
  send_state(state_bytes(1010000, nan_state));
  EXPECT_TRUE(warned("NaN or inf"));
  ContinuousState inf_state = state_;
  inf_state.Omega.z() = INFINITY;
  send_state(state_bytes(1010000, inf_state));
  EXPECT_TRUE(warned("NaN or inf"));
  // A non-unit quaternion.
  vehicle_state_t message;
  messages::Check reason;
  ASSERT_TRUE(messages::decode(good.data(), static_cast<int>(good.size()), message, reason));
  message.q[0] = 0.7;
  send_state(encode(message));
  EXPECT_TRUE(warned("not unit"));
  // Truncated in transit.
  service_->on_state(good.data(), static_cast<int>(good.size()) - 8);
  EXPECT_TRUE(warned("rejected state"));
  // Stale (same time) and out of order (older).
  send_state(state_bytes(1000000, state_));
  EXPECT_TRUE(warned("stale or out of order"));
  send_state(state_bytes(999000, state_));
  EXPECT_TRUE(warned("stale or out of order"));
  EXPECT_EQ(service_->state_utime(), 1000000);
  // The good one still goes through, and cycles keep publishing valid plans.
  send_state(good);
  EXPECT_EQ(service_->state_utime(), 1010000);
  service_->cycle(1050000);
  ASSERT_EQ(plans_.size(), 2u);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_WINDOW});
  EXPECT_EQ(statuses_.back().allocations, 0);  // the first window replan allocates nothing
  EXPECT_EQ(messages::check(plans_.back()), "");
  EXPECT_EQ(plans_.back().status, plan_t::STATUS_OK);
}

TEST_F(BadInput, StatesOutsideThePhysicalEnvelopeAreRejectedAndForgotten) {
  fly_to(1000000);
  const double huge = std::numeric_limits<double>::max();
  struct Case {
    Vector3 p, v, Omega;
    const char* reason;
  };
  const Vector3 p0 = state_.p;
  const Case cases[] = {
      {Vector3(2e4, 0, 3), Vector3::Zero(), Vector3::Zero(), "outside the map box"},
      {Vector3(1e300, 0, 3), Vector3::Zero(), Vector3::Zero(), "outside the map box"},
      {Vector3(0, 0, -1e300), Vector3::Zero(), Vector3::Zero(), "outside the map box"},
      {p0, Vector3(huge, 0, 0), Vector3::Zero(), "speed"},
      {p0, Vector3(0, 0, 200.0), Vector3::Zero(), "speed"},
      {p0, Vector3::Zero(), Vector3(0, 1e6, 0), "body rate"},
  };
  std::int64_t utime = 1010000;
  for (const Case& c : cases) {
    ContinuousState bad = state_;
    bad.p = c.p;
    bad.v = c.v;
    bad.Omega = c.Omega;
    send_state(state_bytes(utime, bad));
    EXPECT_TRUE(warned(c.reason)) << c.reason;
    EXPECT_EQ(service_->state_utime(), 1000000);  // nothing of it kept
  }
  // The next good state is taken, and the plans stay valid and finite.
  send_state(state_bytes(utime, state_));
  EXPECT_EQ(service_->state_utime(), utime);
  service_->cycle(1050000);
  EXPECT_EQ(messages::check(plans_.back()), "");
  EXPECT_EQ(plans_.back().status, plan_t::STATUS_OK);
  for (double f : plans_.back().external_force)
    EXPECT_TRUE(std::isfinite(f));
}

TEST_F(BadInput, AStateFromTheFutureIsForgottenNotLatched) {
  fly_to(1000000);
  // One state an hour ahead: rejected; the real states after it still go through.
  send_state(state_bytes(1000000 + 3600000000LL, state_));
  EXPECT_TRUE(warned("ahead of the last one"));
  EXPECT_EQ(service_->state_utime(), 1000000);
  send_state(state_bytes(1010000, state_));
  EXPECT_FALSE(warned("rejected state"));
  EXPECT_EQ(service_->state_utime(), 1010000);
  send_state(state_bytes(1020000, state_));
  EXPECT_EQ(service_->state_utime(), 1020000);
  // A vehicle clock that really restarted (three consistent states, earlier) is followed.
  send_state(state_bytes(5000, state_));
  EXPECT_TRUE(warned("stale or out of order"));
  send_state(state_bytes(15000, state_));
  EXPECT_TRUE(warned("stale or out of order"));
  EXPECT_EQ(service_->state_utime(), 1020000);
  send_state(state_bytes(25000, state_));
  EXPECT_TRUE(warned("following it"));
  EXPECT_EQ(service_->state_utime(), 25000);
  send_state(state_bytes(35000, state_));
  EXPECT_EQ(service_->state_utime(), 35000);
}

// Traffic timed an hour ahead (a wrong clock, or hostile) is refused: held, it would stand
// for vehicle 1 for that hour, its real traffic refused as older. Within the skew tolerated
// (max_traffic_ahead) it is taken, and the real traffic after it too. Traffic under this
// vehicle's own id is ignored.
TEST_F(BadInput, TrafficFromTheFutureIsRefusedNotLatched) {
  daemon::ServiceOptions options = daemon::lockstep_options(daemon::ServiceOptions{});
  options.vehicle_id = 2;
  options.horizon.max_neighbours = 7;
  daemon::ServiceOutput output;
  output.log = [this](int level, const char* text) {
    if (level <= 1) warnings_.push_back(text);
  };
  service_ = std::make_unique<daemon::PlannerService>(options, *shared_, output);
  planner::Trajectory hover(2);
  hover.N = 2;
  hover.h = 1.5;
  for (auto& knot : hover.knots) {
    knot.p = state_.p + Vector3(20.0, 0.0, 0.0);
    knot.u = Vector2(vehicle_.m * vehicle_.g, 0.0);
  }
  traffic_t message;
  messages::reserve(message);
  std::int64_t sequence = 0;
  auto send_traffic = [&](std::int64_t utime, int id = 1) {
    ASSERT_TRUE(messages::to_traffic(vehicle_, hover, id, 1, ++sequence, utime, utime,
                                     traffic_t::STATE_FLYING, message));
    const auto bytes = encode(message);
    service_->on_traffic(bytes.data(), static_cast<int>(bytes.size()));
  };
  send_traffic(1000000);  // before any state: nothing to time it by
  EXPECT_TRUE(warned("no vehicle state yet"));
  EXPECT_EQ(service_->planner().neighbours().find(1), nullptr);
  fly_to(1000000);
  send_traffic(1000000 + 3600000000LL);
  EXPECT_TRUE(warned("sent ahead of this vehicle's clock"));
  EXPECT_EQ(service_->planner().neighbours().find(1), nullptr);
  send_traffic(1000000);
  ASSERT_NE(service_->planner().neighbours().find(1), nullptr);
  EXPECT_DOUBLE_EQ(service_->planner().neighbours().find(1)->sent, 1.0);
  send_traffic(1025000);  // 25 ms ahead: within the skew and the states' resolution
  EXPECT_EQ(service_->clock_ahead(), 0);
  EXPECT_FALSE(warned("the clocks differ"));
  send_traffic(1800000);  // 0.8 s ahead: taken, a clock skew beyond the tolerated measured
  EXPECT_DOUBLE_EQ(service_->planner().neighbours().find(1)->sent, 1.8);
  EXPECT_EQ(service_->clock_ahead(), 1);
  EXPECT_TRUE(
      warned("timed 800 ms ahead of this vehicle's clock: the clocks differ by more "
             "than the 10 ms"));
  // Traffic claiming this vehicle's own id is not a neighbour (its own echo, or hostile).
  send_traffic(1000000, 2);
  EXPECT_EQ(service_->planner().neighbours().find(2), nullptr);
  EXPECT_EQ(service_->planner().neighbours().size(), 1);
}

TEST_F(BadInput, GoalsInsideTheTerrainOutsideTheMapOrNotFiniteAreRejected) {
  fly_to(1000000);
  const std::int64_t held = service_->goal_id();
  send_goal(goal(60.0, 0.0, -2.0));  // below the canyon floor
  EXPECT_TRUE(warned("inside the terrain"));
  send_goal(goal(60.0, 24.5, 10.0));  // inside the canyon wall
  EXPECT_TRUE(warned("inside the terrain"));
  send_goal(goal(500.0, 0.0, 3.0));
  EXPECT_TRUE(warned("outside the map"));
  send_goal(goal(NAN, 0.0, 3.0));
  EXPECT_TRUE(warned("NaN or inf"));
  goal_t timed = goal(10.0, 6.0, 3.0);
  timed.has_arrival_time = true;
  timed.arrival_time = -1.0;
  send_goal(timed);
  EXPECT_TRUE(warned("arrival time"));
  EXPECT_EQ(service_->goal_id(), held);
  // A good goal is taken.
  send_goal(goal(10.0, 6.0, 3.0));
  service_->cycle(1050000);
  EXPECT_EQ(service_->goal_id(), 9);
  EXPECT_EQ(plans_.back().status, plan_t::STATUS_OK);
  EXPECT_EQ(statuses_.back().goal_id, 9);
}

TEST_F(BadInput, MapUpdatesThatLieOrAreNotOctoMapsAreRejected) {
  fly_to(1000000);
  map_update_t update{};
  update.utime = 1;
  update.map_id = 3;
  update.data = {1, 2, 3, 4, 5, 6, 7, 8};
  update.size = static_cast<int>(update.data.size());
  auto bytes = encode(update);
  service_->on_map(bytes.data(), static_cast<int>(bytes.size()));
  EXPECT_TRUE(warned("not a binary OctoMap"));
  bytes[25] = 0x40;  // the size field (bytes 24..27) now claims far more than was sent
  service_->on_map(bytes.data(), static_cast<int>(bytes.size()));
  EXPECT_TRUE(warned("size field"));
  // A valid header over 256 KB of inner nodes once exhausted the stack in octomap's
  // recursive reader; deep, truncated, padded and miscounted trees are all refused.
  auto send_blob = [&](const std::string& header, const std::vector<std::uint8_t>& tree) {
    update.data.assign(header.begin(), header.end());
    update.data.insert(update.data.end(), tree.begin(), tree.end());
    update.size = static_cast<int>(update.data.size());
    const auto message = encode(update);
    service_->on_map(message.data(), static_cast<int>(message.size()));
  };
  const std::string header = "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.5\ndata\n";
  send_blob(header, std::vector<std::uint8_t>(256 * 1024, 0xFF));
  EXPECT_TRUE(warned("deeper than the 16 levels"));
  send_blob(header, {0x55});  // half a node
  EXPECT_TRUE(warned("truncated"));
  send_blob(header, {0x55, 0x55, 0x00});  // a root with 8 occupied leaves, one byte more
  EXPECT_TRUE(warned("bytes after its tree"));
  send_blob("# Octomap OcTree binary file\nid OcTree\nsize 5\nres 0.5\ndata\n", {0x55, 0x55});
  EXPECT_TRUE(warned("9 nodes, its header says 5"));
  send_blob("# Octomap OcTree binary file\nid ColorOcTree\nsize 9\nres 0.5\ndata\n", {0x55, 0x55});
  EXPECT_TRUE(warned("unsupported type"));
  EXPECT_EQ(messages::check_octomap_binary(update.data).empty(), false);
  update.data.assign(header.begin(), header.end());
  update.data.insert(update.data.end(), {0x55, 0x55});
  EXPECT_EQ(messages::check_octomap_binary(update.data), "");  // well formed: 9 nodes
  // The planner is unaffected.
  fly_to(1050000);
  EXPECT_EQ(plans_.back().status, plan_t::STATUS_OK);
}

TEST_F(BadInput, AStateFarFromThePlanReplansFromTheFullPlan) {
  fly_to(1000000);
  send_goal(goal(10.0, 6.0, 3.0));
  fly_to(1050000);
  fly_to(1100000);
  ContinuousState pushed = state_;  // a gust moved the vehicle 3 m
  pushed.p += Vector3(0.0, 0.0, 3.0);
  send_state(state_bytes(1150000, pushed));
  service_->cycle(1150000);
  bool far = false;
  for (const std::string& w : warnings_)
    far = far || w.find("far from the plan") != std::string::npos;
  EXPECT_TRUE(far);
  EXPECT_EQ(plans_.back().status, plan_t::STATUS_OK)
      << reinterpret_cast<const char*>(statuses_.back().text);
  // The new plan starts at the measured (pushed) state.
  EXPECT_NEAR(plans_.back().knots[0].p[2], pushed.p.z(), 0.05);
}

TEST(BadPlans, LengthsAboveTheMaximumOrDisagreeingWithNAreRejected) {
  // What dmoc-sim receives: plans whose n lies about the knots sent, or exceeds MAX_KNOTS.
  planner::Trajectory x(3);
  x.N = 3;
  x.h = 0.1;
  plan_t plan;
  messages::to_plan(x, 1, 1, 1, 0, plan);
  auto bytes = encode(plan);
  messages::Check reason;
  plan_t decoded;
  ASSERT_TRUE(messages::decode(bytes.data(), static_cast<int>(bytes.size()), decoded, reason));
  bytes[35] = 9;  // n = 9 with 4 knots sent
  EXPECT_FALSE(messages::decode(bytes.data(), static_cast<int>(bytes.size()), decoded, reason));
  bytes[34] = 1;  // n = 265 > MAX_KNOTS
  EXPECT_FALSE(messages::decode(bytes.data(), static_cast<int>(bytes.size()), decoded, reason));
  decoded.n = 300;
  EXPECT_NE(messages::check(decoded).find("outside"), std::string::npos);
}

}  // namespace

namespace {

TEST(MapUpdate, ANewMapIsLoadedAndTheFullPlanRedoneAroundItsObstacle) {
  using namespace dmoc;
  config::Scenario scenario;  // its own copy: the update replaces the map and the field
  ASSERT_TRUE(
      config::load_scenario(kScenario, scenario, config::LoadOptions{DMOC_TEST_MAP_CACHE}).ok);
  std::vector<std::string> logs;
  std::vector<planner_status_t> statuses;
  std::vector<plan_t> plans;
  daemon::ServiceOutput output;
  output.plan = [&](const plan_t& p) { plans.push_back(p); };
  output.status = [&](const planner_status_t& s) { statuses.push_back(s); };
  output.log = [&](int, const char* text) { logs.push_back(text); };
  daemon::PlannerService service(daemon::lockstep_options(daemon::ServiceOptions{}), scenario,
                                 output);
  ContinuousState state;
  state.p = scenario.problem.boundary.p_initial;
  auto send_state = [&](std::int64_t utime) {
    vehicle_state_t message;
    ControlInput hover;
    hover.u = Vector2(scenario.problem.vehicle.m * scenario.problem.vehicle.g, 0.0);
    messages::from_state(state, hover, utime, message);
    const auto bytes = encode(message);
    service.on_state(bytes.data(), static_cast<int>(bytes.size()));
  };
  send_state(1000000);
  service.cycle(1000000);
  goal_t goal{};
  goal.utime = 1000000;
  goal.goal_id = 2;
  goal.p[0] = 20.0;
  goal.p[1] = 10.0;
  goal.p[2] = 3.0;
  auto bytes = encode(goal);
  service.on_goal(bytes.data(), static_cast<int>(bytes.size()));
  send_state(1050000);
  service.cycle(1050000);
  ASSERT_EQ(plans.back().status, plan_t::STATUS_OK);
  const plan_t before = plans.back();

  // The same terrain plus a pillar across the planned route at x = 10.
  octomap::OcTree tree(*scenario.map);
  for (double x = 9.0; x <= 11.0; x += 0.25)
    for (double y = 3.0; y <= 9.0; y += 0.25)
      for (double z = -1.0; z <= 12.0; z += 0.25)
        tree.updateNode(octomap::point3d(x, y, z), true);
  tree.updateInnerOccupancy();
  std::ostringstream blob;
  ASSERT_TRUE(tree.writeBinary(blob));
  const std::string data = blob.str();
  map_update_t update{};
  update.utime = 1060000;
  update.map_id = 7;
  update.data.assign(data.begin(), data.end());
  update.size = static_cast<int>(update.data.size());
  bytes = encode(update);
  service.on_map(bytes.data(), static_cast<int>(bytes.size()));
  EXPECT_NE(logs.back().find("map 7 loaded"), std::string::npos) << logs.back();
  send_state(1100000);
  service.cycle(1100000);
  EXPECT_EQ(statuses.back().kind, std::int8_t{planner_status_t::KIND_FULL});
  EXPECT_EQ(statuses.back().allocations, -1);  // not counted: a full plan, not a window
  ASSERT_EQ(plans.back().status, plan_t::STATUS_OK)
      << reinterpret_cast<const char*>(statuses.back().text);
  planner::Trajectory x(plan_t::MAX_KNOTS);
  ASSERT_TRUE(messages::to_trajectory(plans.back(), x));
  const planner::ExactCheckResult exact = planner::check_plan(
      x, scenario.problem.vehicle.body, *scenario.map, scenario.problem.terrain.safety_distance);
  RecordProperty("clearance_with_pillar_m", std::to_string(exact.min_clearance));
  planner::Trajectory old_route(plan_t::MAX_KNOTS);
  ASSERT_TRUE(messages::to_trajectory(before, old_route));
  EXPECT_FALSE(planner::check_plan(old_route, scenario.problem.vehicle.body, *scenario.map,
                                   scenario.problem.terrain.safety_distance)
                   .ok);  // the old route runs into the pillar
  EXPECT_TRUE(exact.ok) << exact.min_clearance;
  EXPECT_EQ(scenario.map->size(), tree.size());  // the service flies the new map
}

}  // namespace

namespace {

TEST_F(BadInput, AppliedControlsOutsideTheBoundsAreRejected) {
  fly_to(1000000);
  vehicle_state_t message;
  ControlInput applied;
  applied.u = Vector2(vehicle_.m * vehicle_.g, 0.0);
  applied.alpha = Vector2(0.0, 3.0);  // alpha_r far past its 0.5 rad bound
  messages::from_state(state_, applied, 1010000, message);
  send_state(encode(message));
  EXPECT_TRUE(warned("applied alpha_r"));
  applied.alpha.setZero();
  applied.u.x() = 1e6;
  messages::from_state(state_, applied, 1010000, message);
  send_state(encode(message));
  EXPECT_TRUE(warned("applied u_c"));
  // Within the bounds (plus the margin) they are taken.
  applied.u.x() = vehicle_.bounds.u_c_max;
  messages::from_state(state_, applied, 1010000, message);
  send_state(encode(message));
  EXPECT_FALSE(warned("rejected state"));
  message.mode = 9;  // no such mode
  message.utime = 1020000;
  send_state(encode(message));
  EXPECT_TRUE(warned("unknown mode"));
}

TEST_F(BadInput, AGoalSentAgainIsTheSameGoalNotANewPlan) {
  fly_to(1000000);
  send_goal(goal(60.0, 0.0, 3.0));
  fly_to(1050000);  // the goal's full plan
  ASSERT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
  ASSERT_EQ(statuses_.back().goal_id, 9);
  fly_to(1100000);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_WINDOW});
  // The same goal again (a client resending until acknowledged): windows go on.
  send_goal(goal(60.0, 0.0, 3.0));
  fly_to(1150000);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_WINDOW});
  // The same id with another position is a changed goal: a new full plan.
  send_goal(goal(61.0, 0.0, 3.0));
  fly_to(1200000);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
}

TEST_F(BadInput, AGoalAboveTheCeilingIsRefused) {
  fly_to(1000000);
  const std::int64_t held = service_->goal_id();
  send_goal(goal(60.0, 0.0, 19.0));  // the canyon's ceiling is 18 m; the map goes to 22 m
  EXPECT_TRUE(warned("above the scenario's ceiling or outside its corridor"));
  EXPECT_EQ(service_->goal_id(), held);
}

TEST_F(BadInput, AnArrivalTimeFromAGoalFarFromTheVehiclesClockIsRefused) {
  fly_to(1000000);
  goal_t flown = goal(20.0, 4.0, 3.0);
  flown.goal_id = 3;
  send_goal(flown);
  fly_to(1050000);
  ASSERT_EQ(service_->goal_id(), 3);
  const std::size_t plans = plans_.size();
  goal_t timed = goal(10.0, 6.0, 3.0);
  timed.goal_id = 4;
  timed.utime = 1050000 + 3600000000ll;  // an hour ahead of the vehicle
  timed.has_arrival_time = true;
  timed.arrival_time = 10.0;
  send_goal(timed);
  EXPECT_TRUE(warned("utime is"));
  // Refused on arrival, it changes nothing: goal 3 is still flown, by window replans.
  fly_to(1100000);
  EXPECT_EQ(service_->goal_id(), 3);
  EXPECT_EQ(statuses_.back().goal_id, 3);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_WINDOW});
  EXPECT_EQ(plans_.size(), plans + 1);
  EXPECT_EQ(plans_.back().status, plan_t::STATUS_OK);
  // The same goal stamped with the vehicle's clock is flown.
  timed.utime = 1100000;
  timed.goal_id = 10;
  send_goal(timed);
  fly_to(1150000);
  EXPECT_EQ(service_->goal_id(), 10);
  EXPECT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
}

TEST_F(BadInput, RefusedGoalsDoNotRatchetTheHoldAway) {
  fly_to(1000000);  // holds its first position
  const plan_knot_t first_hold = plans_.back().knots[plans_.back().n - 1];
  std::int64_t utime = 1000000;
  for (int i = 0; i < 4; ++i) {
    // A goal no h range can meet, while the vehicle has sagged 0.2 m more each time.
    goal_t impossible = goal(10.0, 6.0, 3.0);
    impossible.goal_id = 20 + i;
    impossible.utime = utime;
    impossible.has_arrival_time = true;
    impossible.arrival_time = 1e4;  // longer than N h_max
    send_goal(impossible);
    state_.p.z() -= 0.2;
    for (int attempt = 0; attempt < 4; ++attempt)
      fly_to(utime += 50000);  // three attempts, then the hold again
    EXPECT_TRUE(warned("refused after 3 attempts"));
    const plan_t& hold = plans_.back();
    ASSERT_EQ(statuses_.back().kind, std::int8_t{planner_status_t::KIND_FULL});
    const plan_knot_t& end = hold.knots[hold.n - 1];
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(end.p[a], first_hold.p[a], 1e-6) << "refusal " << i << ", axis " << a;
  }
}

TEST_F(BadInput, AStaleStateMakesNoPlan) {
  fly_to(1000000);
  const std::size_t plans = plans_.size();
  // Real time: the cycle's clock has run 0.3 s past the last state.
  service_->cycle(1300000);
  EXPECT_EQ(plans_.size(), plans);
  EXPECT_NE(std::string(reinterpret_cast<const char*>(statuses_.back().text)).find("no fresh"),
            std::string::npos);
  // A fresh state: plans again.
  fly_to(1310000);
  EXPECT_EQ(plans_.size(), plans + 1);
}

// A gust or a tracking error can put the vehicle inside d_s. The terrain rows at the fixed
// initial knot are then infeasible, and the exact check fails at the first sample: the
// planner made no plan at all (the fuzzer's finding). It now plans from there: no closer
// to the terrain than the vehicle starts, and d_s regained by a quarter of the plan.
TEST_F(BadInput, AVehicleInsideTheSafetyDistancePlansItsWayBackOut) {
  const config::Scenario& scenario = *shared_;
  const BodyGeometry& body = scenario.problem.vehicle.body;
  const double d_s = scenario.problem.terrain.safety_distance;
  const planner::ExactCheckOptions exact;
  auto clearance = [&](const Matrix3& R, const Vector3& p) {
    return planner::hull_clearance(*scenario.map, body, R, p, exact);
  };
  // Down towards the canyon floor until the hull is 0.2 m from it.
  while (clearance(state_.R, state_.p) > 0.2)
    state_.p.z() -= 0.01;
  const double start = clearance(state_.R, state_.p);
  ASSERT_GT(start, 0.1);
  ASSERT_LT(start, d_s - 0.25);
  // The state stays put, hover controls applied: a vehicle that does not track (one that
  // did would be replanned from its plans, which move away from this state).
  mode_ = vehicle_state_t::MODE_OPEN_LOOP;
  std::int64_t utime = 1000000;
  fly_to(utime);  // the hold: a full plan
  EXPECT_TRUE(warned("inside d_s"));
  send_goal(goal(10.0, 6.0, 3.0));
  for (int cycle = 0; cycle < 6; ++cycle)
    fly_to(utime += 50000);  // the goal's full plan, then windows, from the same state
  ASSERT_EQ(plans_.size(), 7u);
  planner::Trajectory x(plan_t::MAX_KNOTS);
  int windows = 0;
  for (std::size_t i = 0; i < plans_.size(); ++i) {
    SCOPED_TRACE("plan " + std::to_string(i));
    EXPECT_EQ(plans_[i].status, plan_t::STATUS_OK) << statuses_[i].text;
    ASSERT_TRUE(messages::to_trajectory(plans_[i], x));
    windows += statuses_[i].kind == planner_status_t::KIND_WINDOW;
    // Never within half the starting clearance of the terrain, and d_s from a quarter on.
    for (int k = 0; k <= x.N; ++k) {
      const double c = clearance(x.knots[k].R, x.knots[k].p);
      EXPECT_GT(c, 0.5 * start) << "knot " << k;
      if (k >= x.N / 4) {
        EXPECT_GT(c, d_s - 0.01) << "knot " << k << " of " << x.N;
      }
    }
  }
  EXPECT_GE(windows, 4);
}

// A hold begun at speed (a planner restarted while the vehicle brakes on its own) is at
// the point where the vehicle can stop at 4 m/s^2, following the canyon: this state, from
// a restart test run under load, heads for the bend past x = 90, where the straight line
// is cut after 3 m; held there, the plan braked at 2 m g and up to 89 deg of tilt.
TEST_F(BadInput, AHoldBegunAtSpeedStopsAlongTheCanyonWithoutAHardBrake) {
  state_.p = Vector3(84.18, -3.26, 5.93);
  state_.v = Vector3(15.43, -1.14, -0.97);
  mode_ = vehicle_state_t::MODE_HOLDING;
  fly_to(1000000);
  ASSERT_EQ(plans_.size(), 1u);
  EXPECT_EQ(plans_[0].status, plan_t::STATUS_OK) << statuses_[0].text;
  const plan_knot_t& last = plans_[0].knots[plans_[0].n - 1];
  const Vector3 held(last.p[0], last.p[1], last.p[2]);
  RecordProperty("hold_distance_m", std::to_string((held - state_.p).norm()));
  EXPECT_GT((held - state_.p).norm(), 15.0);  // v^2 / 2a = 29.8 m of path
  double max_tilt = 0.0;
  for (int k = 0; k < plans_[0].n; ++k) {
    const Matrix3 R = messages::rotation(plans_[0].knots[k].q);
    max_tilt = std::max(max_tilt, std::acos(std::clamp(R(2, 2), -1.0, 1.0)));
  }
  RecordProperty("max_tilt_deg", std::to_string(max_tilt * 180.0 / M_PI));
  EXPECT_LT(max_tilt, 45.0 * M_PI / 180.0);  // measured 40 deg (89 deg held 3 m ahead)
}

}  // namespace
