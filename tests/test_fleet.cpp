// Vehicles planned decentrally in lockstep, in process (LockstepFleet): each a planner
// service and a simulated vehicle, as dmoc-planner --vehicle N and dmoc-sim run them,
// every message as bytes through the services' decoders, each planner's traffic to every
// other planner. The closest approach is taken at every 1 ms step of the simulators.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/fleet/lockstep_fleet.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/verify/separation_check.hpp"

namespace {

using namespace dmoc;

std::string source(const std::string& path) {
  return std::string(DMOC_SOURCE_DIR) + "/" + path;
}

struct FleetRun : fleet::FleetSetup {
  explicit FleetRun(const std::string& file, int vehicles, std::uint64_t seed = 0) {
    const config::LoadResult loaded = fleet::load_fleet_setup(
        source(file), {vehicles, seed}, config::LoadOptions{DMOC_TEST_MAP_CACHE}, *this);
    EXPECT_TRUE(loaded.ok) << loaded.error;
  }
};

// The canyon both ways: two vehicles enter from its ends at 3 m and swap, head on in a
// canyon 14 m wide. Each plans around the other's traffic: both arrive, and at every 1 ms
// step their centres are far enough apart that the hulls keep d_v. Without the rows
// (max_neighbours 0) they pass closer than that.
// A neighbour's plan of hovering at p for 3 s (what a holder broadcasts).
planner::Trajectory hovering_at(const Vector3& p, const HelicopterParameters& vehicle) {
  planner::Trajectory hover(2);
  hover.N = 2;
  hover.h = 1.5;
  for (auto& knot : hover.knots) {
    knot.p = p;
    knot.u = Vector2(vehicle.m * vehicle.g, 0.0);
  }
  return hover;
}

// What a neighbour sends, heard by the fleet's first vehicle: a plan as its traffic, sent
// now (utime the fleet's time plus 1 s), each message with the next sequence number.
struct TrafficSource {
  explicit TrafficSource(const HelicopterParameters& sender) : vehicle(sender) {
    messages::reserve(message);
  }
  ::testing::AssertionResult send(fleet::LockstepFleet& fleet, const planner::Trajectory& plan,
                                  int id, std::int64_t plan_id, std::int8_t state, int to = 0) {
    const auto utime = static_cast<std::int64_t>(std::llround((1.0 + fleet.time()) * 1e6));
    if (!messages::to_traffic(vehicle, plan, id, plan_id, ++sequence, utime, utime, state, message))
      return ::testing::AssertionFailure() << "vehicle " << id << "'s plan is not traffic";
    if (const std::string why = messages::check(message); !why.empty())
      return ::testing::AssertionFailure() << "vehicle " << id << "'s traffic is refused: " << why;
    fleet.deliver(to, messages::encode(message));
    return ::testing::AssertionSuccess();
  }
  HelicopterParameters vehicle;
  traffic_t message;
  std::int64_t sequence = 0;
};

TEST(Fleet, TwoVehiclesSwapEndsOfTheCanyonKeepingTheirDistance) {
  FleetRun run("config/fleets/canyon.yaml", 2);
  const double bound = run.centre_bound();
  for (const int max_neighbours : {0, 7}) {
    SCOPED_TRACE(max_neighbours);
    fleet::LockstepFleetOptions options;
    options.service.horizon.max_neighbours = max_neighbours;
    fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
    for (const auto& v : run.fleet.vehicles)
      lockstep.add(v);
    if (max_neighbours == 0) {
      ASSERT_TRUE(lockstep.fly(9.0));  // past the middle
      std::printf("without the rows: closest %.2f m\n", lockstep.closest_centres());
      EXPECT_LT(lockstep.closest_centres(), bound);
      continue;
    }
    ASSERT_TRUE(lockstep.run(run.fleet));
    EXPECT_GE(lockstep.closest_centres(), bound);
    for (int i = 0; i < lockstep.size(); ++i) {
      const fleet::VehicleRecord& r = lockstep.record(i);
      EXPECT_GE(r.arrived_time, 0.0) << "vehicle " << r.id;
      EXPECT_LT((lockstep.state(i).p - run.fleet.vehicles[i].goals.back().p).norm(), 0.1);
      EXPECT_GT(r.counted_replans, 200);
      EXPECT_EQ(r.allocating_replans, 0);  // the rows' capacity is fixed
      std::printf("vehicle %d: arrived after %.2f s, %d yields, %d fallbacks of %d\n", r.id,
                  r.arrived_time - r.goal_time, r.yields, r.fallbacks, r.plans);
    }
    std::printf("closest %.2f m (downwash metric, bound %.2f)\n", lockstep.closest_centres(),
                bound);
  }
}

// Four vehicles on the 30 m circle, each to its antipode: all meet in the middle at once.
// The priority rule decides: vehicle 1 never yields, later ones plan around the earlier
// ones' plans; all arrive (no deadlock: no vehicle ever holds on the way), and the hulls
// keep d_v at every 1 ms step.
TEST(Fleet, FourVehiclesCrossTheCircleByThePriorityRule) {
  FleetRun run("config/fleets/circle.yaml", 4, 1);
  const double bound = run.centre_bound();
  fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, {});
  for (const auto& v : run.fleet.vehicles)
    lockstep.add(v);
  ASSERT_TRUE(lockstep.run(run.fleet));
  EXPECT_GE(lockstep.closest_centres(), bound);
  int yields = 0;
  for (int i = 0; i < lockstep.size(); ++i) {
    const fleet::VehicleRecord& r = lockstep.record(i);
    EXPECT_GE(r.arrived_time, 0.0) << "vehicle " << r.id;
    EXPECT_LT((lockstep.state(i).p - run.fleet.vehicles[i].goals.back().p).norm(),
              run.fleet.tolerance);
    EXPECT_EQ(r.waiting_cycles, 0) << "vehicle " << r.id;
    EXPECT_EQ(r.allocating_replans, 0);
    if (i > 0) yields += r.yields;
    std::printf("vehicle %d: arrived after %.2f s, path %.1f m, %d yields, %d fallbacks of %d\n",
                r.id, r.arrived_time - r.goal_time, r.path_length, r.yields, r.fallbacks, r.plans);
  }
  EXPECT_EQ(lockstep.record(0).yields, 0);  // it has the right of way over everyone
  EXPECT_GE(yields, 1);                     // the others planned around it
  std::printf("closest %.2f m at %.2f s (bound %.2f)\n", lockstep.closest_centres(),
              lockstep.closest_time(), bound);
}

