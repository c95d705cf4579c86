// The fleet's traffic: a flown plan as a neighbour sees it (traffic_t), decoded strictly,
// and the fixed-capacity set of neighbours' plans a planner keeps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "dmoc/core/so3.hpp"
#include "dmoc/diagnostics/allocation_counter.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using dmoc::testing::solved_a;
using messages::encode;

HelicopterParameters boxed_vehicle() {
  HelicopterParameters vehicle;
  int i = 0;
  for (double x : {-0.6, 0.4})
    for (double y : {-0.2, 0.2})
      for (double z : {-0.15, 0.15})
        vehicle.body.hull_vertices[i++] = Vector3(x, y, z);
  vehicle.body.hull_vertex_count = i;
  return vehicle;
}

traffic_t traffic_of(const planner::Trajectory& x, const HelicopterParameters& vehicle) {
  traffic_t m;
  EXPECT_TRUE(
      messages::to_traffic(vehicle, x, 3, 11, 5, 2'000'000, 2'500'000, traffic_t::STATE_FLYING, m));
  return m;
}

traffic_t decoded(const std::vector<std::uint8_t>& bytes, messages::Check& reason, bool& ok) {
  traffic_t m;
  ok = messages::decode(bytes.data(), static_cast<int>(bytes.size()), m, reason);
  return m;
}

TEST(Traffic, AWindowTravelsKnotForKnotAndItsNeighbourSeesThePlan) {
  const HelicopterParameters vehicle = boxed_vehicle();
  const planner::Trajectory x = solved_a(40);  // a window's 40 segments: every knot sent
  const traffic_t m = traffic_of(x, vehicle);
  EXPECT_EQ(m.n, 41);
  EXPECT_NEAR(m.dt, x.h, 1e-6);
  EXPECT_EQ(messages::check(m), "");
  const auto bytes = encode(m);
  // One datagram: the fixed fields, 12 bytes a vertex, 32 a sample; at most 1,748 bytes.
  EXPECT_EQ(bytes.size(), 52u + 12u * 8u + 32u * 41u);
  EXPECT_LE(52 + 12 * traffic_t::MAX_HULL + 32 * traffic_t::MAX_SAMPLES, 1748);

  messages::Check reason;
  bool ok = false;
  const traffic_t back = decoded(bytes, reason, ok);
  ASSERT_TRUE(ok) << reason;
  ASSERT_EQ(messages::check(back), "");
  planner::NeighbourPlan plan;
  messages::to_neighbour(back, 1'000'000, plan);  // the planner's clock: 1 s after utime 0
  EXPECT_EQ(plan.vehicle_id, 3);
  EXPECT_EQ(plan.sequence, 5);
  EXPECT_NEAR(plan.sent, 1.0, 1e-12);
  EXPECT_NEAR(plan.start, 1.5, 1e-12);
  EXPECT_NEAR(plan.radius(), std::sqrt(0.36 + 0.04 + 0.0225), 1e-6);
  // At the knots, floats (1e-6 relative) and 16-bit quaternions (3e-5); between them,
  // cubic Hermite on the sent velocities against the plan's own sampling.
  double knot_error = 0.0, between_error = 0.0, attitude_error = 0.0, curvature = 0.0;
  for (int k = 1; k < x.N; ++k)
    curvature =
        std::max(curvature, (x.knots[k + 1].p - 2.0 * x.knots[k].p + x.knots[k - 1].p).norm());
  for (int k = 0; k <= x.N; ++k) {
    const double t = k * x.h;
    knot_error = std::max(knot_error, (plan.position(1.5 + t) - x.knots[k].p).norm());
    attitude_error =
        std::max(attitude_error, so3::angle_between(plan.attitude(1.5 + t), x.knots[k].R));
    if (k < x.N) {
      const double mid = t + 0.5 * x.h;
      between_error =
          std::max(between_error, (plan.position(1.5 + mid) - planner::sample(x, mid).p).norm());
    }
  }
  EXPECT_LT(knot_error, 1e-4);
  EXPECT_LT(attitude_error, 1e-4);
  // Two cubic interpolants through the same knots differ at midpoints by a fraction of
  // the path's second difference there (O(h^2 |a|)).
  EXPECT_LT(between_error, 0.25 * curvature) << curvature;
  // Held beyond the ends.
  EXPECT_LT((plan.position(0.0) - x.knots[0].p).norm(), 1e-4);
  EXPECT_LT((plan.position(99.0) - x.knots[x.N].p).norm(), 1e-4);
}

TEST(Traffic, ALongPlanIsResampledEvenlyOntoTheMaximum) {
  const HelicopterParameters vehicle = boxed_vehicle();
  const planner::Trajectory x = solved_a(64);
  const traffic_t m = traffic_of(x, vehicle);
  EXPECT_EQ(m.n, traffic_t::MAX_SAMPLES);
  EXPECT_NEAR(m.dt, x.duration() / 40.0, 1e-6);
  planner::NeighbourPlan plan;
  messages::to_neighbour(m, 2'500'000, plan);
  for (int k = 0; k < 41; ++k) {
    const double t = k * plan.dt;
    EXPECT_LT((plan.position(t) - planner::sample(x, t).p).norm(), 1e-4) << k;
  }
}

