// Receding-horizon replanning (the planner daemon's core, transport-free): a full plan to
// the goal (coarse-to-fine), then at every cycle a window that starts at the measured state
// (advanced by the expected latency) and ends on the full plan, or at rest at the goal once
// the goal is within the window. Windows are solved by a real-time iteration (default: one
// Newton step per cycle, prepared before the state arrives, then re-integrated exactly) or
// to convergence. Every replan is bounded and always yields a plan: the new one, the
// previous one shifted, or a hover plan, with the reason. Buffers are sized at construction.
#pragma once

#include <memory>
#include <string>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/horizon/disturbance_estimator.hpp"
#include "dmoc/planner/horizon/fallback_plan.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/verify/defect_check.hpp"

namespace dmoc::planner {

/// How window replans are solved.
enum class WindowMode {
  real_time,  ///< one SQP step per cycle (preparation + feedback), re-integrated exactly
  converged,  ///< the interior point to convergence (bounded by the deadline and a cap)
};
const char* to_string(WindowMode mode);
/// Parses "real_time"/"rti" or "converged"; false otherwise.
bool parse_window_mode(const char* text, WindowMode& mode);

/// What sizes the planner's workspace and shapes its problems: fixed at construction.
struct RecedingHorizonStructure {
  WindowMode window_mode = WindowMode::real_time;
  int full_N = 64;      ///< knots of the full plan to the goal (2 to 4096)
  int horizon_N = 40;   ///< knots of a window replan (2 to 4096)
  double window = 3.0;  ///< window length (s)
  /// Full plans above the continuous-time defect tolerance are solved again at 2 full_N.
  bool refine_full_plans = true;
  /// Neighbours the windows keep apart from (separation rows per knot for the first this
  /// many held, up to kMaxNeighbours); 0: a vehicle alone, no rows.
  int max_neighbours = 0;
  /// Every solve's, preparation's and feedback's time by category in its summary
  /// (SolverOptions::profile).
  bool profile = false;