// A vehicle that holds (no safe plan to its goal: traffic STATE_HOLDING) has the right of
// way over everyone: vehicle 1, which no other id outranks, flies across the circle, and
// once on its way vehicle 9 is heard holding at the centre: the full plan is made again
// around it (without the holder's right of way it would not be: id 1 yields to nobody),
// the hulls keeping d_v.
TEST(Fleet, AVehicleThatHoldsIsPlannedAroundByEveryone) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  const double bound = run.centre_bound();
  fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, {});
  lockstep.add(run.fleet.vehicles[0]);
  const Vector3 centre(0.0, 0.0, 5.0);
  const planner::Trajectory hover = hovering_at(centre, run.vehicle);
  TrafficSource holder(run.vehicle);
  double closest = 1e9;
  while (lockstep.time() < 20.0 && !(lockstep.all_arrived() && lockstep.time() > 12.0)) {
    if (lockstep.time() > 1.5) {  // the goal at 1 s
      ASSERT_TRUE(holder.send(lockstep, hover, 9, 1, traffic_t::STATE_HOLDING));
    }
    ASSERT_TRUE(lockstep.fly(0.05));
    const Vector3 d = lockstep.state(0).p - centre;
    closest = std::min(closest, Vector3(d.x(), d.y(), 0.5 * d.z()).norm());
  }
  const fleet::VehicleRecord& r = lockstep.record(0);
  EXPECT_GE(r.arrived_time, 0.0);
  EXPECT_GE(r.yields, 1);
  EXPECT_GE(closest, bound);
  std::printf("closest to the holder %.2f m (bound %.2f), %d yields, arrived after %.2f s\n",
              closest, bound, r.yields, r.arrived_time - r.goal_time);
}

}  // namespace

