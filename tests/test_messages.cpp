// LCM messages: conversions, checks of every received field, decoding that never trusts a
// length, and the simulated vehicle flying a plan. In-process transport is memq://.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/sim/simulator.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using dmoc::testing::solved_a;
using messages::encode;

TEST(Messages, PlanRoundTripKeepsTheTrajectory) {
  const planner::Trajectory x = solved_a(16);
  plan_t plan;
  ASSERT_TRUE(messages::to_plan(x, 100, 7, 1000, plan_t::STATUS_OK, plan));
  EXPECT_EQ(messages::check(plan), "");
  const auto bytes = encode(plan);
  plan_t decoded;
  messages::Check reason;
  ASSERT_TRUE(messages::decode(bytes.data(), static_cast<int>(bytes.size()), decoded, reason))
      << reason;
  EXPECT_EQ(decoded.n, 17);
  for (int k = 0; k < decoded.n; ++k) {
    EXPECT_LT(so3::angle_between(messages::rotation(decoded.knots[k].q), x.knots[k].R), 1e-12);
    EXPECT_EQ(decoded.knots[k].p[0], x.knots[k].p.x());
    EXPECT_EQ(decoded.knots[k].u_c, x.knots[k].u[0]);
  }
  // Controls between knots are linear interpolations.
  const ControlInput c = messages::controls_at(decoded, 2.5 * x.h);
  EXPECT_NEAR(c.u[0], 0.5 * (x.knots[2].u[0] + x.knots[3].u[0]), 1e-12);
}

TEST(Messages, BadFieldsAreRejectedWithAReason) {
  vehicle_state_t state{};
  state.utime = 5;
  state.q[0] = 1.0;
  EXPECT_EQ(messages::check(state), "");
  vehicle_state_t bad = state;
  bad.q[0] = 1.1;
  EXPECT_NE(messages::check(bad).find("not unit"), std::string::npos);
  bad = state;
  bad.p[1] = NAN;
  EXPECT_NE(messages::check(bad).find("NaN or inf"), std::string::npos);
  bad = state;
  bad.utime = 0;
  EXPECT_NE(messages::check(bad).find("utime"), std::string::npos);

  plan_t plan{};
  plan.n = 300;  // above MAX_KNOTS
  EXPECT_NE(messages::check(plan).find("outside [2, 257]"), std::string::npos);
  plan.n = 1;
  EXPECT_NE(messages::check(plan).find("outside"), std::string::npos);
  plan.n = 2;
  EXPECT_NE(messages::check(plan).find("0 knots but n = 2"), std::string::npos);
  plan.knots.resize(2);
  plan.knots[0].q[0] = plan.knots[1].q[0] = 1.0;
  plan.knots[1].t = 0.0;  // not increasing
  EXPECT_NE(messages::check(plan).find("increase"), std::string::npos);

  goal_t goal{};
  goal.utime = 1;
  goal.yaw = INFINITY;
  EXPECT_NE(messages::check(goal).find("NaN or inf"), std::string::npos);
}

TEST(Messages, UndecodableBytesAndLyingLengthsAreRejected) {
  std::vector<std::uint8_t> garbage(300, 0xAB);
  messages::Check reason;
  plan_t plan;
  vehicle_state_t state;
  goal_t goal;
  map_update_t map;
  EXPECT_FALSE(messages::decode(garbage.data(), static_cast<int>(garbage.size()), plan, reason));
  EXPECT_FALSE(messages::decode(garbage.data(), static_cast<int>(garbage.size()), state, reason));
  EXPECT_FALSE(messages::decode(garbage.data(), 3, goal, reason));
  EXPECT_FALSE(messages::decode(nullptr, 0, goal, reason));
  // A map update whose size field claims more than was sent.
  map_update_t update;
  update.utime = 1;
  update.map_id = 2;
  update.size = 4;
  update.data = {1, 2, 3, 4};
  auto bytes = encode(update);
  ASSERT_TRUE(messages::decode(bytes.data(), static_cast<int>(bytes.size()), map, reason))
      << reason;
  bytes[24] = 0x7F;  // size field now huge
  EXPECT_FALSE(messages::decode(bytes.data(), static_cast<int>(bytes.size()), map, reason));
  EXPECT_NE(reason.find("size field"), std::string::npos);
  // A plan truncated in transit.
  planner::Trajectory x = solved_a(8);
  messages::to_plan(x, 1, 1, 1, 0, plan);
  const auto plan_bytes = encode(plan);
  EXPECT_FALSE(
      messages::decode(plan_bytes.data(), static_cast<int>(plan_bytes.size()) - 10, plan, reason));
  // A plan whose n claims more knots than were sent, or more than MAX_KNOTS.
  auto lying = plan_bytes;
  lying[35] = static_cast<std::uint8_t>(lying[35] + 1);  // n is big-endian at bytes 32..35
  EXPECT_FALSE(messages::decode(lying.data(), static_cast<int>(lying.size()), plan, reason));
  EXPECT_NE(reason.find("disagrees"), std::string::npos);
  lying[32] = 0x7F;
  EXPECT_FALSE(messages::decode(lying.data(), static_cast<int>(lying.size()), plan, reason));
  // Decoding into a reserved plan allocates nothing.
  plan_t reserved;
  messages::reserve(reserved);
  const long before = diagnostics::allocation_count();
  EXPECT_TRUE(
      messages::decode(plan_bytes.data(), static_cast<int>(plan_bytes.size()), reserved, reason));
  EXPECT_EQ(diagnostics::allocation_count() - before, 0);
}

