// A fleet flown in one process, in lockstep: each vehicle a PlannerService (as
// dmoc-planner --vehicle N runs it) and a Simulator (as dmoc-sim), every message passed as
// bytes through the services' decoders, each planner's traffic handed to every other
// planner (or to a delivery hook). One clock: the simulators step together at 1 kHz,
// states go to the planners at 100 Hz, every planner cycles on them. It records what the
// fleet's tool reports: the flown states, arrivals, replans and the closest approach.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/fleet/fleet_setup.hpp"
#include "dmoc/fleet/impairment.hpp"

namespace dmoc::sim {
class Simulator;
}

namespace dmoc::fleet {

struct FlownSample {
  double t = 0.0;  ///< s since the fleet's start
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
  Vector3 v = Vector3::Zero();
  Vector2 u = Vector2::Zero();  ///< the controls applied (the simulator's state message)
  Vector2 alpha = Vector2::Zero();
};

struct VehicleRecord {
  int id = 0;
  std::vector<FlownSample> flown;  ///< at the states' rate (100 Hz)
  double goal_time = -1.0;         ///< when its last goal was sent (s)
  double arrived_time = -1.0;      ///< first within tolerance of it, slower than 0.3 m/s
  double path_length = 0.0;        ///< flown, from the first goal
  int plans = 0, fallbacks = 0;
  int waiting_cycles = 0;  ///< cycles without a goal flown once one was sent (to try it again)
  int stops = 0;           ///< hover plans published with a goal (the vehicle stopped)
  std::vector<double> replan_ms;  ///< window replans (solve time, wall clock)
  int counted_replans = 0, allocating_replans = 0;
  int yields = 0;           ///< full plans made again around a neighbour with the right of way
  int dropped_ahead = 0;    ///< plans made ahead dropped by the check before their start
  int dropped_windows = 0;  ///< of which windows (the commit protocol's delay check)
  /// Plans published that fail the message checks or the discrete dynamics to 1e-6 (with
  /// LockstepFleetOptions::check_plans).
  int invalid_plans = 0;
};

struct LockstepFleetOptions {
  /// Every planner's options (vehicle_id is set per vehicle); max_neighbours -1 takes
  /// dmoc-planner's default with an id, 7.
  daemon::ServiceOptions service = [] {
    daemon::ServiceOptions options = daemon::lockstep_options(daemon::ServiceOptions{});
    options.horizon.max_neighbours = -1;
    return options;
  }();
  double dt = 1e-3;            ///< simulator step (s)
  int state_every = 10;        ///< steps between states sent (10: 100 Hz)
  double settle_before = 1.0;  ///< s of hovering before the first goals
  /// Record the flown states and the replan times (the report's and monitor's input;
  /// false for a long soak, whose memory must stay flat).
  bool keep_flown = true;
  /// Check every published plan (messages::check, the discrete dynamics to 1e-6).
  bool check_plans = false;
  /// Simulator steps with two centres closer than this in the downwash metric are
  /// counted (steps_below); 0: not counted.
  double centre_bound = 0.0;
  /// Traffic made in a cycle reaches the others once every planner has cycled, as over a
  /// network where they plan at once (false: at once, so later planners in a cycle see
  /// the earlier ones' new plans, a priority order the network does not give).
  bool deliver_after_cycle = true;
  /// The network between the planners (impairment.hpp), in simulated time; none by
  /// default: traffic arrives at once. A delivery hook (set_delivery) replaces it.
  ImpairmentOptions network;
  /// Every planner's log lines, with its vehicle's id (none by default).
  std::function<void(int id, int level, const char* text)> log;
  std::function<void(int id, const planner_status_t& status)> status;  ///< every status
};

class LockstepFleet {
 public:
  /// Traffic from vehicle `from` (an index) on its way to everyone else: the default
  /// delivers it at once to every other planner.
  using Delivery = std::function<void(int from, const std::vector<std::uint8_t>& bytes)>;

  LockstepFleet(config::Scenario& scenario, const HelicopterParameters& sim_vehicle,
                const sim::SimulatorOptions& sim_options, const LockstepFleetOptions& options);
  ~LockstepFleet();

  /// The scenario is shared by every planner and must outlive the fleet.
  /// Adds vehicle `vehicle.id` at its start, at rest.
  void add(const config::FleetVehicle& vehicle);
  void set_delivery(Delivery delivery) { delivery_ = std::move(delivery); }
  /// Hands bytes to vehicle `index`'s planner as traffic.
  void deliver(int index, const std::vector<std::uint8_t>& bytes);

  /// Flies the fleet's schedule: settle_before s of hovering, then every goal at its time,
  /// until every vehicle has arrived at its last goal (and `settle` s more) or `timeout` s
  /// after the last goal. False if a simulator failed to integrate.
  bool run(const config::Fleet& fleet, double settle = 1.0);
  /// Seconds of flight; goals due in them are sent.
  bool fly(double seconds);
  void send_goal(int index, const Vector3& p, double yaw);

  int size() const { return static_cast<int>(vehicles_.size()); }
  const VehicleRecord& record(int index) const;
  const ContinuousState& state(int index) const;
  double time() const;  ///< s since the fleet's start
  /// The closest two vehicles' centres came at any simulator step, in the downwash metric
  /// (vertical lengths divided by the separation rows' vertical scale), and when.
  double closest_centres() const { return closest_; }
  double closest_time() const { return closest_time_; }
  /// Steps with a pair below options.centre_bound, and the runs of them (episodes).
  long steps_below() const { return steps_below_; }
  long episodes_below() const { return episodes_below_; }
  /// Steps (and episodes) with two hulls closer than d_v, hull to hull in the downwash
  /// metric (libccd, for pairs inside centre_bound only); the closest two hulls came
  /// (10 m when no pair came inside centre_bound, or it is 0).
  long steps_below_d_v() const { return steps_below_d_v_; }
  long episodes_below_d_v() const { return episodes_below_d_v_; }
  double closest_hulls() const { return closest_hulls_; }
  bool all_arrived() const;
  /// Traffic sent by all the planners: messages, bytes (each one LCM message's payload;
  /// one UDP datagram each, with LCM's header of the channel name and 8 bytes more).
  struct TrafficCount {
    long messages = 0, bytes = 0;
    int largest = 0;
  };
  const TrafficCount& traffic() const { return traffic_; }
  /// What the network did to the traffic (counts and delays; all zero without one).
  ImpairmentReport network_report() const;

 private:
  struct Vehicle;
  void step_all(bool& ok);
  config::Scenario& scenario_;
  HelicopterParameters sim_vehicle_;
  sim::SimulatorOptions sim_options_;
  LockstepFleetOptions options_;
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
  Delivery delivery_;
  std::vector<std::pair<int, std::vector<std::uint8_t>>> in_flight_;
  std::unique_ptr<Impairment> network_;
  // Traffic on the impaired network: arrival time -> (receiver index, bytes).
  std::multimap<double, std::pair<int, std::vector<std::uint8_t>>> on_the_way_;
  void deliver_arrived();
  long steps_ = 0;
  TrafficCount traffic_;
  double closest_ = 1e9, closest_time_ = -1.0, tolerance_ = 0.5;
  long steps_below_ = 0, episodes_below_ = 0, steps_below_d_v_ = 0, episodes_below_d_v_ = 0;
  bool below_ = false, violating_ = false;
  double closest_hulls_ = 10.0;
};

}  // namespace dmoc::fleet