// A neighbour heard late, head on 4 m ahead at 8 m/s: no window keeps clear of it, nor does
// the plan flown instead, so the vehicle stops (publishes hover plans) and brakes; with
// stop_within 0 it flies on.
TEST(Fleet, AVehicleStopsWhenEvenItsFallbackMeetsANeighbourSoon) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  std::vector<double> end_speed;
  for (const double stop_within : {1.5, 0.0}) {
    SCOPED_TRACE(stop_within);
    fleet::LockstepFleetOptions options;
    options.service.stop_within = stop_within;
    fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
    lockstep.add(run.fleet.vehicles[0]);
    ASSERT_TRUE(lockstep.fly(4.0));  // the goal at 1 s; at speed by 4 s
    const Vector3 v = lockstep.state(0).v;
    ASSERT_GT(v.norm(), 3.0);
    const Vector3 ahead = lockstep.state(0).p + 4.0 * v.normalized();
    planner::Trajectory intruder(2);
    intruder.N = 2;
    intruder.h = 1.0;
    TrafficSource source(run.vehicle);
    for (int i = 0; i < 10; ++i) {
      const double t = lockstep.time();
      for (int k = 0; k <= 2; ++k) {
        intruder.knots[k].p = ahead - 8.0 * v.normalized() * (t - 4.0 + k);
        intruder.knots[k].u = Vector2(run.vehicle.m * run.vehicle.g, 0.0);
      }
      ASSERT_TRUE(source.send(lockstep, intruder, 9, 1, traffic_t::STATE_FLYING));
      ASSERT_TRUE(lockstep.fly(0.05));
    }
    const int stops = lockstep.record(0).stops;  // hover plans published with a goal
    std::printf("stop_within %.1f: %d stops, %.2f m/s at the end\n", stop_within, stops,
                lockstep.state(0).v.norm());
    if (stop_within > 0.0)
      EXPECT_GE(stops, 1);
    else
      EXPECT_EQ(stops, 0);
    end_speed.push_back(lockstep.state(0).v.norm());
  }
  EXPECT_LT(end_speed[0], end_speed[1] - 0.5);  // braking, not flying on
}

// A full plan made ahead (0.6 s before its start) is checked again each cycle while it
// waits: vehicle 9 heard holding at the circle's centre, on that plan's path, right after
// it was made, has the plan dropped before its start (MADER's check-recheck): no cycle
// after that publishes it as made ahead, and the vehicle keeps d_v from the holder. Without
// the check again it was published as made ahead until its start, 0.6 s later, and flown.
TEST(Fleet, APlanMadeAheadIsDroppedWhenANeighbourStopsOnItsPathBeforeItStarts) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  const double bound = run.centre_bound();
  fleet::LockstepFleetOptions options;
  options.service.full_lead_min = options.service.full_lead_max = 0.6;
  // Statuses of the plan made before the holder was heard, once it has been heard (until a
  // new full plan, made around the holder, which may wait for its start in turn).
  int pending = 0, pending_after = 0, dropped = 0;
  bool heard = false, replanned = false;
  options.status = [&](int, const planner_status_t& status) {
    if (heard && status.kind == planner_status_t::KIND_FULL) replanned = true;
    if (status.kind != planner_status_t::KIND_PENDING) return;
    ++pending;
    if (heard && !replanned) ++pending_after;
  };
  options.log = [&](int, int, const char* text) {
    if (std::string(text).find("plan made ahead now comes within") != std::string::npos) ++dropped;
  };
  fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
  lockstep.add(run.fleet.vehicles[0]);
  ASSERT_TRUE(lockstep.fly(1.1));  // the goal at 1 s: its plan made, waiting for its start
  ASSERT_GE(pending, 1);
  const Vector3 centre(0.0, 0.0, 5.0);
  const planner::Trajectory hover = hovering_at(centre, run.vehicle);
  TrafficSource holder(run.vehicle);
  double closest = 1e9;
  while (lockstep.time() < 20.0 && !(lockstep.all_arrived() && lockstep.time() > 12.0)) {
    ASSERT_TRUE(holder.send(lockstep, hover, 9, 1, traffic_t::STATE_HOLDING));
    ASSERT_TRUE(lockstep.fly(0.05));
    heard = true;  // from the cycle after the first delivery on
    const Vector3 d = lockstep.state(0).p - centre;
    closest = std::min(closest, Vector3(d.x(), d.y(), 0.5 * d.z()).norm());
  }
  EXPECT_EQ(dropped, 1);
  EXPECT_EQ(pending_after, 0);
  EXPECT_GE(closest, bound);
  EXPECT_GE(lockstep.record(0).arrived_time, 0.0);
  std::printf("dropped %d, closest to the holder %.2f m (bound %.2f)\n", dropped, closest, bound);
}

