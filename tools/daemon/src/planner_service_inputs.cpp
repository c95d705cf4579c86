// The planner service's inputs: vehicle states, goals and maps as raw bytes from the bus.
// Each is decoded, checked and either taken or rejected with a log line that says why;
// nothing rejected changes the service.
#include <octomap/OcTree.h>

#include <cmath>
#include <sstream>
#include <string>

#include "dmoc/daemon/planner_service.hpp"

namespace dmoc::daemon {

using namespace dmoc::planner;
void PlannerService::on_state(const void* data, int size) {
  vehicle_state_t message;
  messages::Check reason;
  if (!messages::decode(data, size, message, reason) ||
      !(reason = messages::check(message)).empty()) {
    log(1, "rejected state: %s", reason.c_str());
    return;
  }
  const ContinuousState state = messages::to_state(message);
  if (const std::string outside = outside_envelope(state, message); !outside.empty()) {
    log(1, "rejected state: %s", outside.c_str());
    return;
  }
  if (has_state_ && !plausible_time(message.utime)) return;
  state_ = state;
  applied_u_ = Vector2(message.u_c, message.u_psi);
  applied_alpha_ = Vector2(message.alpha_p, message.alpha_r);
  tracking_plan_ = message.mode == vehicle_state_t::MODE_TRACKING;
  state_utime_ = message.utime;
  has_state_ = true;
}

std::string PlannerService::outside_envelope(const ContinuousState& state,
                                             const vehicle_state_t& message) const {
  const ServiceOptions::Envelope& e = options_.envelope;
  char text[160];
  const SignedDistanceField* field = scenario_.problem.terrain.field;
  if (field ? !field->grid().contains(state.p, e.position_margin)
            : !(state.p.cwiseAbs().maxCoeff() <= e.position_limit)) {
    std::snprintf(text, sizeof text, "position (%.3g, %.3g, %.3g) outside the map box + %.0f m",
                  state.p.x(), state.p.y(), state.p.z(), e.position_margin);
    return text;
  }
  if (!(state.v.norm() <= e.max_speed)) {
    std::snprintf(text, sizeof text, "speed %.3g m/s above %.0f m/s", state.v.norm(), e.max_speed);
    return text;
  }
  if (!(state.Omega.cwiseAbs().maxCoeff() <= e.max_rate)) {
    std::snprintf(text, sizeof text, "body rate %.3g rad/s above %.0f rad/s",
                  state.Omega.cwiseAbs().maxCoeff(), e.max_rate);
    return text;
  }
  // The applied controls, within the vehicle's bounds widened by the margin.
  const ControlBounds& b = scenario_.problem.vehicle.bounds;
  const double m = e.control_margin;
  struct Range {
    const char* name;
    double value, low, high;
  } ranges[] = {{"u_c", message.u_c, b.u_c_min, b.u_c_max},
                {"u_psi", message.u_psi, -b.u_psi_max, b.u_psi_max},
                {"alpha_p", message.alpha_p, -b.alpha_p_max, b.alpha_p_max},
                {"alpha_r", message.alpha_r, -b.alpha_r_max, b.alpha_r_max}};
  for (const Range& r : ranges) {
    const double slack = m * (r.high - r.low);
    if (!(r.value >= r.low - slack && r.value <= r.high + slack)) {
      std::snprintf(text, sizeof text, "applied %s = %.3g outside [%.3g, %.3g]", r.name, r.value,
                    r.low, r.high);
      return text;
    }
  }
  return {};
}

bool PlannerService::plausible_time(std::int64_t utime) {
  // Time moves forward by less than max_state_jump. A state that breaks this is rejected
  // and forgotten: one state from the future cannot make later ones stale. Only a run of
  // clock_reset_states states that agree with each other (a restarted vehicle clock) is
  // followed.
  const auto jump_limit = static_cast<std::int64_t>(options_.max_state_jump * 1e6);
  const std::int64_t ahead = utime - state_utime_;
  if (ahead > 0 && ahead <= jump_limit) {
    clock_streak_ = 0;
    return true;
  }
  const bool continues =
      clock_streak_ > 0 && utime > clock_candidate_ && utime - clock_candidate_ <= jump_limit;
  clock_streak_ = continues ? clock_streak_ + 1 : 1;
  clock_candidate_ = utime;
  if (clock_streak_ >= options_.clock_reset_states) {
    log(1, "vehicle clock moved by %.3f s over %d consistent states: following it",
        1e-6 * static_cast<double>(ahead), clock_streak_);
    clock_streak_ = 0;
    next_cycle_ = 0;  // lockstep: the schedule restarts on the new clock
    return true;
  }
  if (ahead <= 0) {
    log(1, "rejected state: stale or out of order (utime %lld <= %lld)",
        static_cast<long long>(utime), static_cast<long long>(state_utime_));
  } else {
    log(1, "rejected state: %.3f s ahead of the last one (more than %.3f s)",
        1e-6 * static_cast<double>(ahead), options_.max_state_jump);
  }
  return false;
}

void PlannerService::on_goal(const void* data, int size) {
  goal_t message;
  messages::Check reason;
  if (!messages::decode(data, size, message, reason) ||
      !(reason = messages::check(message)).empty()) {
    log(1, "rejected goal: %s", reason.c_str());
    return;
  }
  const Vector3 p(message.p[0], message.p[1], message.p[2]);
  if (const SignedDistanceField* field = scenario_.problem.terrain.field) {
    if (!field->grid().contains(p)) {
      log(1, "rejected goal %lld: outside the map%s", static_cast<long long>(message.goal_id),
          field->sides_occupied() ? "'s field corridor (terrain.field_corridor)" : "");
      return;
    }
    if (field->distance(p) < scenario_.problem.terrain.safety_distance) {
      log(1, "rejected goal %lld: inside the terrain or closer than d_s",
          static_cast<long long>(message.goal_id));
      return;
    }
    const planner::ProblemDefinition& P = scenario_.problem;
    const auto& c = P.corridor;
    if (p.z() > P.ceiling || (c.enabled && !(p.x() >= c.x_min && p.x() <= c.x_max &&
                                             p.y() >= c.y_min && p.y() <= c.y_max))) {
      log(1, "rejected goal %lld: above the scenario's ceiling or outside its corridor",
          static_cast<long long>(message.goal_id));
      return;
    }
  }
  const double arrival = message.has_arrival_time ? message.arrival_time : 0.0;
  if (mode_ != ServiceMode::idle && message.goal_id == goal_id_ && p == goal_ &&
      message.yaw == goal_yaw_ && arrival == goal_arrival_) {
    // A client resending until acknowledged: the goal being flown, not a new one.
    log(3, "goal %lld again: already flying it", static_cast<long long>(message.goal_id));
    return;
  }
  if (arrival > 0.0 && has_state_ &&
      !(std::abs(1e-6 * static_cast<double>(message.utime - state_utime_)) <=
        options_.max_goal_offset)) {
    // An arrival time counts from the goal's utime: one far from the vehicle's clock is
    // meaningless. Refused here, it changes nothing: the goal being flown goes on.
    log(1, "rejected goal %lld: its utime is %.3g s from the vehicle's clock (more than %.0f s)",
        static_cast<long long>(message.goal_id),
        1e-6 * static_cast<double>(message.utime - state_utime_), options_.max_goal_offset);
    return;
  }
  goal_ = p;
  goal_yaw_ = message.yaw;
  goal_id_ = message.goal_id;
  goal_arrival_ = arrival;
  goal_utime_ = message.utime;
  mode_ = next_mode(mode_, ServiceEvent::goal);
  goal_attempts_ = 0;
  goal_first_failure_ = goal_retry_at_ = -1.0;
  refused_with_neighbours_ = false;
  log(2, "goal %lld: (%.1f, %.1f, %.1f)", static_cast<long long>(message.goal_id), p.x(), p.y(),
      p.z());
}

void PlannerService::on_traffic(const void* data, int size) {
  messages::Check reason;
  if (!messages::decode(data, size, traffic_in_, reason) ||
      !(reason = messages::check(traffic_in_)).empty()) {
    log(1, "rejected traffic: %s", reason.c_str());
    return;
  }
  if (traffic_in_.vehicle_id == options_.vehicle_id) return;  // this vehicle's own
  const double ahead = 1e-6 * static_cast<double>(traffic_in_.utime - state_utime_);
  if (state_utime_ <= 0 || ahead > options_.max_traffic_ahead) {
    log(1, "traffic from vehicle %d refused: %s", traffic_in_.vehicle_id,
        state_utime_ <= 0 ? "no vehicle state yet to time it by"
                          : "sent ahead of this vehicle's clock by more than max_traffic_ahead");
    return;
  }
  messages::to_neighbour(traffic_in_, 0, neighbour_);  // the service's clock: utime / 1e6
  const planner::NeighbourAllowance& allowance = options_.horizon.neighbour_allowance;
  lateness_[static_cast<std::size_t>(next_lateness_)] = -ahead;
  next_lateness_ = (next_lateness_ + 1) % kLatenesses;
  latenesses_ = std::min(latenesses_ + 1, kLatenesses);
  if (ahead > allowance.clock_skew + options_.clock_resolution) {
    // Its clock is ahead of this one's by at least that (one behind looks like delay).
    ++clock_ahead_;
    const double now = 1e-6 * static_cast<double>(state_utime_);
    if (now - clock_ahead_logged_ >= 10.0) {
      clock_ahead_logged_ = now;
      log(1,
          "traffic from vehicle %d is timed %.0f ms ahead of this vehicle's clock: the clocks "
          "differ by more than the %.0f ms the separation allows for (%ld such messages)",
          traffic_in_.vehicle_id, 1e3 * ahead, 1e3 * allowance.clock_skew, clock_ahead_);
    }
  }
  const planner::NeighbourPlan* held = planner_->neighbours().find(neighbour_.vehicle_id);
  // Where it stayed (its plan's end), if it did: a vehicle whose goal that was tries again
  // when the neighbour no longer stays there.
  const bool stayed = held && held->stays_at_end(allowance);
  const Vector3 stayed_at = stayed ? held->position(held->end()) : Vector3::Zero();
  if (planner_->update_neighbour(neighbour_)) {
    constexpr double moved = 1.0;  // m
    if (stayed && (!neighbour_.stays_at_end(allowance) ||
                   (neighbour_.position(neighbour_.end()) - stayed_at).norm() > moved))
      neighbour_moved_on_ = true;
    // A plan with the right of way over this vehicle's: is the full plan still clear of it?
    if (planner_->has_right_of_way(neighbour_, holding())) right_of_way_heard_ = true;
  } else if (!planner_->neighbours().find(neighbour_.vehicle_id)) {
    // Not one it can keep clear of: a flood of ids (hostile, or a fleet larger than the
    // planner holds) must not leave a real vehicle unseen; the service stops meanwhile.
    if (!overflowing_)
      log(1, "traffic from vehicle %d: %d neighbours already held; stopping while it is heard",
          neighbour_.vehicle_id, planner_->neighbours().size());
    unheld_heard_ = 1e-6 * static_cast<double>(state_utime_);
  }
}

void PlannerService::on_map(const void* data, int size) {
  map_update_t message;
  messages::Check reason;
  if (!messages::decode(data, size, message, reason)) {
    log(1, "rejected map: %s", reason.c_str());
    return;
  }
  if (!scenario_.field) {
    log(1, "rejected map %lld: the scenario has no terrain",
        static_cast<long long>(message.map_id));
    return;
  }
  // Walked without recursion first: octomap's reader recurses once per level it is told
  // of, so a blob of inner nodes exhausts the stack.
  if (const messages::Check shape = messages::check_octomap_binary(message.data); !shape.empty()) {
    log(1, "rejected map %lld: %s", static_cast<long long>(message.map_id), shape.c_str());
    return;
  }
  std::istringstream blob(std::string(message.data.begin(), message.data.end()));
  auto tree = std::make_shared<octomap::OcTree>(0.1);
  if (!tree->readBinary(blob) || tree->size() == 0) {
    log(1, "rejected map %lld: not a binary OctoMap", static_cast<long long>(message.map_id));
    return;
  }
  // The same grid (box or corridor) on the new map.
  *scenario_.field =
      SignedDistanceField::from_octree(*tree, scenario_.field->grid(), false,
                                       scenario_.map_is_shell, scenario_.field->sides_occupied());
  scenario_.map = tree;
  planner_ = std::make_unique<RecedingHorizonPlanner>(scenario_.problem, options_.horizon);
  mode_ = next_mode(mode_, ServiceEvent::map);  // the full plan is made again on it
  log(2, "map %lld loaded; replanning", static_cast<long long>(message.map_id));
}

}  // namespace dmoc::daemon