  /// Empty when every field is in range; else the first that is not, with its range.
  std::string validate() const;
};

/// How the planner solves, estimates and recovers: deadlines, margins, gains, barriers.
struct RecedingHorizonTuning {
  double latency = 0.01;  ///< state-to-actuation delay compensated (s)
  /// A stop (and every hover fallback of a moving vehicle) brakes its horizontal velocity
  /// along itself at this deceleration (m/s^2; held below the tilt bound, and over at least
  /// 1 s: a slow vehicle brakes gently) and its vertical one apart (a sink within 0.25 s),
  /// then hovers where it comes to rest: the plan is where the vehicle will be, for the
  /// exact checks and the neighbours.
  /// A service's hold begun in flight is at that point too.
  double stop_deceleration = 4.0;
  double replan_deadline = 0.04;  ///< per window replan (s)
  /// The first window from a full plan (another resolution: refined to convergence, ~13
  /// iterations) may take this long (s): meanwhile the vehicle flies the full plan, which
  /// is checked; cut at replan_deadline on a loaded machine, such windows failed in a row.
  double first_window_deadline = 0.15;
  double full_deadline = 2.0;  ///< per full plan (s), its refinement included
  /// Per full plan while neighbours are held (s; at most full_deadline): a full plan
  /// blocks the windows, and the traffic they answer, for as long as it takes.
  double full_deadline_with_neighbours = 0.3;
  /// The continuous-time defect check of every full plan (defect_check.hpp); one above
  /// its tolerances is solved again at 2 N (half the h range, the same durations) when
  /// refine_full_plans, within what is left of full_deadline, and replaced when that
  /// converges. ReplanResult::defect says where the plan flown stands.
  DefectCheckOptions defect{};
  /// Offset-free tracking: a constant world force (wind, mass error, air drag at the
  /// current speed) is estimated from successive measured velocities and the commanded
  /// forces, low-pass filtered with this time constant (s; 0 disables), bounded by
  /// disturbance_max * m g, and added to the model of every solve
  /// (HelicopterParameters::external_force). The bound is 1 g: the simulated air's drag
  /// (0.2 N per m/s) is 0.92 g at 45 m/s, which the estimate carries on a fast flight.
  double disturbance_time_constant = 0.5;
  double disturbance_max = 1.0;
  /// A vehicle that tracks the plan with its own controller (set_applied_controls with
  /// tracking) is replanned from the plan's state, not the measured one, while it is
  /// within these of it (m, m/s; 0 disables): the vehicle's controller then sees, and
  /// removes, its own error (its integrator unwinds); plans restarted at the measured state
  /// hid the error from it, and the vehicle stopped short of goals. Farther off, the
  /// measured state, as for a vehicle flying open loop.
  double plan_start_position_tolerance = 0.5;
  double plan_start_velocity_tolerance = 1.0;
  /// Full plans for such a vehicle are made ahead: they start full_lead s (at least the
  /// latency) after the state's time, from the flown plan's state then, and the vehicle
  /// flies its plan until then (set it to the expected solve time: a full plan that lands
  /// before it starts takes over without a jump of the reference; one that took longer
  /// lands late by the difference only, as every plan did from the measured state).
  double full_lead = 0.0;
  /// Windows for such a vehicle are made ahead too, by this (s) beyond the latency, from
  /// the flown plan's state then (a vehicle off its plan is replanned at once, from its
  /// measured state): the delay check of a fleet's commit protocol, during which the
  /// caller checks the window again against the traffic that arrives (its service's
  /// pending_plan_clear) before it is flown. 0: none (a vehicle alone).
  double window_lead = 0.0;
  /// Integral action on the goal: once the full plan has ended and the vehicle is within
  /// goal_integral_radius (m) of the goal and slower than goal_integral_speed (m/s), the
  /// windows' terminal position is moved by goal_integral_gain (1/s) times the integrated
  /// error (limited to goal_integral_limit m), so that what the disturbance estimate misses
  /// leaves no steady offset at the goal (a 3 s window alone holds ~0.4 m off in the
  /// default weather). 0 disables. The speed gate is anti-windup: integrated while the
  /// vehicle still swings past the goal, the correction builds up against the return.
  double goal_integral_gain = 0.3;
  double goal_integral_radius = 2.0;
  double goal_integral_speed = 0.3;
  double goal_integral_limit = 0.5;
  /// Windows of a vehicle that tracks its plans (set_applied_controls) follow the full
  /// plan, its positions (1/(m^2 s)) and headings (1/s), as a PathReference; recovery
  /// solves do not. A window that only had to meet the full plan at its end would defer
  /// what the full plan does early, fly metres behind it and, near the goal, swing its
  /// nose. 0: windows only meet it at their end.
  double track_weight = 4000.0;
  double track_heading_weight = 100.0;
  /// The reference starts where the vehicle is and returns to the full plan with the time
  /// constant max(track_return_time (s), sqrt(offset / track_return_acceleration (m/s^2))).
  double track_return_time = 0.3;
  double track_return_acceleration = 1.0;
  /// w_Omega of the window problems: damps angular rates that minimum effort leaves free.
  double rate_weight = 1.0;
  /// Constraint tightening of the tilt bound (when the scenario sets one, rad): windows,
  /// and full plans from a moving measured state (a restart, a recovery), may tilt this
  /// much more than the nominal plans, which are made within tilt_max from rest or from
  /// the plan flown. A nominal plan at its bound in a bend leaves a disturbed vehicle no
  /// room to correct; a vehicle that braked on its own at speed may need more to stop.
  double tilt_margin = 0.175;
  /// The same for the speed bound (when the scenario sets one), as a fraction: windows may
  /// fly this much faster than the nominal plans. A nominal plan at speed_max leaves a
  /// vehicle that lags it no way to catch up with the window's end on it: at 45 m/s over
  /// ridges_1km, windows failed in runs of 10 (see README, "Your own DEM in one command").
  double speed_margin = 0.1;
  /// Window termination (scaled, as SolverOptions): the dynamics stay at the solver's
  /// primal tolerance (1e-8); optimality is relaxed to IPOPT's acceptable levels, since the
  /// next replan refines it 50 ms later (saves ~3 of 13 iterations on the canyon).
  double window_dual_tolerance = 1e-4;
  /// Barrier at the start of a window solve warm-started from the previous window (the
  /// measured state is off that plan), and from the full plan (a resampled solution).
  double window_mu = 1e-5;
  double refine_mu = 1e-2;
  /// The largest barrier of a real-time step (it follows the complementarity below this).
  double real_time_mu = 1e-5;
  double window_complementarity_tolerance = 1e-6;
  /// Added to d_s in every solve: the distance field lower-bounds the exact distance only
  /// approximately, and plans are checked exactly against d_s before they are flown.
  double clearance_margin = 0.05;
  /// Added to d_s in full plans on top of clearance_margin. Windows end on the full plan;
  /// where it rides its terrain rows, their real-time steps (rows linearized, plans
  /// re-integrated) come a few cm inside them. In the canyon with refined full plans
  /// (closer to the walls), 16-23 of 520 windows failed the exact check without it, 2-4
  /// with it (0-1 unrefined).
  double reference_clearance_margin = 0.05;
  /// Separation from the neighbours (Separation): d_v hull to hull (m), checked exactly;
  /// the windows' rows ask for d_v + this vehicle's hull radius + separation_margin
  /// between its origin and each neighbour's bounding sphere, in the downwash metric
  /// (vertically separation_vertical_scale times as far); each neighbour grown by its
  /// allowance.
  double separation_distance = 1.0;
  double separation_margin = 0.05;
  double separation_vertical_scale = 2.0;
  NeighbourAllowance neighbour_allowance{};
  /// The passing rule (the rules of the air): each neighbour is planned around as if it
  /// were passing_offset (m) to the left of the pair's relative motion, horizontally
  /// (Separation::offset; full strength from passing_speed m/s of relative speed, less
  /// below it). Two vehicles head on both turn right and pass left side to left side; in
  /// a crossing, the one with the other on its right passes behind it. Without it a
  /// symmetric meeting is a saddle: the windows cannot choose a side. 0: none.
  double passing_offset = 0.5;
  double passing_speed = 1.0;
  /// The windows' separation rows are scaled by this (Separation::scale): at the elastic
  /// penalty a metre of violation at one knot costs ~30 times what tracking the full plan
  /// 2.4 m off it (d_v and both hulls) saves there.
  double separation_scale = 30.0;
  /// The windows' reference (the full plan) is moved this far (m) beyond the rows'
  /// distance out of any neighbour it runs through, and the window's end with it.
  double separation_cushion = 0.5;
  /// This vehicle's id (0: alone). The priority rule: a neighbour that holds, or has a
  /// lower id, has the right of way; full plans keep clear of those neighbours' plans (hard rows),
  /// not of the others', which must keep clear of this one's. Windows keep clear of every
  /// neighbour.
  int vehicle_id = 0;
  /// Added to d_v in full plans' rows (m): what windows may stray from their full plan.
  double full_separation_margin = 0.5;
  /// A goal where a neighbour with the right of way holds is flown to short of it: to the
  /// point on the way in, outside what that neighbour may reach, where the vehicle waits
  /// (staged()) until its service tries the goal again. In a swap each vehicle's goal is
  /// where the other is: refused, both waited, and the one that went first was turned back
  /// by the other's hold. false, or a neighbour merely at rest at its plan's end there
  /// (about to leave, say): such a goal is refused at once.
  bool stage_taken_goals = true;
  /// Exact-penalty (L1 + L2) terrain rows in window solves (SolverOptions::elastic_*): a
  /// window near the terrain is never infeasible; the exact check decides what is flown.
  double elastic_penalty = 1e3;
  double elastic_quadratic = 1.0;
  /// Real-time iteration: the prepared window is used when its start is within this of
  /// the state's time + latency (s, and not in the past); otherwise it is prepared again
  /// inside the replan.
  double prepared_time_tolerance = 0.025;
  /// A re-integrated real-time plan must end within this of the window's terminal
  /// position (m), or it is not flown.
  double terminal_tolerance = 2.0;
  /// Full plans to goals other than the scenario's (or to it, when the scenario gives no
  /// route) start from the global guide's route (global_guide.hpp); when it finds none,
  /// or use_guide is false, from the straight line at ~4 m/s.
  bool use_guide = true;
  GuideOptions guide{};