// The commit protocol's delay check: with a neighbour heard (vehicle 9, hovering 30 m off
// the way), each window is made 0.3 s ahead and published as made ahead for the five cycles
// before it starts (at 20 Hz, 0.31 s after its state), then flown. While a window waits,
// vehicle 9 claims to hold on the vehicle's path 2 s ahead (~30 m at 15 m/s): the window,
// made around where it was, is dropped at the next cycle, before its start, and the vehicle keeps
// d_v from it and arrives. Without the check (commit_delay 0) windows are flown as made.
TEST(Fleet, AWindowIsFlownAfterItsDelayCheckAndDroppedWhenANeighbourCrossesItMeanwhile) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  const double bound = run.centre_bound();
  for (const double delay : {0.3, 0.0}) {
    SCOPED_TRACE(delay);
    fleet::LockstepFleetOptions options;
    options.service.commit_delay = delay;
    int windows = 0, pending = 0, dropped = 0;
    options.status = [&](int, const planner_status_t& status) {
      windows += status.kind == planner_status_t::KIND_WINDOW;
      pending += status.kind == planner_status_t::KIND_PENDING;
    };
    options.log = [&](int, int, const char* text) {
      dropped += std::string(text).find("plan made ahead now comes within") != std::string::npos;
    };
    fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
    lockstep.add(run.fleet.vehicles[0]);
    TrafficSource neighbour(run.vehicle);
    const Vector3 aside = run.fleet.vehicles[0].start + Vector3(0.0, 0.0, 30.0);
    Vector3 holder = aside;
    int windows_before = 0, pending_before = 0;
    double closest = 1e9;
    while (lockstep.time() < 25.0 && !(lockstep.all_arrived() && lockstep.time() > 12.0)) {
      const bool holding = holder != aside;
      ASSERT_TRUE(neighbour.send(lockstep, hovering_at(holder, run.vehicle), 9, holding ? 2 : 1,
                                 holding ? traffic_t::STATE_HOLDING : traffic_t::STATE_FLYING));
      const int pending_then = pending;
      ASSERT_TRUE(lockstep.fly(0.05));
      const ContinuousState& s = lockstep.state(0);
      if (!holding && pending > pending_then && s.v.norm() > 3.0 && lockstep.time() > 4.0) {
        holder = s.p + 2.0 * s.v;  // on its path, 2 s ahead
        windows_before = windows;
        pending_before = pending;
      }
      const Vector3 d = s.p - holder;
      closest = std::min(closest, Vector3(d.x(), d.y(), 0.5 * d.z()).norm());
    }
    EXPECT_GE(lockstep.record(0).arrived_time, 0.0);
    EXPECT_GE(closest, bound);
    if (delay == 0.0) {
      EXPECT_EQ(pending, 0);
      EXPECT_EQ(dropped, 0);
      continue;
    }
    ASSERT_GT(windows_before, 10);
    // Until the holder: five cycles made ahead for most windows (those from the full plan,
    // or off the plan by more than plan_start_*_tolerance, are made at once).
    EXPECT_GE(pending_before, 4 * windows_before);
    EXPECT_LE(pending_before, 5 * windows_before);
    EXPECT_EQ(lockstep.record(0).dropped_windows, 1);
    EXPECT_EQ(dropped, 1);
    std::printf("windows %d, cycles made ahead %d before the holder; closest %.2f m (bound %.2f)\n",
                windows_before, pending_before, closest, bound);
  }
}

