// A fleet's centralized reference (the planner's JointNlp solved by IPOPT) from its fleet
// file, and the cost (18) of flown controls, so that a decentralized flight's cost can be
// set against the joint optimum of the same fleet.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "dmoc/fleet/lockstep_fleet.hpp"
#include "dmoc/planner/solver/reference/joint_reference.hpp"

namespace dmoc::fleet {

/// Controls at an instant: a plan's knot, or a flown state.
struct ControlSample {
  double t = 0.0;  ///< s
  Vector2 u = Vector2::Zero();
  Vector2 alpha = Vector2::Zero();
};

/// The cost (18) of controls sampled in time:
///   w_u sum c_i |u_i|^2 dt_i (the trapezoid) + w_alpha sum |alpha_{i+1} - alpha_i|^2 / dt_i
///   + w_T (t_last - t_first).
/// On a plan's knots (t_k = k h) it is exactly the paper's cost of the plan; on flown states
/// (100 Hz) it is the same functional of what the vehicle did. The full plans' other terms
/// (control rate, sideslip, rate damping) are not in it. 0 for fewer than two samples.
double control_cost(std::span<const ControlSample> samples, const planner::CostWeights& weights);

/// The cost (18)'s weights of the given ones (w_u, w_alpha, w_T), the others 0.
planner::CostWeights paper_weights(const planner::CostWeights& weights);

/// The knots of a plan as control samples.
std::vector<ControlSample> plan_controls(const planner::Trajectory& x);
/// A flight's controls between two times (s since the fleet's start).
std::vector<ControlSample> flown_controls(const VehicleRecord& record, double from, double to);

struct FleetReferenceOptions {
  int N = 64;                        ///< knots per vehicle (the full plans' default)
  double separation_distance = 1.0;  ///< d_v (m), hull to hull
  double vertical_scale = 2.0;
  int between = 3;  ///< pair rows inside each segment
  /// Starts: each vehicle alone from the straight line and bent by this (m) to either side
  /// mid-flight (the least cost kept); jointly from those plans moved to their right by it
  /// (the side each passes on: the pair rows are symmetric at d = 0 and need a side).
  double passing_offset = 3.0;
  planner::SolverOptions solver{};
};

struct FleetReference {
  std::string error;  ///< why no reference (fleets of several goals per vehicle, K > 4...)
  planner::JointSolveSummary joint;
  std::vector<planner::Trajectory> plans;  ///< the joint solution, one per vehicle
  /// Each vehicle alone, the same problem: the least of its best start's and its joint plan's.
  std::vector<double> solo_costs;
  std::vector<planner::SolveStatus> solo_status;
  double distance = 0.0;  ///< D of the pair rows (d_v plus both hulls' radii)
  planner::CostWeights weights{};
};

inline constexpr int kMaxReferenceVehicles = 4;

/// Each vehicle's problem (18) from the fleet: its start at rest to its one goal at rest,
/// the scenario's terrain, bounds and cost (18)'s weights (w_u, w_alpha, w_T; the full
/// plans' extra terms off), yaw at the end. Solved alone (IPOPT), then jointly from those
/// plans moved apart. For K in [2, kMaxReferenceVehicles], one goal per vehicle. Local
/// optima, both: the joint cost is an upper bound on the joint optimum's.
FleetReference solve_fleet_reference(const FleetSetup& setup, const FleetReferenceOptions& options);

}  // namespace dmoc::fleet
