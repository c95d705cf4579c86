// Playback of the recorded lockstep canyon flight (tests/data, made by tools/dmoc record).
// 1: the recorded states and goals are fed to the planner service in log order; every
//    plan it makes matches the recorded one to 1e-9 relative, satisfies the discrete
//    dynamics, passes the exact clearance check and continues the previous plan.
// 2: the flown path is clear of the terrain and arrives.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/core/discrete_dynamics.hpp"
#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;

const std::string kLog = std::string(DMOC_SOURCE_DIR) + "/tests/data/canyon_lockstep.lcmlog";
const std::string kScenario = std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml";

// Owns copies of the event data (LogFile reuses its buffer).
struct OwnedEvent {
  std::string channel;
  std::vector<std::uint8_t> data;
};

std::vector<OwnedEvent> read_log(const std::string& path) {
  std::vector<OwnedEvent> events;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  if (!log.good()) return events;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    const auto* bytes = static_cast<const std::uint8_t*>(event->data);
    events.push_back({event->channel, std::vector<std::uint8_t>(bytes, bytes + event->datalen)});
  }
  return events;
}

template <class Message>
Message decode_or_fail(const OwnedEvent& event) {
  Message message;
  messages::Check reason;
  EXPECT_TRUE(
      messages::decode(event.data.data(), static_cast<int>(event.data.size()), message, reason))
      << event.channel << ": " << reason;
  return message;
}

std::string text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

double relative_difference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::abs(b));
}

// Largest relative difference over every number of two plans.
double plan_difference(const plan_t& a, const plan_t& b) {
  if (a.n != b.n || a.start_utime != b.start_utime || a.status != b.status) return INFINITY;
  double worst = 0.0;
  for (int k = 0; k < a.n; ++k) {
    const plan_knot_t &x = a.knots[k], &y = b.knots[k];
    worst = std::max(worst, relative_difference(x.t, y.t));
    for (int i = 0; i < 4; ++i)
      worst = std::max(worst, relative_difference(x.q[i], y.q[i]));
    if (k == 0)
      for (int i = 0; i < 3; ++i)
        worst = std::max(worst, relative_difference(a.external_force[i], b.external_force[i]));
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, relative_difference(x.p[i], y.p[i]));
      worst = std::max(worst, relative_difference(x.Omega[i], y.Omega[i]));
    }
    worst = std::max(
        {worst, relative_difference(x.u_c, y.u_c), relative_difference(x.u_psi, y.u_psi),
         relative_difference(x.alpha_p, y.alpha_p), relative_difference(x.alpha_r, y.alpha_r)});
  }
  return worst;
}

class Playback : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    events_ = new std::vector<OwnedEvent>(read_log(kLog));
    scenario_ = new config::Scenario;
    const config::LoadResult loaded =
        config::load_scenario(kScenario, *scenario_, config::LoadOptions{DMOC_TEST_MAP_CACHE});
    ASSERT_TRUE(loaded.ok) << loaded.error;
  }
  static void TearDownTestSuite() {
    delete events_;
    delete scenario_;
  }
  static std::vector<OwnedEvent>* events_;
  static config::Scenario* scenario_;
};
std::vector<OwnedEvent>* Playback::events_ = nullptr;
config::Scenario* Playback::scenario_ = nullptr;