// Vehicle 2's goal is where vehicle 1 (faked) stays: refused, vehicle 2 holds and tries
// again every goal_retry_interval (5 s here). Half a second after a refusal vehicle 1's
// plan goes elsewhere: with goal_retry_soonest, vehicle 2 tries at once (that long after
// its last attempt) and plans; without (the default), it has no plan 2 s later.
TEST(Fleet, AHeldGoalIsTriedAgainWhenTheNeighbourOnItMovesOn) {
  FleetRun run("config/fleets/circle.yaml", 2, 0);
  const Vector3 goal = run.fleet.vehicles[1].goals.back().p;  // vehicle 1's start
  for (const double soonest : {0.2, 0.0}) {
    SCOPED_TRACE(soonest);
    fleet::LockstepFleetOptions options;
    options.service.goal_retry_interval = 5.0;
    options.service.goal_retry_soonest = soonest;
    options.service.horizon.stage_taken_goals = false;  // refused, not waited for short of it
    double refused = -1.0, planned = -1.0, moved_at = -1.0;
    const fleet::LockstepFleet* clock = nullptr;
    options.status = [&](int, const planner_status_t& status) {
      if (status.kind != planner_status_t::KIND_FULL || !clock) return;
      if (status.status != 0 && moved_at < 0.0) refused = clock->time();
      if (status.status == 0 && moved_at >= 0.0 && planned < 0.0) planned = clock->time();
    };
    fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
    clock = &lockstep;
    lockstep.add(run.fleet.vehicles[1]);
    planner::Trajectory neighbour(2);
    neighbour.N = 2;
    neighbour.h = 1.0;
    TrafficSource source(run.vehicle);
    while (lockstep.time() < 12.0 && planned < 0.0) {
      // Staying at the goal; once moved, a plan to a point 8 m away, at rest there.
      const bool moved = moved_at >= 0.0;
      for (int k = 0; k <= 2; ++k) {
        neighbour.knots[k].p = goal + (moved && k > 0 ? Vector3(0.0, 8.0, 0.0) : Vector3::Zero());
        neighbour.knots[k].u = Vector2(run.vehicle.m * run.vehicle.g, 0.0);
      }
      ASSERT_TRUE(source.send(lockstep, neighbour, 1, moved ? 2 : 1, traffic_t::STATE_FLYING));
      ASSERT_TRUE(lockstep.fly(0.05));
      if (!moved && refused > 0.0 && lockstep.time() >= refused + 0.5) moved_at = lockstep.time();
    }
    ASSERT_GT(refused, 0.0) << "the goal was never refused while the neighbour stayed on it";
    ASSERT_GT(moved_at, 0.0);
    std::printf(
        "goal_retry_soonest %.1f: refused at %.2f s, moved on at %.2f s, planned at %.2f s\n",
        soonest, refused, moved_at, planned);
    if (soonest > 0.0) {
      EXPECT_GT(planned, moved_at);
      EXPECT_LT(planned, moved_at + 0.25);  // the first cycle after its traffic
    } else {
      EXPECT_TRUE(planned < 0.0 || planned > moved_at + 2.0);
    }
  }
}

// A goal where a neighbour with the right of way holds (a swap's: each at the other's
// goal) is flown to short of it: vehicle 2 crosses the circle while vehicle 1 holds on its
// goal, waits outside its reach (d_v kept at every state), and arrives once vehicle 1 has
// gone. Refused instead (stage_taken_goals false), it stays where it started.
TEST(Fleet, AVehicleWaitsShortOfAGoalANeighbourHoldsOnAndArrivesWhenItGoes) {
  FleetRun run("config/fleets/circle.yaml", 2, 0);
  const Vector3 start = run.fleet.vehicles[1].start;
  const Vector3 goal = run.fleet.vehicles[1].goals.back().p;  // vehicle 1's start
  for (const bool stage : {true, false}) {
    SCOPED_TRACE(stage);
    fleet::LockstepFleetOptions options;
    options.service.horizon.stage_taken_goals = stage;
    fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
    lockstep.add(run.fleet.vehicles[1]);
    const double d_v = options.service.horizon.separation_distance;
    const BodyGeometry& body = run.vehicle.body;
    TrafficSource source(run.vehicle);
    const double leaves = 12.0;  // vehicle 1 holds on the goal until then, then 8 m aside
    double closest = 1e9, at_leave = -1.0;
    while (lockstep.time() < 25.0 && lockstep.record(0).arrived_time < 0.0) {
      const bool gone = lockstep.time() >= leaves;
      const planner::Trajectory neighbour =
          hovering_at(gone ? Vector3(goal + Vector3(0.0, 8.0, 0.0)) : goal, run.vehicle);
      ASSERT_TRUE(source.send(lockstep, neighbour, 1, gone ? 2 : 1,
                              gone ? traffic_t::STATE_FLYING : traffic_t::STATE_HOLDING));
      ASSERT_TRUE(lockstep.fly(0.05));
      const ContinuousState& state = lockstep.state(0);
      if (!gone) {
        closest = std::min(closest, planner::hull_separation(body, state.R, state.p, body,
                                                             Matrix3::Identity(), goal, 2.0));
        at_leave = (state.p - goal).norm();
      }
    }
    const double crossed = (start - goal).norm();
    std::printf(
        "staged %d: %.1f m from the goal when vehicle 1 left (start %.1f m), closest "
        "%.2f m, arrived %.2f s\n",
        stage, at_leave, crossed, closest, lockstep.record(0).arrived_time);
    if (stage) {
      EXPECT_LT(at_leave, 6.0);  // waited just outside the holder's reach
      EXPECT_GE(closest, d_v);
      EXPECT_GT(lockstep.record(0).arrived_time, leaves);
    } else {
      EXPECT_GT(at_leave, crossed - 2.0);  // stayed near its start
    }
  }
}

