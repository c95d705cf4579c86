// The planner service's modes and how events move it between them (tools/README.md draws
// the table). Waiting for a fresh vehicle state is not a mode: a cycle without one
// publishes a status and leaves the mode as it is.
#pragma once

#include "dmoc/planner/horizon/receding_horizon.hpp"

namespace dmoc::daemon {

enum class ServiceMode {
  idle,      ///< no goal and no hold (holds off): windows hover where the vehicle is
  planning,  ///< a full plan is due: to a new goal, to a hold, or to the goal again
  flying,    ///< windows along the accepted full plan (a goal's or a hold's)
};

enum class ServiceEvent {
  goal,             ///< a new goal was accepted from the bus
  map,              ///< a new map was loaded: the full plan is made again on it
  hold,             ///< a cycle in idle with holds on: station keeping begins
  plan_accepted,    ///< the full plan was made and passed
  plan_refused,     ///< the full plan failed and attempts remain: again next cycle
  goal_refused,     ///< the full plan failed its last attempt, or the goal's clock is meaningless
  windows_failing,  ///< failures_before_full_plan window replans in a row failed
};

/// The transition function: the mode after `event` in `mode`. An event that cannot occur in
/// a mode (e.g. plan_accepted while idle) leaves it unchanged.
constexpr ServiceMode next_mode(ServiceMode mode, ServiceEvent event) {
  switch (event) {
    case ServiceEvent::goal:
      return ServiceMode::planning;
    case ServiceEvent::map:
      return mode == ServiceMode::idle ? ServiceMode::idle : ServiceMode::planning;
    case ServiceEvent::hold:
      return mode == ServiceMode::idle ? ServiceMode::planning : mode;
    case ServiceEvent::plan_accepted:
      return mode == ServiceMode::planning ? ServiceMode::flying : mode;
    case ServiceEvent::plan_refused:
      return mode;
    case ServiceEvent::goal_refused:
      return mode == ServiceMode::planning ? ServiceMode::idle : mode;
    case ServiceEvent::windows_failing:
      return mode == ServiceMode::flying ? ServiceMode::planning : mode;
  }
  return mode;
}

const char* to_string(ServiceMode mode);

}  // namespace dmoc::daemon