TEST_F(Playback, RecomputedPlansMatchTheRecordingAndAreValid) {
  std::vector<plan_t> recorded, recomputed;
  for (const OwnedEvent& e : *events_)
    if (e.channel == process::channel::plan) recorded.push_back(decode_or_fail<plan_t>(e));
  ASSERT_GE(recorded.size(), 200u);

  // The recording holds every state the planner saw (lockstep: one per 10 ms); one the
  // logger dropped would make the replay see another flight.
  std::int64_t previous_state = 0;
  for (const OwnedEvent& e : *events_) {
    if (e.channel != process::channel::state) continue;
    const vehicle_state_t state = decode_or_fail<vehicle_state_t>(e);
    if (previous_state != 0) {
      ASSERT_EQ(state.utime - previous_state, 10000) << "a state is missing: re-record the log";
    }
    previous_state = state.utime;
  }

  daemon::ServiceOutput output;
  output.plan = [&](const plan_t& plan) { recomputed.push_back(plan); };
  daemon::PlannerService planner(daemon::lockstep_options(daemon::ServiceOptions{}), *scenario_,
                                 output);
  for (const OwnedEvent& e : *events_) {
    const int size = static_cast<int>(e.data.size());
    if (e.channel == process::channel::state) {
      planner.on_state(e.data.data(), size);
      planner.cycle_on_state_time();
    } else if (e.channel == process::channel::goal) {
      planner.on_goal(e.data.data(), size);
    } else if (e.channel == process::channel::map) {
      planner.on_map(e.data.data(), size);
    }
  }
  // Every recorded plan is recomputed; the planner may have published one more as the
  // flight was stopped, after the logger had stopped recording.
  ASSERT_GE(recomputed.size(), recorded.size());
  ASSERT_LE(recomputed.size(), recorded.size() + 1);

  const planner::ProblemDefinition& P = scenario_->problem;
  planner::Trajectory x(plan_t::MAX_KNOTS);
  double worst_match = 0.0, worst_residual = 0.0, worst_control_jump = 0.0;
  double worst_position_jump = 0.0, lowest_clearance = INFINITY;
  int new_plans = 0;
  planner::ExactCheckOptions check;
  check.substeps = 2;
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    worst_match = std::max(worst_match, plan_difference(recomputed[i], recorded[i]));
    const plan_t& plan = recorded[i];
    ASSERT_EQ(messages::check(plan), "");
    ASSERT_TRUE(messages::to_trajectory(plan, x));
    if (plan.status != plan_t::STATUS_OK) continue;
    ++new_plans;
    // With the plan's disturbance estimate in the model.
    worst_residual = std::max(worst_residual, messages::plan_dynamics_residual(P.vehicle, plan, x));
    const planner::ExactCheckResult exact =
        planner::check_plan(x, P.vehicle.body, *scenario_->map, P.terrain.safety_distance, check);
    EXPECT_TRUE(exact.ok) << "plan " << plan.plan_id << ": clearance " << exact.min_clearance;
    lowest_clearance = std::min(lowest_clearance, exact.min_clearance);
    if (i == 0) continue;
    // Continuity: the plan starts where the previous one had the vehicle, with the
    // controls it was applying (held exactly).
    const plan_t& previous = recorded[i - 1];
    const double t = 1e-6 * static_cast<double>(plan.start_utime - previous.start_utime);
    const ControlInput applied = messages::controls_at(previous, t);
    const double jump = std::max({std::abs(plan.knots[0].u_c - applied.u[0]),
                                  std::abs(plan.knots[0].u_psi - applied.u[1]),
                                  std::abs(plan.knots[0].alpha_p - applied.alpha[0]),
                                  std::abs(plan.knots[0].alpha_r - applied.alpha[1])});
    if (plan.n == previous.n) worst_control_jump = std::max(worst_control_jump, jump);
    planner::Trajectory before(plan_t::MAX_KNOTS);
    ASSERT_TRUE(messages::to_trajectory(previous, before));
    const Vector3 p0(plan.knots[0].p[0], plan.knots[0].p[1], plan.knots[0].p[2]);
    worst_position_jump = std::max(worst_position_jump, (p0 - planner::sample(before, t).p).norm());
  }
  RecordProperty("plans", static_cast<int>(recorded.size()));
  RecordProperty("new_plans", new_plans);
  RecordProperty("worst_relative_difference", text(worst_match));
  RecordProperty("worst_dynamics_residual", text(worst_residual));
  RecordProperty("worst_control_jump", text(worst_control_jump));
  RecordProperty("worst_position_jump_m", text(worst_position_jump));
  RecordProperty("lowest_exact_clearance_m", text(lowest_clearance));
  EXPECT_LE(worst_match, 1e-9);
  EXPECT_LE(worst_residual, 1e-6);
  EXPECT_LE(worst_control_jump, 1e-9);  // measured 1.3e-12
  EXPECT_LT(worst_position_jump, 0.2);
  EXPECT_GE(lowest_clearance, P.terrain.safety_distance - 1e-9);
  EXPECT_GE(new_plans, static_cast<int>(recorded.size()) * 9 / 10);
}

TEST_F(Playback, FlownPathIsClearAndArrives) {
  std::vector<vehicle_state_t> states;
  std::vector<goal_t> goals;
  for (const OwnedEvent& e : *events_) {
    if (e.channel == process::channel::state) states.push_back(decode_or_fail<vehicle_state_t>(e));
    if (e.channel == process::channel::goal) goals.push_back(decode_or_fail<goal_t>(e));
  }
  ASSERT_EQ(goals.size(), 1u);
  ASSERT_GE(states.size(), 1000u);
  const Vector3 goal(goals[0].p[0], goals[0].p[1], goals[0].p[2]);
  const planner::ProblemDefinition& P = scenario_->problem;
  planner::ExactCheckOptions check;
  double lowest = INFINITY, arrival = -1.0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const vehicle_state_t& s = states[i];
    const Vector3 p(s.p[0], s.p[1], s.p[2]), v(s.velocity[0], s.velocity[1], s.velocity[2]);
    if (i % 5 == 0)
      lowest = std::min(lowest, planner::hull_clearance(*scenario_->map, P.vehicle.body,
                                                        messages::rotation(s.q), p, check));
    if (arrival < 0.0 && s.utime > goals[0].utime && (p - goal).norm() < 0.5 && v.norm() < 0.3)
      arrival = 1e-6 * static_cast<double>(s.utime - goals[0].utime);
  }
  const vehicle_state_t& last = states.back();
  const double final_error = (Vector3(last.p[0], last.p[1], last.p[2]) - goal).norm();
  RecordProperty("flown_min_clearance_m", text(lowest));
  RecordProperty("arrival_time_s", text(arrival));
  RecordProperty("final_error_m", text(final_error));
  EXPECT_GE(lowest, P.terrain.safety_distance - 0.05);  // measured 0.53 m with d_s = 0.5 m
  EXPECT_GT(arrival, 0.0);
  EXPECT_LT(arrival, 20.0);
  EXPECT_LT(final_error, 0.5);
}

}  // namespace