TEST(CommandLine, NumbersAreFiniteCommaSeparatedAndCounted) {
  std::vector<double> values{9.0};
  EXPECT_TRUE(process::parse_numbers("1.5,-2,3e2", values, 3, 3));
  EXPECT_EQ(values, (std::vector<double>{1.5, -2.0, 300.0}));
  EXPECT_TRUE(process::parse_numbers("4 5", values, 2, 3));
  EXPECT_EQ(values, (std::vector<double>{4.0, 5.0}));
  EXPECT_TRUE(process::parse_numbers(" 1, 2 ,3 ", values, 3, 4));
  EXPECT_EQ(values.size(), 3u);
  // Each refusal leaves the values as they were.
  const std::vector<double> kept = values;
  for (const char* bad : {"", "1", "1,2,3,4,5", "1,,2", "1,2,", "1,x", "1,2abc", "nan,1", "1e999,2",
                          "inf,0", ",1,2"}) {
    EXPECT_FALSE(process::parse_numbers(bad, values, 2, 4)) << bad;
    EXPECT_EQ(values, kept) << bad;
  }
}

// Parses `arguments` (after the program's name) for a process using every channel.
process::Channels parsed_channels(std::vector<std::string> arguments, int& code) {
  process::Channels channels;
  process::CommandLine command_line("test", "channels");
  command_line.channels(channels, ~0u);
  std::vector<char*> argv{const_cast<char*>("test")};
  for (std::string& a : arguments)
    argv.push_back(a.data());
  code = command_line.parse(static_cast<int>(argv.size()), argv.data());
  return channels;
}

TEST(CommandLine, AVehiclesOwnChannelsCarryItsIdAndTheFleetsAreShared) {
  int code = 0;
  const process::Channels alone = parsed_channels({}, code);
  EXPECT_EQ(code, -1);
  EXPECT_EQ(alone.vehicle, 0);
  EXPECT_EQ(alone.state, "DMOC_STATE");
  EXPECT_EQ(alone.status, "DMOC_PLANNER_STATUS");

  const process::Channels third = parsed_channels({"--vehicle", "3"}, code);
  EXPECT_EQ(code, -1);
  EXPECT_EQ(third.vehicle, 3);
  EXPECT_EQ(third.state, "DMOC_STATE_3");
  EXPECT_EQ(third.goal, "DMOC_GOAL_3");
  EXPECT_EQ(third.plan, "DMOC_PLAN_3");
  EXPECT_EQ(third.status, "DMOC_PLANNER_STATUS_3");
  EXPECT_EQ(third.map, "DMOC_MAP");  // shared by the fleet
  EXPECT_EQ(third.sim_step, "DMOC_SIM_STEP");
  EXPECT_EQ(third.traffic, "DMOC_TRAFFIC");
  // The library's naming is the command line's.
  const process::Channels named = process::vehicle_channels(3);
  EXPECT_EQ(named.plan, third.plan);
  EXPECT_EQ(named.map, third.map);

  // A channel named on the command line is used as given, before or after --vehicle.
  const process::Channels given =
      parsed_channels({"--plan-channel", "MINE", "--vehicle", "2"}, code);
  EXPECT_EQ(code, -1);
  EXPECT_EQ(given.plan, "MINE");
  EXPECT_EQ(given.state, "DMOC_STATE_2");

  for (const char* bad : {"-1", "10000", "two", "1.5"}) {
    parsed_channels({"--vehicle", bad}, code);
    EXPECT_EQ(code, 2) << bad;
  }
}