  /// Empty when every field is in range; else the first that is not, with its range.
  std::string validate() const;
};

/// The planner's options: its structure and its tuning, each checked by validate(), which
/// the planner's constructor calls (a planner given invalid options refuses every goal and
/// replan with the message as its reason).
struct RecedingHorizonOptions : RecedingHorizonStructure, RecedingHorizonTuning {
  std::string validate() const;
};

enum class PlanSource { new_plan, previous_shifted, hover, none };
const char* to_string(PlanSource source);

/// How a window replan recovers after failures (RecedingHorizonPlanner::replan).
enum class Recovery {
  none,            ///< the mode's usual replan (a real-time step, or a warm converged solve)
  converged,       ///< solved to convergence, warm from the plan flown (not the SQP iterate)
  from_full_plan,  ///< solved to convergence from the full plan (the vehicle left its plan)
};

struct ReplanResult {
  PlanSource source = PlanSource::none;
  SolveSummary summary;
  /// Real-time plans after re-integration: the largest Newton residual of (16) and the
  /// distance of the plan's end from the window's terminal position (m).
  double dynamics_residual = 0.0;
  double terminal_miss = 0.0;
  bool prepared = false;  ///< real time: the feedback used a factor prepared in advance
  /// Full plans: the continuous-time defect of the plan delivered, and whether it is a
  /// refinement at 2 N (summary: the totals over both solves).
  DefectCheckResult defect{};
  bool refined = false;
  /// Full plans: the guide's route (not_run for the scenario's own route).
  GuideResult guide{};
  double start_time = 0.0;  ///< time (s) of the plan's first knot
  const char* reason = "";  ///< why a fallback was used
};

/// Plans are Cayley DMOC whatever base.transcription says (its real-time steps re-integrate
/// the discrete equations (10)-(17)).
class RecedingHorizonPlanner {
 public:
  /// base: vehicle, weights, bounds, obstacles and terrain; its N and boundary conditions
  /// are replaced per solve.
  RecedingHorizonPlanner(const ProblemDefinition& base, const RecedingHorizonOptions& options);

