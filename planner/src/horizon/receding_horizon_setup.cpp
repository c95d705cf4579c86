// The receding-horizon planner's names, option checks and problem set-up: the structure
// every full plan and window shares, and the rows widened to admit a measured state.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "dmoc/core/option_check.hpp"
#include "dmoc/planner/map/distance_field.hpp"
#include "receding_horizon_detail.hpp"

namespace dmoc::planner {

const char* to_string(PlanSource source) {
  switch (source) {
    case PlanSource::new_plan:
      return "new plan";
    case PlanSource::previous_shifted:
      return "previous plan, shifted";
    case PlanSource::hover:
      return "hover";
    case PlanSource::none:
      return "none";
  }
  return "unknown";
}

const char* to_string(WindowMode mode) {
  return mode == WindowMode::real_time ? "real_time" : "converged";
}

bool parse_window_mode(const char* text, WindowMode& mode) {
  if (std::strcmp(text, "real_time") == 0 || std::strcmp(text, "rti") == 0) {
    mode = WindowMode::real_time;
    return true;
  }
  if (std::strcmp(text, "converged") == 0) {
    mode = WindowMode::converged;
    return true;
  }
  return false;
}

namespace detail {

ProblemDefinition with_structure(ProblemDefinition base, int N, double clearance_margin) {
  base.N = N;
  // Cayley DMOC whatever the scenario says: the real-time steps re-integrate (10)-(17).
  base.transcription = Transcription::cayley_dmoc;
  base.terrain.safety_distance += clearance_margin;
  base.boundary.terminal_rotation = TerminalRotation::yaw_only;
  base.boundary.exact_initial_velocity = true;  // the measured state's velocities
  base.boundary.exact_final_velocity = true;    // the full plan's, where a window ends
  return base;
}

// A window: a fixed duration held by an equality row (a fixed-time problem, well posed at
// any distance to go), the initial controls held at those applied, rates damped.
ProblemDefinition window_structure(const ProblemDefinition& base,
                                   const RecedingHorizonOptions& options) {
  ProblemDefinition window = with_structure(base, options.horizon_N, options.clearance_margin);
  window.boundary.fix_initial_controls = true;
  window.duration = options.window;
  window.hold_duration = true;
  window.weights.w_Omega = options.rate_weight;
  if (window.tilt_max > 0.0) window.tilt_max += options.tilt_margin;
  if (window.speed_max > 0.0) window.speed_max *= 1.0 + options.speed_margin;
  return window;
}

// The initial knot is fixed by the measurement: a vehicle that drifted above the ceiling
// or out of the corridor, or tilted past the tilt bound, or flies faster than the speed
// bound (those rows hold at every knot or segment),
// would make every problem infeasible. They are widened to contain it, with a margin, for
// this solve; the terrain, checked exactly before anything is flown, is what keeps the
// vehicle safe.
void admit_initial_position(ProblemDefinition& problem) {
  const Vector3& p = problem.boundary.p_initial;
  constexpr double margin = 0.5;
  const Matrix3& R = problem.boundary.R_initial;
  if (problem.tilt_max > 0.0 && R.allFinite()) {
    constexpr double tilt_margin = 0.05;  // rad
    const double tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
    if (tilt > problem.tilt_max - tilt_margin)
      problem.tilt_max = std::min(tilt + tilt_margin, M_PI - 1e-3);
  }
  if (!p.allFinite()) return;
  // A vehicle faster than the speed bound slows down over the first segments.
  const double speed = problem.boundary.velocity_initial.norm();
  if (problem.speed_max > 0.0 && std::isfinite(speed) && speed > 0.95 * problem.speed_max)
    problem.speed_max = 1.05 * speed + 0.5;
  if (std::isfinite(problem.ceiling)) problem.ceiling = std::max(problem.ceiling, p.z() + margin);
  auto& c = problem.corridor;
  if (c.enabled) {
    c.x_min = std::min(c.x_min, p.x() - margin);
    c.x_max = std::max(c.x_max, p.x() + margin);
    c.y_min = std::min(c.y_min, p.y() - margin);
    c.y_max = std::max(c.y_max, p.y() + margin);
  }
}

namespace {

constexpr double kRecoveryBraking = 2.0;  // m/s^2 a plan may take to stop an approach

// The slack below the clearance a vehicle has for the measurement to come and for stopping
// an approach at `approach` m/s: at most 0.4 of the clearance.
double recovery_slack(double clearance, double approach) {
  return std::min(0.05 + approach * approach / (2.0 * kRecoveryBraking),
                  0.4 * std::max(clearance, 0.0));
}

// The floor's rows at knot 0 are infeasible too below it (a vehicle that dived around a
// neighbour and overshot): the floor is lowered there to the vehicle's height less the
// slack (its clearance the height above the floor's surface, offset excluded), regained
// over a quarter of the plan or the time it takes at kRecoveryBraking to stop the sink and
// climb the shortfall from rest, whichever is longer (a short window could not in a
// quarter of it).
void admit_initial_floor(ProblemDefinition& problem) {
  AnalyticFloor& floor = problem.floor;
  floor.shortfall = 0.0;
  floor.recovery_fraction = 0.25;
  const BoundaryConditions& b = problem.boundary;
  if (!floor.enabled || !b.p_initial.allFinite() || !b.velocity_initial.allFinite()) return;
  const double above = b.p_initial.z() - floor.height(b.p_initial.x(), b.p_initial.y());
  if (!std::isfinite(above) || above >= 0.0) return;
  const double sink = std::max(0.0, -b.velocity_initial.z());
  floor.shortfall = recovery_slack(above + floor.offset, sink) - above;
  const double recovery =
      sink / kRecoveryBraking + std::sqrt(2.0 * floor.shortfall / kRecoveryBraking);
  if (problem.duration > 0.0)
    floor.recovery_fraction = std::clamp(recovery / problem.duration, 0.25, 1.0);
}

}  // namespace

// The same for the terrain: a gust or a tracking error can put the vehicle inside d_s,
// and the terrain rows at the fixed initial knot are then infeasible. d_s is lowered at
// knot 0 to the clearance the vehicle has, less a slack for the measurement to come and
// for stopping a motion towards the terrain (at most 0.4 of that clearance), and ramps
// back over the first quarter of the knots: each plan regains d_s. The floor likewise.
void admit_initial_clearance(ProblemDefinition& problem) {
  admit_initial_floor(problem);
  TerrainClearance& terrain = problem.terrain;
  terrain.shortfall = 0.0;
  const BoundaryConditions& b = problem.boundary;
  if (!terrain.enabled() || !b.p_initial.allFinite() || !b.R_initial.allFinite() ||
      !b.velocity_initial.allFinite()) {
    return;
  }
  const BodyGeometry& body = problem.vehicle.body;
  double clearance = std::numeric_limits<double>::infinity(), approach = 0.0;
  for (int j = 0; j < body.sphere_count; ++j) {
    const Vector3 centre = b.p_initial + b.R_initial * body.spheres[j].center;
    Vector3 gradient;
    const double c = terrain.field->distance(centre, &gradient) - body.spheres[j].radius;
    if (c < clearance) {
      clearance = c;
      approach = std::max(0.0, -gradient.dot(b.velocity_initial));  // m/s towards the terrain
    }
  }
  if (!std::isfinite(clearance) || clearance >= terrain.safety_distance) return;
  terrain.shortfall = terrain.safety_distance - (clearance - recovery_slack(clearance, approach));
}

}  // namespace detail

using namespace detail;

std::string RecedingHorizonStructure::validate() const {
  return OptionCheck("RecedingHorizonOptions")
      .range("full_N", full_N, 2, 4096)
      .range("horizon_N", horizon_N, 2, 4096)
      .above("window", window, 0.0, 1e4)
      .range("max_neighbours", max_neighbours, 0, kMaxNeighbours)
      .message();
}

std::string RecedingHorizonTuning::validate() const {
  constexpr double inf = OptionCheck::infinity;
  return OptionCheck("RecedingHorizonOptions")
      .range("latency", latency, 0.0, 10.0)
      .above("stop_deceleration", stop_deceleration, 0.0, 100.0)
      .above("replan_deadline", replan_deadline, 0.0, inf)
      .above("first_window_deadline", first_window_deadline, 0.0, inf)
      .above("full_deadline", full_deadline, 0.0, inf)
      .above("full_deadline_with_neighbours", full_deadline_with_neighbours, 0.0, inf)
      .nested("defect", defect.validate())
      .range("disturbance_time_constant", disturbance_time_constant, 0.0)
      .range("disturbance_max", disturbance_max, 0.0, 10.0)
      .range("separation_distance", separation_distance, 0.0, 100.0)
      .range("separation_margin", separation_margin, 0.0, 10.0)
      .range("separation_vertical_scale", separation_vertical_scale, 1.0, 10.0)
      .range("passing_offset", passing_offset, 0.0, 10.0)
      .above("passing_speed", passing_speed, 0.0, 100.0)
      .above("separation_scale", separation_scale, 0.0, 1e6)
      .range("separation_cushion", separation_cushion, 0.0, 100.0)
      .range("vehicle_id", vehicle_id, 0, 1 << 30)
      .range("full_separation_margin", full_separation_margin, 0.0, 100.0)
      .range("neighbour_allowance.end_acceleration", neighbour_allowance.end_acceleration, 0.0,
             100.0)
      .range("neighbour_allowance.stale_after", neighbour_allowance.stale_after, 0.0, 60.0)
      .range("neighbour_allowance.stale_speed", neighbour_allowance.stale_speed, 0.0, 200.0)
      .range("neighbour_allowance.lost_after", neighbour_allowance.lost_after,
             neighbour_allowance.stale_after, 3600.0)
      .range("neighbour_allowance.rest_speed", neighbour_allowance.rest_speed, 0.0, 10.0)
      .range("neighbour_allowance.clock_skew", neighbour_allowance.clock_skew, 0.0, 1.0)
      .range("plan_start_position_tolerance", plan_start_position_tolerance, 0.0)
      .range("plan_start_velocity_tolerance", plan_start_velocity_tolerance, 0.0)
      .range("full_lead", full_lead, 0.0, 60.0)
      .range("window_lead", window_lead, 0.0, 10.0)
      .range("goal_integral_gain", goal_integral_gain, 0.0)
      .range("goal_integral_radius", goal_integral_radius, 0.0)
      .range("goal_integral_speed", goal_integral_speed, 0.0)
      .range("goal_integral_limit", goal_integral_limit, 0.0)
      .range("track_weight", track_weight, 0.0, 1e6)
      .range("track_heading_weight", track_heading_weight, 0.0, 1e6)
      .range("track_return_time", track_return_time, 0.0, 1e3)
      .above("track_return_acceleration", track_return_acceleration, 0.0, 1e4)
      .range("rate_weight", rate_weight, 0.0)
      .range("tilt_margin", tilt_margin, 0.0, 1.5)
      .range("speed_margin", speed_margin, 0.0, 10.0)
      .above("window_dual_tolerance", window_dual_tolerance, 0.0)
      .above("window_mu", window_mu, 0.0)
      .above("refine_mu", refine_mu, 0.0)
      .above("real_time_mu", real_time_mu, 0.0)
      .above("window_complementarity_tolerance", window_complementarity_tolerance, 0.0)
      .range("clearance_margin", clearance_margin, 0.0, 100.0)
      .range("reference_clearance_margin", reference_clearance_margin, 0.0, 100.0)
      .range("elastic_penalty", elastic_penalty, -inf)
      .range("elastic_quadratic", elastic_quadratic, 0.0)
      .range("prepared_time_tolerance", prepared_time_tolerance, 0.0)
      .above("terminal_tolerance", terminal_tolerance, 0.0, inf)
      .nested("guide", guide.validate())
      .message();
}

std::string RecedingHorizonOptions::validate() const {
  const std::string structure = RecedingHorizonStructure::validate();
  return structure.empty() ? RecedingHorizonTuning::validate() : structure;
}

}  // namespace dmoc::planner