TEST(Messages, MemqTransportCarriesAPlan) {
  ::lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  struct Receiver {
    int received = 0;
    plan_t plan;
    void handle(const ::lcm::ReceiveBuffer* buffer, const std::string&) {
      messages::Check reason;
      if (messages::decode(buffer->data, static_cast<int>(buffer->data_size), plan, reason))
        ++received;
    }
  } receiver;
  lcm.subscribe(process::channel::plan, &Receiver::handle, &receiver);
  const planner::Trajectory x = solved_a(8);
  plan_t plan;
  messages::to_plan(x, 1, 3, 1, 0, plan);
  lcm.publish(process::channel::plan, &plan);
  lcm.publish(process::channel::plan, "junk", 4);  // undecodable bytes on the same channel
  lcm.handleTimeout(100);
  lcm.handleTimeout(100);
  EXPECT_EQ(receiver.received, 1);
  EXPECT_EQ(receiver.plan.plan_id, 3);
}

TEST(Simulator, HoversWithoutAPlanAndFliesASmoothPlanToSecondOrder) {
  HelicopterParameters vehicle;
  sim::SimulatorOptions options;  // no wind, no mismatch; the plan's controls as they are
  options.control = sim::VehicleControl::open_loop;
  ContinuousState initial;
  sim::Simulator hover(vehicle, options, initial, 1000000);
  for (int i = 0; i < 2000; ++i)
    ASSERT_TRUE(hover.step());
  EXPECT_TRUE(hover.hovering());
  EXPECT_LT(hover.state().p.norm(), 1e-9);  // hover thrust balances gravity exactly
  EXPECT_EQ(hover.utime(), 1000000 + 2000000);

  // A plan of smooth controls that start from hover (so the average-velocity boundary
  // condition at rest loses no impulse), flown by the continuous model: it reproduces the
  // discrete plan to second order in h.
  const double h = 0.02;
  const int N = 100;
  std::vector<Knot> knots(N + 1);
  std::vector<Vector3> Omega(N, Vector3::Zero());
  for (int k = 0; k <= N; ++k) {
    const double t = k * h, ramp = std::pow(std::sin(std::min(t, 1.0) * M_PI / 2), 2);
    knots[k].u = Vector2(9.8 * (1.0 + 0.1 * ramp), 0.05 * ramp * std::sin(t));
    knots[k].alpha = Vector2(0.02 * ramp * std::sin(2 * t), 0.015 * ramp * std::cos(1.5 * t));
  }
  ASSERT_EQ(simulate<Cayley>(vehicle, knots, Omega, h), Status::ok);
  planner::Trajectory x(N);
  x.N = N;
  x.h = h;
  for (int k = 0; k <= N; ++k)
    x.knots[k] = knots[k];
  for (int k = 0; k < N; ++k)
    x.Omega[k] = Omega[k];
  plan_t plan;
  messages::to_plan(x, 1, 1, 1000000, 0, plan);
  sim::Simulator flight(vehicle, options, initial, 1000000);
  flight.set_plan(plan);
  const int steps = static_cast<int>(std::lround(x.duration() / options.dt));
  for (int i = 0; i < steps; ++i)
    ASSERT_TRUE(flight.step());
  EXPECT_FALSE(flight.hovering());
  const double error = (flight.state().p - x.knots[N].p).norm();
  RecordProperty("open_loop_error_m", std::to_string(error));
  EXPECT_GT((x.knots[N].p - x.knots[0].p).norm(), 0.5);  // it did fly somewhere
  EXPECT_LT(error, 0.01);
}

TEST(Simulator, WindAndMismatchPerturbTheFlight) {
  HelicopterParameters vehicle;
  sim::SimulatorOptions options;
  options.control = sim::VehicleControl::open_loop;  // the wind and mass as they act
  options.wind.steady = Vector3(2.0, 0.0, 0.0);
  options.wind.drag = 0.5;
  options.mass_scale = 1.1;
  ContinuousState initial;
  sim::Simulator s(vehicle, options, initial, 1);
  for (int i = 0; i < 1000; ++i)
    ASSERT_TRUE(s.step());
  EXPECT_GT(s.state().p.x(), 0.1);   // pushed downwind
  EXPECT_LT(s.state().p.z(), -0.1);  // heavier than the planner thinks: sinks at "hover"
}

}  // namespace