// Over an impaired network (fleet/impairment.hpp, in simulated time): two vehicles swap
// across the circle with every datagram 300 ms late and 30 % lost in runs of 3, and again
// with vehicle 2 cut off for a second mid-swap. Both arrive, and at every 1 ms step their
// centres keep d_v plus both hulls. The network did what it was asked: the delay and the
// loss are the measured ones.
TEST(Fleet, TwoVehiclesSwapKeepingTheirDistanceOverADelayedLossyOrCutNetwork) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  const double bound = run.centre_bound();
  for (const bool outage : {false, true}) {
    SCOPED_TRACE(outage);
    fleet::LockstepFleetOptions options;
    if (outage) {
      options.network.outages = {{2, options.settle_before + 3.0, options.settle_before + 4.0}};
    } else {
      options.network.delay = 0.3;
      options.network.loss = 0.3;
      options.network.burst = 3.0;
    }
    fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
    for (const auto& v : run.fleet.vehicles)
      lockstep.add(v);
    ASSERT_TRUE(lockstep.run(run.fleet));
    const fleet::ImpairmentReport network = lockstep.network_report();
    std::printf(
        "%s: closest %.2f m (bound %.2f), arrived %.2f / %.2f s; %ld sent, %.1f %% lost, "
        "delay p50 %.0f ms\n",
        outage ? "cut 1 s" : "300 ms, 30 %", lockstep.closest_centres(), bound,
        lockstep.record(0).arrived_time, lockstep.record(1).arrived_time, network.sent,
        100.0 * network.lost_fraction(), 1e3 * network.delay_p50);
    EXPECT_GE(lockstep.closest_centres(), bound);
    for (int i = 0; i < lockstep.size(); ++i)
      EXPECT_GE(lockstep.record(i).arrived_time, 0.0) << "vehicle " << lockstep.record(i).id;
    ASSERT_GT(network.sent, 200);
    if (outage) {
      EXPECT_EQ(network.lost, 0);
      EXPECT_NEAR(static_cast<double>(network.cut), 2 * 20, 4);  // 1 s both ways at 20 Hz
    } else {
      EXPECT_NEAR(network.lost_fraction(), 0.3, 0.1);
      EXPECT_DOUBLE_EQ(network.delay_p50, 0.3);
      EXPECT_GE(network.longest_burst, 3);
    }
  }
}

// A flood of ids: with all its neighbour places (planner::kMaxNeighbours) taken by
// vehicles far away, a vehicle that hears one more cannot keep clear of it, so it stops
// while it hears it (braking all through; its traffic says it holds); when that one falls
// silent it flies on and arrives. Without the stop it flew on blind to the vehicle it
// could not hold.
TEST(Fleet, AVehicleHearingMoreVehiclesThanItCanHoldStopsUntilTheyAreGone) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  fleet::LockstepFleetOptions options;
  options.service.horizon.max_neighbours = 7;
  fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
  lockstep.add(run.fleet.vehicles[0]);
  TrafficSource source(run.vehicle);
  auto hear = [&](int id, const Vector3& p) {
    ASSERT_TRUE(source.send(lockstep, hovering_at(p, run.vehicle), id, 1, traffic_t::STATE_FLYING));
  };
  const double flood_from = 2.5, flood_to = 4.0;  // the goal is sent at 1 s
  double speed_at_flood_start = -1.0, speed_at_flood_end = -1.0;
  int stops_before = -1;
  while (lockstep.time() < 20.0 && lockstep.record(0).arrived_time < 0.0) {
    for (int k = 0; k < planner::kMaxNeighbours; ++k)
      hear(10 + k, Vector3(300.0, 20.0 * k, 5.0));  // far off: no row binds
    const double t = lockstep.time();
    if (t >= flood_from && t < flood_to) hear(99, Vector3(-300.0, 0.0, 5.0));
    if (stops_before < 0 && t >= flood_from) {
      stops_before = lockstep.record(0).stops;
      speed_at_flood_start = lockstep.state(0).v.norm();
    }
    ASSERT_TRUE(lockstep.fly(0.05));
    if (speed_at_flood_end < 0.0 && lockstep.time() >= flood_to)
      speed_at_flood_end = lockstep.state(0).v.norm();
  }
  const fleet::VehicleRecord& r = lockstep.record(0);
  std::printf("stops %d (before the flood %d), speed %.2f -> %.2f m/s over it, arrived %.2f s\n",
              r.stops, stops_before, speed_at_flood_start, speed_at_flood_end, r.arrived_time);
  EXPECT_GT(r.stops, stops_before);  // it stopped for the one it could not hold
  // Braking all through it (4 m/s^2 over 1.5 s, less its start): not flying on.
  EXPECT_LT(speed_at_flood_end, speed_at_flood_start - 3.0);
  EXPECT_GT(r.arrived_time, flood_to);  // then flew on and arrived
}

