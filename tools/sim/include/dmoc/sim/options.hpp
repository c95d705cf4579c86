// The simulated vehicle's options: weather, model mismatch, the onboard controller's mode
// and gains. Transport-free, so the config readers (tools/config) fill them without LCM.
#pragma once

#include <string>

#include "dmoc/core/continuous_dynamics.hpp"

namespace dmoc::sim {

/// Gains as rates (the law scales them by the mass and the inertia), so one set suits any
/// vehicle of this shape. The position loop is a cascade, as flight controllers have it:
/// the position error sets a velocity correction, the velocity error an acceleration, each
/// limited, so a far-off hold point is approached at a bounded speed, not a runaway one.
/// Defaults: the position loop at ~3 rad/s, the attitude loop at ~10 rad/s.
struct TrackingGains {
  double position = 1.5;              ///< 1/s: velocity correction per metre of error
  double velocity = 6.0;              ///< 1/s: acceleration per m/s of velocity error
  double position_integral = 1.0;     ///< 1/s^3, while the position error is below 1 m
  double integral_limit = 0.1;        ///< |integral force| <= this * m g
  double max_speed_correction = 3.0;  ///< m/s
  double max_acceleration = 5.0;      ///< m/s^2 of feedback acceleration
  double attitude = 100.0;            ///< 1/s^2
  double rate = 20.0;                 ///< 1/s
  /// Largest tilt (rad) the position loop may add to the reference attitude.
  double max_tilt_correction = 0.5;
  /// Collective floor (x m g, at most the wanted force) while the attitude is far off:
  /// this model turns only with thrust, so an upset vehicle keeps some to recover.
  double upset_thrust = 0.5;
  /// Upset recovery: with the rotor axis more than upset_enter (rad) off the commanded
  /// one, the law rights the vehicle first (tilt before heading), until it is within
  /// upset_leave.
  double upset_enter = 0.7;
  double upset_leave = 0.35;
};

struct WindModel {
  Vector3 steady = Vector3::Zero();  ///< m/s
  double gust_amplitude = 0.0;       ///< m/s, per axis
  double gust_period = 4.0;          ///< s
  double drag = 0.0;                 ///< N per (m/s) of relative air speed
  unsigned seed = 1;
};

enum class VehicleControl {
  tracking,   ///< the onboard tracking controller with a position-hold failsafe (default)
  open_loop,  ///< the plan's controls as they are; hover thrust without a fresh plan
};

/// "tracking" or "open_loop"; false for anything else.
inline bool parse_vehicle_control(const std::string& text, VehicleControl& control) {
  if (text == "tracking") {
    control = VehicleControl::tracking;
  } else if (text == "open_loop") {
    control = VehicleControl::open_loop;
  } else {
    return false;
  }
  return true;
}

struct SimulatorOptions {
  double dt = 1e-3;  ///< integration (and control) step (s)
  double publish_period = 0.01;
  VehicleControl control = VehicleControl::tracking;
  TrackingGains gains;
  /// Tracking: past the plan's last knot the vehicle holds the last commanded position and
  /// heading; hold_after (s) later with no fresh plan it reports MODE_HOLDING. Open loop:
  /// hover thrust from hold_after past the last knot.
  double hold_after = 0.2;
  /// Tracking: with no new plan for plan_timeout (s), the stream of plans has stopped (a
  /// planner that died, a link lost): the vehicle stops along the plan it flies, within the
  /// part the plan covers (checked clear by the planner), at up to `braking` m/s^2, and
  /// holds where it stopped (MODE_HOLDING). 0: each plan is flown to its end.
  double plan_timeout = 0.5;
  double braking = 3.0;
  /// A plan that starts more than this (s) after the vehicle's clock is refused: a plan
  /// made ahead starts within its expected solve time, not minutes away.
  double max_plan_lead = 2.0;
  double mass_scale = 1.0;     ///< true mass / planner's mass
  double inertia_scale = 1.0;  ///< true inertia / planner's inertia
  WindModel wind;
};

/// The weather and model error of config/sim/default.yaml (steady 0.5 m/s wind in x,
/// 0.3 m/s gusts, drag 0.2, mass +3 %, inertia +5 %), for in-process flights.
inline SimulatorOptions default_weather() {
  SimulatorOptions options;
  options.wind.steady = Vector3(0.5, 0.0, 0.0);
  options.wind.gust_amplitude = 0.3;
  options.wind.drag = 0.2;
  options.mass_scale = 1.03;
  options.inertia_scale = 1.05;
  return options;
}

}  // namespace dmoc::sim