  /// A new goal (rest at p with heading yaw): a full plan from the state at time t,
  /// arriving after `arrival` s (0: the optimal duration). A goal that cannot be planned
  /// (an arrival the h range cannot meet, a failed solve) is refused with a reason, and the
  /// vehicle goes on along the plan it flies while that lasts (hover after): an instant
  /// hover demanded of a fast or turning vehicle is a jump its controller may not follow.
  ReplanResult set_goal(const Vector3& p, double yaw, const ContinuousState& state, double t,
                        double arrival = 0.0);
  /// A window replan from the state measured at time t. Allocation-free after the first.
  /// recovery: after failed replans, solve to convergence warm from the plan flown (e.g.
  /// real-time steps whose re-integration missed the window's end), or from the full plan
  /// (the vehicle left its plan; also done after a hover fallback). Recovery solves have
  /// first_window_deadline: meanwhile the vehicle flies the previous plan.
  ReplanResult replan(const ContinuousState& state, double t, Recovery recovery = Recovery::none);
  /// Real-time iteration, preparation phase (call right after publishing): linearizes and
  /// factorizes the window that starts at t_next + latency, t_next being the next replan's
  /// time. Needs no state. Does nothing in converged mode, without a goal or after a hover.
  /// Allocation-free. Returns the preparation's summary (status real_time_step when ready).
  SolveSummary prepare(double t_next);
  bool prepared() const { return prepared_; }

  /// The caller's check (e.g. exact clearance) refused the plan just made at time t: go
  /// back to the plan flown before it, shifted, or hover. Allocation-free.
  ReplanResult reject_new_plan(const ContinuousState& state, double t, const char* reason);
  /// A plan that stops: the hover plan at the vehicle's position (the last resort when the
  /// plan flown instead of a rejected one fails a check too). Source hover.
  ReplanResult stop(const ContinuousState& state, double t, const char* reason);

  /// The controls the vehicle reports applying with the next state (its flight
  /// controller's output: the plan's controls plus its feedback). The disturbance estimate
  /// of that state then uses them; without them it uses the plan's controls, which counts
  /// any feedback of the vehicle's own as disturbance (and a vehicle integrator and this
  /// estimate would then wind against each other). Used by the next set_goal or replan.
  /// tracking: the vehicle tracks the current plan with its own controller (its controls
  /// are the plan's plus its feedback; see plan_start_position_tolerance).
  void set_applied_controls(const Vector2& u, const Vector2& alpha, bool tracking = true);