// A neighbour that falls silent: heard every cycle (hovering far off, where no row binds)
// until 2.5 s. Silent for 1.5 s, then heard again: the vehicle, hearing none of the
// neighbours it knows, stops (its traffic says it holds) and flies on when it hears it
// again. Silent for good: it holds until the neighbour is lost (4.5 s after its last
// message: at rest where its hull has grown to, by the same rule), then flies on around
// it. Both arrive.
TEST(Fleet, AVehicleThatHearsNoneOfItsNeighboursHoldsUntilOneIsHeardOrAllAreLost) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  for (const bool back : {true, false}) {
    SCOPED_TRACE(back);
    fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, {});
    lockstep.add(run.fleet.vehicles[0]);
    TrafficSource source(run.vehicle);
    const double silent_from = 2.5, heard_again = back ? 4.0 : 1e9;  // the goal is sent at 1 s
    const double lost_at = silent_from + planner::NeighbourAllowance{}.lost_after;
    double speed_at_silence = -1.0, fastest = 0.0, speed_before_back = -1.0;
    int stops_before = -1;
    while (lockstep.time() < 25.0 && lockstep.record(0).arrived_time < 0.0) {
      const double t = lockstep.time();
      if (t < silent_from || t >= heard_again) {
        ASSERT_TRUE(source.send(lockstep, hovering_at(Vector3(300.0, 0.0, 5.0), run.vehicle), 7, 1,
                                traffic_t::STATE_FLYING));
      }
      if (stops_before < 0 && t >= silent_from) {
        stops_before = lockstep.record(0).stops;
        speed_at_silence = lockstep.state(0).v.norm();
      }
      ASSERT_TRUE(lockstep.fly(0.05));
      const double speed = lockstep.state(0).v.norm();
      // Still speeding up until the stop (stale_after in): its fastest then.
      if (t < silent_from + 0.6) fastest = std::max(fastest, speed);
      if (t < std::min(heard_again, lost_at)) speed_before_back = speed;
    }
    const fleet::VehicleRecord& r = lockstep.record(0);
    std::printf(
        "%s: stops %d (before %d), speed %.2f at the silence, %.2f at the stop, %.2f "
        "when heard or lost, arrived %.2f s\n",
        back ? "heard again at 4 s" : "silent for good", r.stops, stops_before, speed_at_silence,
        fastest, speed_before_back, r.arrived_time);
    EXPECT_GT(speed_at_silence, 5.0);  // in flight when it fell silent
    EXPECT_GT(r.stops, stops_before);
    // Braking from stale_after (0.5 s) on: in the second until it hears it, by > 2 m/s.
    EXPECT_LT(speed_before_back, fastest - 2.0);
    if (!back) {
      EXPECT_LT(speed_before_back, 0.5);  // at rest by the time it is lost
    }
    EXPECT_GT(r.arrived_time, back ? heard_again : lost_at);  // then flew on and arrived
  }
}

