// The simulated vehicle of dmoc-sim: the continuous equations (3)-(5) integrated by RK4
// at a fixed step (not the planner's discretization), wind and model mismatch, and an
// onboard controller that tracks the current plan's states (its controls as feedforward)
// and holds position and heading when plans stop, as a real flight controller does
// (PX4's offboard failsafe). Open loop (the plan's controls as they are, hover thrust
// without a fresh plan) is an option. Transport-free, so tests drive it directly.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/sim/options.hpp"
#include "dmoc/sim/tracking_controller.hpp"

namespace dmoc::sim {

class Simulator {
 public:
  Simulator(const HelicopterParameters& vehicle, const SimulatorOptions& options,
            const ContinuousState& initial, std::int64_t start_utime);

  /// Replaces the plan (already checked with messages::check). A plan that starts later
  /// waits until its start_utime, the current plan flown until then (a full plan made
  /// ahead, from the flown plan's state there). Returns false, changing nothing, for a
  /// plan that starts more than max_plan_lead ahead. Allocation-free.
  bool set_plan(const plan_t& plan);
  /// Advances one step; returns false (and holds the state) if integration failed.
  bool step();
  std::int64_t utime() const { return utime_; }
  const ContinuousState& state() const { return state_; }
  const ControlInput& applied() const { return applied_; }
  /// What the vehicle is doing: vehicle_state_t::MODE_*.
  std::int8_t mode() const { return mode_; }
  /// True while no fresh plan drives the vehicle (holding, or open-loop hover thrust).
  bool hovering() const {
    return mode_ == vehicle_state_t::MODE_HOLDING || mode_ == vehicle_state_t::MODE_OPEN_LOOP_HOVER;
  }
  /// The state the tracking controller aimed at in the last step.
  const TrackingReference& reference() const { return reference_; }
  /// The position and heading held in hold mode (the last commanded ones).
  const Vector3& hold_position() const { return hold_position_; }
  void state_message(vehicle_state_t& message) const;
  /// Wind velocity at simulation time t (s since start).
  Vector3 wind(double t) const;

 private:
  bool fresh(std::int64_t utime) const;
  void start_plan();
  ControlInput open_loop_controls(std::int64_t utime) const;
  ControlInput tracking_controls();
  Vector3 air_force(std::int64_t utime) const;
  HelicopterParameters nominal_vehicle_, true_vehicle_;
  SimulatorOptions options_;
  ContinuousState state_;
  std::int64_t utime_, start_utime_;
  plan_t plan_{};
  plan_t pending_{};  ///< a plan that starts later than the current time
  bool has_plan_ = false, has_pending_ = false;
  bool flying_plan_ = false;        ///< the current plan has been tracked (not stale on arrival)
  std::int64_t plan_received_ = 0;  ///< utime of set_plan
  /// Stopping along the plan (plan_timeout): from plan time brake_from_ at brake_utime_,
  /// over brake_duration_ s.
  bool braking_ = false;
  double brake_from_ = 0.0, brake_duration_ = 0.0;
  std::int64_t brake_utime_ = 0;
  std::int8_t mode_;
  TrackingController controller_;
  TrackingReference reference_;
  Vector3 hold_position_;
  double hold_yaw_ = 0.0;
  ControlInput applied_;
  std::array<double, 3> gust_phase_{};
};

}  // namespace dmoc::sim