  /// RecedingHorizonOptions::full_lead for the next full plans (s).
  void set_full_lead(double seconds) { options_.full_lead = seconds; }
  /// RecedingHorizonOptions::window_lead for the next windows (s).
  void set_window_lead(double seconds) { options_.window_lead = seconds; }
  /// The plan is a window (not a full plan or a hover).
  bool plan_is_window() const { return origin_ == PlanOrigin::window; }
  /// The plan was made ahead and starts after a replan at t would (t + latency): the
  /// vehicle still flies the one before, and replanning now would undo it.
  bool plan_pending(double t) const;
  bool has_goal() const { return has_goal_; }
  /// RecedingHorizonOptions::validate() of the options given; when not empty the planner
  /// was built with the defaults' sizes, refuses every goal with this as its reason, and
  /// only hovers.
  const std::string& options_error() const { return options_error_; }
  /// The last goal whose plan was accepted (p, and its heading goal_yaw()).
  const Vector3& goal() const { return goal_; }
  double goal_yaw() const { return goal_yaw_; }
  /// The current disturbance estimate (N, world frame).
  const Vector3& disturbance() const { return estimator_.disturbance(); }
  /// The integral correction of the windows' terminal position at the goal (m).
  const Vector3& goal_correction() const { return estimator_.goal_correction(); }
  /// The plan to fly, starting at result.start_time.
  const Trajectory& plan() const { return plan_; }
  /// The fleet's latest plans (decoded by the caller, on this planner's clock): the next
  /// windows keep apart from them (max_neighbours). Neighbours::update's ordering.
  bool update_neighbour(const NeighbourPlan& plan) { return neighbours_.update(plan); }
  bool forget_neighbour(int vehicle_id) { return neighbours_.forget(vehicle_id); }
  const Neighbours& neighbours() const { return neighbours_; }
  /// The separation of plan() as its rows had it (start time, now, distances).
  const Separation& plan_separation() const { return window_problem_.separation; }
  /// The external force (HelicopterParameters::external_force) plan() was solved with.
  const Vector3& plan_external_force() const { return plan_force_; }
  const Trajectory& full_plan() const { return full_; }
  /// The priority rule: a neighbour with a lower id has the right of way over this vehicle
  /// (RecedingHorizonOptions::vehicle_id), and so does one that holds (no safe plan to its
  /// goal yet) while this one does not (`holding`): among vehicles that hold, the ids
  /// decide, so two that hold where each other's goals are cannot wait for each other.
  bool has_right_of_way(const NeighbourPlan& neighbour, bool holding) const;
  /// A goal within reach of a neighbour that `separation` keeps from (not ignored), where
  /// that neighbour stays (NeighbourPlan::stays_at_end): no plan can end there yet.
  bool goal_taken(const Vector3& goal, const Separation& separation) const;
  /// The last accepted plan ends short of its goal, where a neighbour stays
  /// (RecedingHorizonOptions::stage_taken_goals); goal() is where it waits.
  bool staged() const { return staged_; }
  /// Whether this vehicle holds (its traffic says so) for the full plans solved next: set
  /// by its service before set_goal.
  void set_holding(bool holding) { holding_ = holding; }
  /// Marks in `separation` the neighbours held without the right of way over this vehicle
  /// (holding or not) as ignored (all of them for vehicle 0, which has no identity in a
  /// fleet).
  void ignore_without_right_of_way(Separation& separation, bool holding) const;
  /// The separation rows of the full plan (the priority rule's: Separation::ignored).
  const Separation& full_plan_separation() const { return full_separation_; }
  double full_plan_start() const { return full_start_; }
  /// The solvers, for iteration callbacks and diagnostics.
  InteriorPointSolver& window_solver() { return *window_solver_; }
  CoarseToFineSolver& full_solver() { return *full_solver_; }