// A hostile sender claims to be everywhere: a hull of 20 m (the largest traffic may
// carry) swept across the whole circle at 160 m/s, back and forth, while two vehicles
// swap across it. It is traffic like any other (it passes every check). Its receivers
// cannot plan through it, so they stop and hold, never meeting each other; when it stops
// claiming (it sends a plan of hovering far off) they fly on and arrive.
TEST(Fleet, AVehicleClaimingToBeEverywhereMakesItsReceiversHoldUntilItStops) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, {});
  for (const auto& v : run.fleet.vehicles)
    lockstep.add(v);
  TrafficSource hostile(run.vehicle);
  double largest = 0.0;
  for (int i = 0; i < hostile.vehicle.body.hull_vertex_count; ++i)
    largest = std::max(largest, hostile.vehicle.body.hull_vertices[i].norm());
  for (int i = 0; i < hostile.vehicle.body.hull_vertex_count; ++i)
    hostile.vehicle.body.hull_vertices[i] *= 19.9 / largest;
  planner::Trajectory everywhere(40);
  everywhere.N = 40;
  everywhere.h = 0.5;
  for (int k = 0; k <= everywhere.N; ++k) {
    constexpr double rows[4] = {-20.0, 0.0, 20.0, 0.0};  // a 20 m hull on each covers all
    everywhere.knots[k].p = Vector3(k % 2 == 0 ? -40.0 : 40.0, rows[k % 4], 5.0);
    everywhere.knots[k].u = Vector2(run.vehicle.m * run.vehicle.g, 0.0);
  }
  const double claim_from = 2.5, claim_to = 6.5;  // the goals are sent at 1 s
  std::vector<double> fastest(2, 0.0), slowest(2, 1e9);
  while (lockstep.time() < 30.0 &&
         (lockstep.record(0).arrived_time < 0.0 || lockstep.record(1).arrived_time < 0.0)) {
    const double t = lockstep.time();
    for (int i = 0; i < 2; ++i) {
      const bool claiming = t >= claim_from && t < claim_to;
      ASSERT_TRUE(hostile.send(
          lockstep, claiming ? everywhere : hovering_at(Vector3(500.0, 500.0, 5.0), run.vehicle),
          66, claiming ? 2 : 1, traffic_t::STATE_FLYING, i));
    }
    ASSERT_TRUE(lockstep.fly(0.05));
    for (int i = 0; i < 2; ++i) {
      const double speed = lockstep.state(i).v.norm();
      if (t < claim_from + 0.1) fastest[i] = std::max(fastest[i], speed);
      if (t >= claim_from + 1.5 && t < claim_to) slowest[i] = std::min(slowest[i], speed);
    }
  }
  const double bound = run.centre_bound();
  std::printf(
      "closest %.2f m (bound %.2f); speeds %.2f -> %.2f and %.2f -> %.2f m/s under the "
      "claim; arrived %.2f and %.2f s\n",
      lockstep.closest_centres(), bound, fastest[0], slowest[0], fastest[1], slowest[1],
      lockstep.record(0).arrived_time, lockstep.record(1).arrived_time);
  EXPECT_GE(lockstep.closest_centres(), bound);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    EXPECT_GT(fastest[i], 5.0);                            // in flight when the claim began
    EXPECT_LT(slowest[i], 0.5);                            // at rest under it
    EXPECT_GT(lockstep.record(i).arrived_time, claim_to);  // and flew on when it stopped
  }
}

// Full plans made ahead (0.6 s, as on a loaded machine): while one waits for its start the
// vehicle publishes it again every cycle, and its traffic with it. Its neighbours hear it
// every cycle, never silent for the plan's lead (they would stop for it), and both arrive.
TEST(Fleet, AVehicleWaitingForAPlanMadeAheadKeepsSendingItsTraffic) {
  FleetRun run("config/fleets/circle.yaml", 2, 1);
  fleet::LockstepFleetOptions options;
  options.service.full_lead_min = options.service.full_lead_max = 0.6;
  int pending = 0;
  options.status = [&](int, const planner_status_t& status) {
    pending += status.kind == planner_status_t::KIND_PENDING;
  };
  fleet::LockstepFleet lockstep(run.scenario, run.vehicle, run.sim_options, options);
  for (const auto& v : run.fleet.vehicles)
    lockstep.add(v);
  ASSERT_TRUE(lockstep.run(run.fleet));
  const int plans = lockstep.record(0).plans + lockstep.record(1).plans;
  std::printf("%d plans published (%d of them waiting), %ld traffic messages, stops %d / %d\n",
              plans, pending, lockstep.traffic().messages, lockstep.record(0).stops,
              lockstep.record(1).stops);
  EXPECT_GE(pending, 2 * 11);  // each vehicle's full plan waiting 11 cycles, at least
  EXPECT_EQ(lockstep.traffic().messages, plans);  // every plan published came with traffic
  for (int i = 0; i < 2; ++i)
    EXPECT_GE(lockstep.record(i).arrived_time, 0.0) << "vehicle " << lockstep.record(i).id;
}
