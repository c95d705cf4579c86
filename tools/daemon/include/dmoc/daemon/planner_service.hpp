// The planner daemon without its transport: decoded-and-checked message handling, the
// cycle that replans, checks and publishes, and the lockstep schedule. dmoc-planner wraps
// it in LCM; playback tests drive it from recorded logs and compare what it publishes.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/daemon/service_mode.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/planner/verify/separation_check.hpp"

namespace dmoc::daemon {

struct ServiceOptions {
  planner::RecedingHorizonOptions horizon;
  /// This vehicle's id in a fleet: with an id (>= 1) every plan flown is sent as traffic
  /// and the neighbours' traffic is planned around (horizon.max_neighbours); 0: alone.
  int vehicle_id = 0;
  /// Traffic carries the plan flown continued by the full plan, up to this far ahead (s).
  double traffic_horizon = 10.0;
  /// When the plan flown instead of one that failed the separation check (the previous,
  /// shifted) comes within d_v of a neighbour sooner than this (s), the vehicle stops (a
  /// hover plan) rather than fly on: braking from 8 m/s at the tilt limit takes ~1.2 s.
  /// 0: never.
  double stop_within = 1.5;
  /// The priority rule's replans (RecedingHorizonOptions::vehicle_id): a full plan crossed
  /// by a neighbour with the right of way is made again, at most this often (s).
  double yield_interval = 0.5;
  double rate = 20.0;          ///< replans per second
  double far_from_plan = 2.0;  ///< m: a state this far from the plan replans from scratch
  bool hold = true;            ///< before the first goal, hold the first measured position
  int check_substeps = 2;      ///< exact-check samples per plan segment
  // Full plans above the continuous-time defect tolerance (horizon.defect) are refined at
  // 2 N when horizon.refine_full_plans (the default); one still above it is flown (the
  // windows, cut from it at their own finer h, are what the vehicle tracks) but its status
  // says so, never "ok".
  /// Full plans for a tracking vehicle are made ahead (RecedingHorizonOptions::full_lead)
  /// by full_lead_factor times the longest of the last four solve times (wall clock) of
  /// the same kind (goals and holds apart: a goal's plan takes several times a hold's),
  /// within [full_lead_min, full_lead_max] s, and by full_lead_max until one is known:
  /// such a plan lands before it starts, and the vehicle flies its current plan until
  /// then. Until then each cycle publishes it again (KIND_PENDING) instead of replanning.
  double full_lead_factor = 1.5;
  double full_lead_min = 0.05;
  double full_lead_max = 1.0;
  /// The commit protocol's delay check (s). With neighbours, a window is made this far
  /// ahead (RecedingHorizonOptions::window_lead) and sent at once as this vehicle's
  /// traffic; every cycle until it starts it is checked again against the traffic heard
  /// (pending_plan_clear) and dropped if it now comes within d_v of a neighbour, the plan
  /// flown going on. So a window is flown only once the neighbours have had it for the
  /// check, and any plan of theirs made meanwhile without it has reached this vehicle.
  /// < 0: measured, the p99 of the neighbours' traffic lateness (this vehicle's clock at
  /// arrival less the sent time, the last 256 messages) plus commit_margin, at most
  /// commit_delay_max. 0 (the default): none, windows are flown as made: in lockstep with
  /// 8 vehicles over 100 ms the measured check cost travel and came closer (windows only
  /// every few cycles), for no separation gained (planner/README.md).
  double commit_delay = 0.0;
  double commit_margin = 0.05;
  double commit_delay_max = 0.5;
  /// Window replans that may fail in a row (flying the previous plan) before the window
  /// is solved to convergence warm from the plan flown (real-time steps whose
  /// re-integration drifted), and then before it is solved from the full plan instead (as
  /// after a hover fallback).
  int failures_before_converged = 3;
  int failures_before_scratch = 6;
  /// Failed window replans in a row (from scratch too) before the goal is planned again,
  /// in full, from the current state: the escalation that keeps recovery from stalling.
  int failures_before_full_plan = 10;
  /// Full plans tried for a goal (one per cycle) before it is refused.
  int goal_attempts = 3;
  /// With neighbours, a goal whose attempts all failed is not refused at once: the vehicle
  /// holds (and its traffic says so) and tries again every goal_retry_interval s, for
  /// goal_patience s, since the neighbours in its way move on.
  double goal_retry_interval = 1.0;
  double goal_patience = 30.0;
  /// A neighbour that stayed at its plan's end (holding, or at rest there) and now goes
  /// elsewhere may have left the way: the goal is tried again this soon after the last
  /// attempt (s) instead of waiting out goal_retry_interval. 0: off, the default: in real
  /// time on 2 cores it shortened travel but set more vehicles moving on stale traffic
  /// (contacts in the crossing and retarget fleets that fly clear without it).
  double goal_retry_soonest = 0.0;
  /// A state more than this ahead of the last accepted one (s), or not after it, is
  /// rejected, unless clock_reset_states such states in a row agree with each other (the
  /// vehicle's clock was reset or jumped).
  double max_state_jump = 1.0;
  int clock_reset_states = 3;
  /// Plans are timed from the state they start from (its utime, not the cycle's time): a
  /// tracking vehicle compares the plan's positions with its own at the same instant. A
  /// cycle whose latest state is older than this (s), or newer than the cycle by more,
  /// publishes no plan (the vehicle holds on its own when plans stop).
  double max_state_age = 0.25;
  /// A goal with an arrival time whose utime is further than this (s) from the cycle's
  /// clock is refused (its arrival time would count from a meaningless instant).
  double max_goal_offset = 60.0;
  /// Traffic sent further ahead of this vehicle's clock (its latest state's utime) than
  /// this (s) is refused: a neighbour's plans are kept newest sent first, so one message
  /// from the future would stand for that vehicle, and refuse its real traffic as older,
  /// until then. The skew the separation tolerates is smaller:
  /// horizon.neighbour_allowance.clock_skew.
  double max_traffic_ahead = 1.0;
  /// What comparing a message's sent time with the latest state's cannot resolve (s): the
  /// states' period (100 Hz) and their transport. Traffic timed ahead of this vehicle's
  /// clock by more than clock_skew plus this is counted (clock_ahead()) and logged: the
  /// two clocks differ by more than the separation allows for.
  double clock_resolution = 0.02;
  /// The physical envelope of a vehicle state: outside it a state is rejected (and
  /// forgotten). Position: within the terrain's distance field box plus the margin (m),
  /// or within +-position_limit where there is no terrain.
  struct Envelope {
    double position_margin = 50.0;
    double position_limit = 1e4;
    double max_speed = 60.0;  ///< m/s
    double max_rate = 20.0;   ///< rad/s, each body axis
    /// Reported controls may exceed the vehicle's bounds by this fraction of each range.
    double control_margin = 0.1;
  } envelope;