 private:
  void boundary_from_state(const ContinuousState& state, double dt, BoundaryConditions& b) const;
  void hover_plan(const ContinuousState& state, double t, ReplanResult& result);
  void observe(const ContinuousState& state, double t);
  /// The flown plan's state `ahead` s after t, when the vehicle tracks it and is close to
  /// it at t (plan_start_*_tolerance) and the plan lasts that long.
  bool plan_state(const ContinuousState& state, double t, double ahead,
                  ContinuousState& planned) const;
  /// The external force of every solve's model: the disturbance estimate.
  Vector3 model_force() const;
  void keep_previous();
  /// The window starting at `start` into window_problem_, its guess into candidate_ and the
  /// multipliers into the window solver; with a state (measured at t) its initial
  /// conditions, otherwise those predicted by the plan. Returns the warm barrier.
  double build_window(double start, bool scratch, const ContinuousState* state, double t,
                      Status& status, bool track = true);
  void window_reference(double start, ProblemDefinition& problem, bool track);
  void lead_reference(const ProblemDefinition& problem);
  Separation separation_head(double start, double t, double margin) const;
  void window_separation(double start, double t, ProblemDefinition& problem) const;
  void deconflict_reference(double start, ProblemDefinition& problem);
  // The first neighbour that keeps `goal` taken (goal_taken), or -1.
  int goal_taker(const Vector3& goal, const Separation& separation) const;
  // Where to wait for neighbour j staying at `goal`: on the way in from `from`, just
  // outside its reach and every other staying neighbour's; false when there is none.
  bool stage_point(const Vector3& goal, const Vector3& from, const Separation& separation,
                   Vector3& stage) const;
  void full_separation(double start, double t, ProblemDefinition& problem) const;

  void window_terminal(double start, ProblemDefinition& problem) const;
  void window_guess(double start, bool scratch, const Vector3& p_initial);
  ReplanResult replan_converged(const ContinuousState& state, double t, bool scratch,
                                bool recovering);
  ReplanResult replan_real_time(const ContinuousState& state, double t);
  /// plan_ = candidate_ (flown from start); iterate: the real-time SQP iterate it came from.
  void adopt_candidate(double start, ReplanResult& result, const Trajectory* iterate = nullptr);
  const Trajectory& warm_reference(bool scratch) const;
  void fall_back(const ContinuousState& state, double t, ReplanResult& result);
  // set_goal's steps: a refusal (no goal; the plan flown goes on), the goal's problem (its
  // start time returned), and its solve with the defect check and refinement.
  ReplanResult& refuse_goal(const ContinuousState& state, double t, const char* reason,
                            ReplanResult& result);
  double goal_problem(const Vector3& p, double yaw, const ContinuousState& state, double t,
                      ProblemDefinition& problem, bool& scenario_route);
  bool solve_goal(const ProblemDefinition& problem, ReplanResult& result);

  ProblemDefinition base_;
  std::string options_error_;  // options.validate() of the options given
  RecedingHorizonOptions options_;
  DisturbanceEstimator estimator_;  // the disturbance force and the goal integral
  std::unique_ptr<CoarseToFineSolver> full_solver_;
  std::unique_ptr<InteriorPointSolver> window_solver_;
  Separation full_separation_{};
  Trajectory full_, plan_, candidate_;
  FallbackPlan previous_;              // the plan flown before plan_
  Trajectory iterate_, next_iterate_;  // real-time SQP iterates (plan_ is iterate_ re-integrated)
  bool has_iterate_ = false;
  ProblemDefinition window_problem_;
  Neighbours neighbours_;
  Multipliers window_good_;                 // multipliers of the last window plan flown
  std::vector<Vector3> reference_plan_;     // the full plan at the window's knots
  std::vector<double> reference_plan_yaw_;  // and its headings
  std::vector<Vector3> reference_;          // the window's reference: those, led in from its start
  std::vector<double> reference_yaw_;
  bool following_ = false;           // the vehicle tracks its plan: windows follow the full plan
  double state_lead_ = 0.0;          // the window's start state is this far after the replan's t
  bool prepared_following_ = false;  // the prepared window's
  bool prepared_ = false;
  /// Why the last preparation failed (static text).
  const char* preparation_failure_ = "real-time preparation failed";
  double prepared_start_ = 0.0;
  PlanOrigin origin_ = PlanOrigin::hover;
  double full_start_ = 0.0, plan_start_ = 0.0;
  bool has_goal_ = false, has_plan_ = false;
  bool staged_ = false;
  bool holding_ = false;
  Vector3 goal_ = Vector3::Zero();
  double goal_yaw_ = 0.0;
  // The applied controls reported with the next state (for the disturbance estimate).
  Vector2 applied_u_ = Vector2::Zero(), applied_alpha_ = Vector2::Zero();
  bool has_applied_ = false, applied_tracking_ = false;
  Vector3 plan_force_ = Vector3::Zero();
};

}  // namespace dmoc::planner
