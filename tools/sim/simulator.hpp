// The simulated vehicle of dmoc-sim: the continuous equations (3)-(5) integrated by RK4
// at a fixed step (not the planner's discretization), the current plan's controls applied
// by linear interpolation, hover thrust without a fresh plan, wind and model mismatch.
// Transport-free, so tests drive it directly.
#pragma once

#include <array>
#include <cstdint>

#include "dmoc/core/continuous_dynamics.hpp"
#include "messages.hpp"

namespace dmoc::sim {

struct WindModel {
  Vector3 steady = Vector3::Zero();  ///< m/s
  double gust_amplitude = 0.0;       ///< m/s, per axis
  double gust_period = 4.0;          ///< s
  double drag = 0.0;                 ///< N per (m/s) of relative air speed
  unsigned seed = 1;
};

struct SimulatorOptions {
  double dt = 1e-3;  ///< integration step (s)
  double publish_period = 0.01;
  double stale_after = 1.0;    ///< s past the plan's last knot (or with no plan): hover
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

class Simulator {
 public:
  Simulator(const HelicopterParameters& vehicle, const SimulatorOptions& options,
            const ContinuousState& initial, std::int64_t start_utime);

  /// Replaces the plan (already checked with messages::check). Allocation-free.
  void set_plan(const plan_t& plan);
  /// Advances one step; returns false (and holds the state) if integration failed.
  bool step();
  std::int64_t utime() const { return utime_; }
  const ContinuousState& state() const { return state_; }
  const ControlInput& applied() const { return applied_; }
  /// True while controls come from hover rather than a plan.
  bool hovering() const { return hovering_; }
  void state_message(vehicle_state_t& message) const;
  /// Wind velocity at simulation time t (s since start).
  Vector3 wind(double t) const;

 private:
  ControlInput controls(std::int64_t utime) const;
  HelicopterParameters true_vehicle_;
  SimulatorOptions options_;
  ContinuousState state_;
  std::int64_t utime_, start_utime_;
  plan_t plan_{};
  bool has_plan_ = false;
  bool hovering_ = true;
  ControlInput applied_;
  std::array<double, 3> gust_phase_{};
};

}  // namespace dmoc::sim