  /// Empty when every field (the horizon's included) is in range; else the first that is
  /// not, with its range. PlannerService checks it: with options that fail it, every cycle
  /// publishes a status with the message and no plan.
  std::string validate() const;
};

/// The options dmoc-planner --lockstep runs with: no wall-clock deadlines (iteration caps
/// bound every solve), so that a run is reproducible and playback can recompute it.
inline ServiceOptions lockstep_options(ServiceOptions options) {
  options.horizon.replan_deadline = std::numeric_limits<double>::infinity();
  options.horizon.first_window_deadline = std::numeric_limits<double>::infinity();
  options.horizon.full_deadline = std::numeric_limits<double>::infinity();
  options.horizon.full_deadline_with_neighbours = std::numeric_limits<double>::infinity();
  // A solve takes no time on the vehicle's clock: plans land when they are made.
  options.full_lead_factor = 0.0;
  options.full_lead_min = 0.0;
  return options;
}

/// How a window replan recovers after `failures` failed replans in a row, or with the state
/// `far` from the plan: to convergence from the plan flown after failures_before_converged,
/// from the full plan after failures_before_scratch (or far).
planner::Recovery window_recovery(int failures, bool far, const ServiceOptions& options);

/// Where plans, statuses and log lines go (LCM and stderr in the daemon).
struct ServiceOutput {
  std::function<void(const plan_t&)> plan;
  std::function<void(const planner_status_t&)> status;
  std::function<void(const traffic_t&)> traffic;         ///< every plan flown, for the neighbours
  std::function<void(int level, const char* text)> log;  ///< 0 error, 1 warn, 2 info, 3 debug
};

class PlannerService {
 public:
  /// scenario must outlive the service (its field and map are used by reference).
  PlannerService(const ServiceOptions& options, config::Scenario& scenario, ServiceOutput output);

