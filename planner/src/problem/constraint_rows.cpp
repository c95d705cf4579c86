#include "dmoc/planner/problem/constraint_rows.hpp"

#include <algorithm>
#include <cmath>

namespace dmoc::planner {

namespace {

constexpr int index_of(RowFamily family) {
  return static_cast<int>(family);
}

constexpr RowFamily kStart[] = {
    RowFamily::initial_rotation, RowFamily::initial_position, RowFamily::initial_velocity_average,
    RowFamily::initial_velocity_exact, RowFamily::initial_velocity_state};
constexpr RowFamily kEnd[] = {RowFamily::final_position,       RowFamily::final_velocity_average,
                              RowFamily::final_velocity_exact, RowFamily::final_velocity_state,
                              RowFamily::terminal_rotation,    RowFamily::terminal_yaw,
                              RowFamily::held_controls,        RowFamily::held_duration};
constexpr RowFamily kPerKnot[] = {RowFamily::spheres,   RowFamily::floor,   RowFamily::tilt,
                                  RowFamily::terrain,   RowFamily::ceiling, RowFamily::corridor,
                                  RowFamily::separation};
constexpr RowFamily kPerSegment[] = {RowFamily::rate, RowFamily::speed,
                                     RowFamily::midpoint_terrain};

}  // namespace

RowSite site(RowFamily family) {
  switch (family) {
    case RowFamily::initial_rotation:
    case RowFamily::initial_position:
    case RowFamily::initial_velocity_average:
    case RowFamily::initial_velocity_exact:
    case RowFamily::initial_velocity_state:
      return RowSite::start;
    case RowFamily::dynamics:
    case RowFamily::rate:
    case RowFamily::speed:
    case RowFamily::midpoint_terrain:
      return RowSite::segment;
    case RowFamily::spheres:
    case RowFamily::floor:
    case RowFamily::tilt:
    case RowFamily::terrain:
    case RowFamily::ceiling:
    case RowFamily::corridor:
    case RowFamily::separation:
      return RowSite::knot;
    default:
      return RowSite::end;
  }
}

bool is_inequality(RowFamily family) {
  return family >= RowFamily::spheres;
}

const char* to_string(RowFamily family) {
  constexpr const char* names[kRowFamilyCount] = {"initial_rotation",
                                                  "initial_position",
                                                  "initial_velocity_average",
                                                  "initial_velocity_exact",
                                                  "initial_velocity_state",
                                                  "dynamics",
                                                  "final_position",
                                                  "final_velocity_average",
                                                  "final_velocity_exact",
                                                  "final_velocity_state",
                                                  "terminal_rotation",
                                                  "terminal_yaw",
                                                  "held_controls",
                                                  "held_duration",
                                                  "spheres",
                                                  "floor",
                                                  "tilt",
                                                  "terrain",
                                                  "ceiling",
                                                  "corridor",
                                                  "rate",
                                                  "speed",
                                                  "midpoint_terrain",
                                                  "terminal_heading",
                                                  "separation"};
  return names[index_of(family)];
}

RowSignature row_signature(const ProblemDefinition& P) {
  RowSignature s;
  s.N = P.N;
  s.transcription = P.transcription;
  const bool dmoc = !has_knot_velocities(P.transcription);
  auto set = [&](RowFamily family, int rows) { s.rows[index_of(family)] = rows; };
  const BoundaryConditions& bc = P.boundary;
  set(RowFamily::initial_rotation, 3);
  set(RowFamily::initial_position, 3);
  // Collocation has the end velocities as variables: its end conditions are exact.
  const RowFamily initial_velocity = !dmoc ? RowFamily::initial_velocity_state
                                     : bc.exact_initial_velocity
                                         ? RowFamily::initial_velocity_exact
                                         : RowFamily::initial_velocity_average;
  const RowFamily final_velocity = !dmoc                     ? RowFamily::final_velocity_state
                                   : bc.exact_final_velocity ? RowFamily::final_velocity_exact
                                                             : RowFamily::final_velocity_average;
  set(initial_velocity, 6);
  set(RowFamily::dynamics, dmoc ? 9 : 12);  // DMOC: 3 at segment 0
  set(RowFamily::final_position, 3);
  set(final_velocity, 6);
  if (bc.terminal_rotation == TerminalRotation::full) set(RowFamily::terminal_rotation, 3);
  if (bc.terminal_rotation == TerminalRotation::yaw_only) {
    set(RowFamily::terminal_yaw, 1);
    set(RowFamily::terminal_heading, 1);
  }
  if (bc.fix_initial_controls) set(RowFamily::held_controls, 4);
  if (P.hold_duration) set(RowFamily::held_duration, 1);
  set(RowFamily::spheres, P.sphere_count);
  if (P.floor.enabled) set(RowFamily::floor, 1);
  if (P.tilt_max > 0.0) set(RowFamily::tilt, 1);
  const int body = P.terrain.enabled() ? P.vehicle.body.sphere_count : 0;
  set(RowFamily::terrain, body);
  if (std::isfinite(P.ceiling)) set(RowFamily::ceiling, 1);
  if (P.corridor.enabled) set(RowFamily::corridor, 4);
  if (P.Omega_max > 0.0) set(RowFamily::rate, 1);
  if (P.speed_max > 0.0) set(RowFamily::speed, 1);
  if (P.terrain.at_midpoints) set(RowFamily::midpoint_terrain, body);
  set(RowFamily::separation, std::max(P.separation.capacity, 0));
  return s;
}

void ConstraintRows::append(RowFamily family, int index) {
  if (!signature_.has(family)) return;
  int size = signature_.rows_of(family);
  if (family == RowFamily::dynamics && index == 0 && !has_knot_velocities(signature_.transcription))
    size = 3;  // no stage at knot 0
  const bool inequality = is_inequality(family);
  int& count = inequality ? inequality_count_ : equality_count_;
  blocks_.push_back({family, index, count, size});
  first_row_[index_of(family)][index] = count;
  count += size;
}

ConstraintRows::ConstraintRows(const RowSignature& signature) : signature_(signature) {
  const int N = signature.N;
  for (int f = 0; f < kRowFamilyCount; ++f) {
    const RowSite where = site(static_cast<RowFamily>(f));
    const bool repeated = where == RowSite::knot || where == RowSite::segment;
    first_row_[f].assign(repeated ? N + 1 : 1, -1);
  }
  for (RowFamily family : kStart)
    append(family, 0);
  initial_rows_ = equality_count_;
  for (int k = 0; k < N; ++k)
    append(RowFamily::dynamics, k);
  dynamics_end_ = equality_count_;
  for (RowFamily family : kEnd)
    append(family, 0);
  equality_blocks_ = blocks_.size();
  for (int k = 0; k <= N; ++k)
    for (RowFamily family : kPerKnot)
      append(family, k);
  for (int k = 0; k < N; ++k)
    for (RowFamily family : kPerSegment)
      append(family, k);
  append(RowFamily::terminal_heading, 0);
}

int ConstraintRows::row(RowFamily family, int index) const {
  const std::vector<int>& rows = first_row_[index_of(family)];
  if (index < 0 || index >= static_cast<int>(rows.size())) return -1;
  return rows[index];
}

}  // namespace dmoc::planner