TEST(Traffic, TheDecoderRefusesCountsThatDisagreeWithTheBytes) {
  const traffic_t m = traffic_of(solved_a(16), boxed_vehicle());
  const auto good = encode(m);
  messages::Check reason;
  bool ok = true;
  decoded(std::vector<std::uint8_t>(good.begin(), good.begin() + 40), reason, ok);
  EXPECT_FALSE(ok);
  EXPECT_EQ(reason, "truncated message");
  auto bad = good;
  bad.pop_back();
  decoded(bad, reason, ok);
  EXPECT_FALSE(ok);
  EXPECT_NE(reason.find("disagree"), std::string::npos) << reason;
  for (const std::uint8_t hull_count : {0, 33, 0x80, 9}) {  // 9: one more than sent
    bad = good;
    bad[49] = hull_count;
    decoded(bad, reason, ok);
    EXPECT_FALSE(ok) << int(hull_count);
  }
  for (const std::uint16_t n : {0, 1, 42, 0x7fff, 0x8000, 18}) {
    bad = good;
    bad[50] = static_cast<std::uint8_t>(n >> 8);
    bad[51] = static_cast<std::uint8_t>(n & 0xff);
    decoded(bad, reason, ok);
    EXPECT_FALSE(ok) << n;
  }
  bad = good;
  bad[0] ^= 0x01;  // the type's hash
  decoded(bad, reason, ok);
  EXPECT_FALSE(ok);
}

TEST(Traffic, TheCheckRefusesEveryImpossibleField) {
  const traffic_t good = traffic_of(solved_a(16), boxed_vehicle());
  ASSERT_EQ(messages::check(good), "");
  const float nan = std::nanf("");
  const struct {
    const char* name;
    void (*spoil)(traffic_t&);
  } cases[] = {
      {"utime", [](traffic_t& m) { m.utime = 0; }},
      {"start", [](traffic_t& m) { m.start_utime = -5; }},
      {"vehicle id", [](traffic_t& m) { m.vehicle_id = 10000; }},
      {"negative vehicle id", [](traffic_t& m) { m.vehicle_id = -1; }},
      {"sequence", [](traffic_t& m) { m.sequence = 0; }},
      {"dt zero", [](traffic_t& m) { m.dt = 0.0f; }},
      {"dt huge", [](traffic_t& m) { m.dt = 3.0f; }},
      {"dt nan", [](traffic_t& m) { m.dt = std::nanf(""); }},
      {"state", [](traffic_t& m) { m.state = 3; }},
      {"n", [](traffic_t& m) { m.n = 5; }},
      {"hull count", [](traffic_t& m) { m.hull_count = 2; }},
      {"hull far", [](traffic_t& m) { m.hull[1].p[0] = 25.0f; }},
      {"hull nan", [](traffic_t& m) { m.hull[0].p[2] = std::nanf(""); }},
      {"position nan", [](traffic_t& m) { m.samples[3].p[1] = std::nanf(""); }},
      {"position far", [](traffic_t& m) { m.samples[3].p[0] = 2e5f; }},
      {"speed", [](traffic_t& m) { m.samples[2].v[2] = 250.0f; }},
      {"velocity inf", [](traffic_t& m) { m.samples[2].v[0] = INFINITY; }},
      {"quaternion", [](traffic_t& m) { m.samples[4].q[0] = 100; }},
      {"zero quaternion", [](traffic_t& m) { std::memset(m.samples[0].q, 0, 8); }},
  };
  (void)nan;
  for (const auto& c : cases) {
    traffic_t m = good;
    c.spoil(m);
    EXPECT_NE(messages::check(m), "") << c.name;
  }
}

TEST(Traffic, AReservedMessageDecodesWithoutAllocating) {
  const auto bytes = encode(traffic_of(solved_a(40), boxed_vehicle()));
  traffic_t m;
  messages::reserve(m);
  messages::Check reason;
  ASSERT_TRUE(messages::decode(bytes.data(), static_cast<int>(bytes.size()), m, reason));
  planner::NeighbourPlan plan;
  const long before = diagnostics::allocation_count();
  for (int i = 0; i < 10; ++i) {
    messages::decode(bytes.data(), static_cast<int>(bytes.size()), m, reason);
    messages::to_neighbour(m, 0, plan);
  }
  EXPECT_EQ(diagnostics::allocation_count() - before, 0);
}

planner::NeighbourPlan neighbour(int id, double sent, std::int64_t sequence) {
  planner::NeighbourPlan plan;
  plan.vehicle_id = id;
  plan.sent = sent;
  plan.sequence = sequence;
  plan.n = 2;
  return plan;
}

TEST(Neighbours, EachVehicleKeepsItsLatestPlanAndARestartedSenderIsHeard) {
  planner::Neighbours set;
  EXPECT_TRUE(set.update(neighbour(4, 1.0, 10)));
  EXPECT_FALSE(set.update(neighbour(4, 1.0, 10)));  // a duplicate
  EXPECT_FALSE(set.update(neighbour(4, 0.9, 11)));  // sent earlier: overtaken
  EXPECT_TRUE(set.update(neighbour(4, 1.0, 11)));
  EXPECT_TRUE(set.update(neighbour(4, 2.0, 1)));  // restarted: its count starts over
  ASSERT_EQ(set.size(), 1);
  EXPECT_EQ(set.find(4)->sequence, 1);
  EXPECT_EQ(set.find(5), nullptr);
  for (int id = 10; set.size() < planner::kMaxNeighbours; ++id)
    EXPECT_TRUE(set.update(neighbour(id, 1.0, 1)));
  EXPECT_FALSE(set.update(neighbour(99, 1.0, 1)));  // full of other vehicles
  EXPECT_TRUE(set.update(neighbour(4, 3.0, 2)));    // a held vehicle is still updated
  EXPECT_TRUE(set.forget(4));
  EXPECT_FALSE(set.forget(4));
  EXPECT_EQ(set.size(), planner::kMaxNeighbours - 1);
  EXPECT_TRUE(set.update(neighbour(99, 1.0, 1)));
}

}  // namespace