  // Raw message bytes as received; anything undecodable or invalid is rejected with a log
  // line and changes nothing.
  void on_state(const void* data, int size);
  void on_goal(const void* data, int size);
  void on_map(const void* data, int size);
  /// A neighbour's traffic: kept as its latest plan (this vehicle's own is ignored).
  void on_traffic(const void* data, int size);

  /// One planning cycle at time t_us (replan, exact check, publish plan and status, then
  /// the real-time preparation of the next cycle's step).
  void cycle(std::int64_t t_us);
  /// Lockstep: runs a cycle when the latest state's time has reached the next cycle time
  /// (the first state starts the schedule). Returns true when it ran one.
  bool cycle_on_state_time();

  bool has_state() const { return has_state_; }
  std::int64_t state_utime() const { return state_utime_; }
  std::int64_t goal_id() const { return goal_id_; }
  ServiceMode mode() const { return mode_; }
  const planner::RecedingHorizonPlanner& planner() const { return *planner_; }
  /// Full plans made again around a neighbour with the right of way (the priority rule).
  int yields() const { return yields_; }
  /// Full plans made ahead dropped before their start by the check again against the
  /// traffic heard since.
  int dropped_ahead() const { return dropped_ahead_; }
  /// Traffic messages timed further ahead of this vehicle's clock than the tolerated skew
  /// (clock_skew + clock_resolution): a clock skew beyond it, measured.
  long clock_ahead() const { return clock_ahead_; }
  /// The delay check the windows are made ahead by now (s; commit_delay, measured or
  /// set), with or without neighbours.
  double commit_delay() const;
  /// Windows made ahead dropped before their start (a subset of dropped_ahead()).
  int dropped_windows() const { return dropped_windows_; }

 private:
  Vector3 clear_of_terrain(const Vector3& p) const;
  void publish_traffic(std::int64_t t_us, const planner::ReplanResult& result);
  void separation_gate(double t, bool full, planner::ReplanResult& result);
  Vector3 stopping_point(const Vector3& p, const Vector3& v) const;
  void log(int level, const char* format, ...) const;
  /// What the guide did for a full plan, when there is something to say.
  void log_guide(const planner::GuideResult& guide) const;
  void publish_status(planner_status_t& status, std::int32_t code, const char* text);
  void prepare_next(double t);
  /// The lead of the next full plan, to a goal or a hold (ServiceOptions::full_lead_*).
  double full_lead(bool goal) const;
  // The steps of a cycle: a fresh state (else a status says why), the mode's decision (false:
  // the plan made ahead has not started), the solve, the exact gate, the status, publishing.
  bool fresh_state(std::int64_t t_us, planner_status_t& status);
  bool decide(std::int64_t t_us, double t);
  /// The plan checked comes within d_v of a neighbour before now + stop_within.
  bool soon_below_d_v(double t, const planner::SeparationCheckResult& check,
                      const planner::ReplanResult& result) const;
  bool full_plan_yields(double t);
  /// Check-recheck of a plan made ahead: still clear of the neighbours heard since it was
  /// made, or dropped (the plan before it goes on) and false.
  bool pending_plan_clear(double t);
  /// No goal: the target is a hold at p (goal id 0, no arrival time).
  void set_hold_target(const Vector3& p, double yaw);
  void begin_hold(const Vector3& p, double yaw);
  planner::ReplanResult solve_full(std::int64_t t_us, double t,
                                   std::chrono::steady_clock::time_point start,
                                   planner_status_t& status);
  planner::ReplanResult solve_window(double t, bool far, planner_status_t& status);
  /// The exact check of the plan to publish: a new plan that fails it falls back. Returns
  /// the published plan's exact clearance (-1 without a map).
  double exact_gate(double t, bool full, planner::ReplanResult& result);
  void log_terrain_changes(const planner::ExactCheckResult& exact);
  void status_text(const planner_status_t& status, const planner::ReplanResult& result,
                   char (&text)[planner_status_t::TEXT_SIZE]) const;
  void publish(std::int64_t t_us, const planner::ReplanResult& result, double min_clearance,
               const char* text, planner_status_t& status);
  /// A cycle while the plan made ahead has not started: the same plan published again.
  void publish_pending(planner_status_t& status, std::int64_t t_us, double t);
  bool plausible_time(std::int64_t utime);
  /// Empty when the state is inside the envelope, else the reason.
  std::string outside_envelope(const ContinuousState& state, const vehicle_state_t& message) const;

  ServiceOptions options_;
  std::string options_error_;
  config::Scenario& scenario_;
  ServiceOutput output_;
  std::unique_ptr<planner::RecedingHorizonPlanner> planner_;
  ContinuousState state_;
  Vector3 hold_ = Vector3::Zero();  ///< the last point held (station keeping)
  double hold_yaw_ = 0.0;
  bool has_hold_ = false;
  Vector2 applied_u_ = Vector2::Zero(), applied_alpha_ = Vector2::Zero();  ///< with state_
  bool tracking_plan_ = false;  ///< state_'s vehicle tracks the plan (MODE_TRACKING)
  std::int64_t state_utime_ = 0, plan_id_ = 0, goal_id_ = 0, next_cycle_ = 0;
  ServiceMode mode_ = ServiceMode::idle;
  int failures_ = 0;                      // consecutive cycles without a new plan
  std::int64_t prepare_us_ = 0;           // the last preparation (real time)
  std::int64_t clock_candidate_ = 0;      // the last state that broke time order
  int clock_streak_ = 0;                  // such states in a row that agree
  long prepare_allocations_ = 0;          // heap allocations during it
  int goal_attempts_ = 0;                 // failed full plans for the current goal
  double goal_first_failure_ = -1.0;      // when its attempts first all failed (-1: not yet)
  double goal_retry_at_ = -1.0;           // holding until then, then planning it again
  bool refused_with_neighbours_ = false;  // the last goal found no safe plan among them
  // A goal without a safe plan: waiting to try again, or refused among neighbours.
  bool holding() const {
    return goal_retry_at_ > 0.0 || refused_with_neighbours_ || overflowing_ || unheard_;
  }
  bool has_state_ = false, has_plan_ = false;
  bool recovering_ = false;      ///< the last plan started inside d_s (logged on change)
  bool inside_terrain_ = false;  ///< the vehicle's hull is in the terrain (logged on change)
  double plan_start_ = 0.0;
  double min_clearance_ = -1.0;           // of the plan published last
  double full_solve_seconds_[2][4] = {};  // the last full plans' solve times: holds, goals
  long long full_solves_[2] = {};         // counts (only the last four are kept)
  Vector3 goal_ = Vector3::Zero();
  double goal_yaw_ = 0.0, goal_arrival_ = 0.0;  // arrival: s after goal_utime_, 0 none
  std::int64_t goal_utime_ = 0;
  plan_t plan_{};
  planner_status_t status_{};
  traffic_t traffic_in_{}, traffic_out_{};  // reserved: decoded and sent without allocating
  planner::NeighbourPlan neighbour_{};
  std::int64_t traffic_sequence_ = 0;
  bool right_of_way_heard_ = false;  // new traffic from a neighbour with the right of way
  bool neighbour_moved_on_ = false;  // a neighbour that stayed at its plan's end goes elsewhere
  double restage_at_ = 0.0;          // when a goal waited short of is tried again
  // A vehicle beyond the neighbours held (planner::kMaxNeighbours, all taken) was heard
  // then (s): it cannot be kept clear of, so the vehicle stops while it is heard.
  double unheld_heard_ = -1e9;
  bool overflowing_ = false;
  bool unheard_ = false;      // none of its neighbours heard for stale_after, not all lost
  double last_yield_ = -1e9;  // when the goal was last planned again around one
  int yields_ = 0, dropped_ahead_ = 0;
  long clock_ahead_ = 0;
  int dropped_windows_ = 0;
  // The neighbours' traffic lateness (s): the last kLatenesses messages, a ring.
  static constexpr int kLatenesses = 256;
  std::array<double, kLatenesses> lateness_{};
  mutable std::array<double, kLatenesses> lateness_sorted_{};  // commit_delay()'s scratch
  int latenesses_ = 0, next_lateness_ = 0;
  double clock_ahead_logged_ = -1e9;  // when the last skew beyond the tolerated was logged
  double min_separation_ = -1.0;      // of the plan published last, to any neighbour
};

}  // namespace dmoc::daemon
