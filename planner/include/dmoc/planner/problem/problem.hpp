// The direct optimal control problem (18) for the helicopter: its definition, the
// trajectory (the iterate, with R_k on SO(3)), and the layout of the tangent variables
// (the rows: constraint_rows.hpp).
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "dmoc/core/discrete_dynamics.hpp"
#include "dmoc/planner/problem/neighbours.hpp"

namespace dmoc::planner {

/// How the dynamics are transcribed (the rows of family `dynamics`, constraint_rows.hpp).
enum class Transcription {
  /// The discrete LDAP equations with tau = cay, (10), (16), (17): the paper's DMOC.
  cayley_dmoc,
  /// The discrete LDAP equations with tau = exp, (10), (12)/(13), (17).
  exponential_dmoc,
  /// Trapezoidal direct collocation of the continuous equations (3)-(8), on the group:
  /// R_{k+1} = R_k cay(h (Omega_k + Omega_{k+1}) / 2), and the trapezoid rule on p, v and
  /// I Omega. The velocities Omega_k, v_k are variables at every knot.
  trapezoidal,
  /// Hermite-Simpson direct collocation (separated form) of the same equations: knots
  /// 2s, 2s + 1, 2s + 2 are segment s's start, midpoint and end (N even, segments of 2h),
  /// with Simpson's rule and the Hermite midpoint on p, v, I Omega, and on the attitude in
  /// the chart xi_j = cay^-1(R_2s^T R_j) with xi' = dcay^-1(-xi) Omega. Velocities at every
  /// knot, as trapezoidal; the controls are quadratic over a segment.
  hermite_simpson,
};
const char* to_string(Transcription transcription);
/// The transcription whose to_string is `name`; false (transcription unchanged) if none.
bool transcription_named(std::string_view name, Transcription& transcription);
/// The names of all transcriptions, for messages: "cayley_dmoc, ... or hermite_simpson".
inline constexpr const char* kTranscriptionNames =
    "cayley_dmoc, exponential_dmoc, trapezoidal or hermite_simpson";
/// Omega_k and v_k are variables at every knot (the collocations).
inline bool has_knot_velocities(Transcription transcription) {
  return transcription == Transcription::trapezoidal ||
         transcription == Transcription::hermite_simpson;
}

/// Terminal orientation condition on R_N.
enum class TerminalRotation { full, yaw_only, free };

/// Relative half-width of the h box that holds a fixed duration.
inline constexpr double kDurationPlay = 1e-4;

/// Distance a held initial control keeps from the vehicle's bounds.
inline constexpr double kInitialControlPlay = 1e-3;

/// Boundary conditions (section IV). The velocities at both ends are by default the
/// instantaneous velocities at t_0 and t_N, matched through the discrete Legendre
/// transform with the half impulses f_0^- and f_{N-1}^+ (section IV's remark): a plan
/// from rest starts and ends at rest as the vehicle flies it. The paper's conditions in
/// (18), the average velocities of the first and last segments, are the option `false`.
struct BoundaryConditions {
  Matrix3 R_initial = Matrix3::Identity();
  Vector3 p_initial = Vector3::Zero();
  Vector3 Omega_initial = Vector3::Zero();     ///< Omega(0) (or Omega_0, see below)
  Vector3 velocity_initial = Vector3::Zero();  ///< v(0) (or (p_1 - p_0)/h, see below)
  /// true: Omega_initial and velocity_initial are the instantaneous velocities at t_0
  /// (f_0^-). false: the average velocities of the first segment, as in (18).
  bool exact_initial_velocity = true;
  /// true: Omega_final and velocity_final are the instantaneous velocities at t_N
  /// (f_{N-1}^+). false: the average velocities of the last segment, as in (18).
  bool exact_final_velocity = true;
  /// true: u_0 and alpha_0 are held at u_initial and alpha_initial (equality rows; values
  /// kept kInitialControlPlay inside the bounds), the controls applied when the plan
  /// starts, so that consecutive receding-horizon plans are continuous in the controls.
  bool fix_initial_controls = false;
  Vector2 u_initial = Vector2::Zero();
  Vector2 alpha_initial = Vector2::Zero();
  Vector3 p_final = Vector3::Zero();
  Vector3 Omega_final = Vector3::Zero();     ///< Omega(T) (or Omega_{N-1})
  Vector3 velocity_final = Vector3::Zero();  ///< v(T) (or (p_N - p_{N-1})/h)
  TerminalRotation terminal_rotation = TerminalRotation::full;
  Matrix3 R_final = Matrix3::Identity();  ///< used when full
  double yaw_final = 0.0;                 ///< used when yaw_only (body x axis heading)
};

/// J = h sum_k c_k w_u |u_k|^2 + w_alpha sum_k |alpha_{k+1} - alpha_k|^2 / h + w_T N h,
/// trapezoid weights c_0 = c_N = 1/2, c_k = 1 otherwise (the paper's cost); plus terms
/// outside it, each off at 0:
/// - w_Omega h sum_k |Omega_k|^2, angular-rate damping (receding-horizon windows use it,
///   since minimum effort alone leaves rates undamped between replans);
/// - w_du sum_k |u_{k+1} - u_k|^2 / h, the control rate: against controls that alternate
///   from knot to knot at coarse h;
/// - w_sideslip h sum_k s_k^2, s_k = e2 . R_k^T (p_{k+1} - p_k) / h, the body-lateral
///   velocity: a heading preference, the nose along the flight path (not sideways).
struct CostWeights {
  double w_u = 1.0;
  double w_alpha = 1.0;
  double w_T = 0.0;
  double w_Omega = 0.0;
  double w_du = 0.0;
  double w_sideslip = 0.0;
};

/// A vehicle's flight envelope (config: vehicle.limits), kept by the cost term
///   weight sum_k max(0, e_k)^2 over each limit set (> 0), with the excess
///   e_k = |Omega_k|^2 / Omega_max^2 - 1,  |p_{k+1} - p_k|^2 / (speed_max h)^2 - 1,
///   (cos tilt_max - R_k(2,2)) / (1 - cos tilt_max).
/// It is exactly zero inside the envelope, so a plan that stays inside is the plan of the
/// same problem without it; outside, the penalty pushes back without making any problem
/// infeasible (a start beyond a limit, a disturbance). A hard bound of the same quantity
/// (ProblemDefinition::Omega_max ...) makes its envelope term redundant: set it to 0.
struct FlightEnvelope {
  double Omega_max = 0.0;  ///< rad/s; 0: none
  double speed_max = 0.0;  ///< m/s; 0: none
  double tilt_max = 0.0;   ///< rad, angle between body z and world z; 0: none
  /// Large against the cost of (18) (~10^3 for a 10 s flight), so plans that lean on a
  /// limit exceed it by a few percent of its value.
  double weight = 1e4;
  bool any() const { return Omega_max > 0.0 || speed_max > 0.0 || tilt_max > 0.0; }
};

/// A path to stay near, positions and headings, as the cost terms
///   weight h sum_k c_k |p_k - p_ref,k|^2 + heading_weight h sum_k c_k s_k^2,
///   s_k = (-sin psi_k, cos psi_k, 0) . R_k e1, the nose's part across the reference
///   heading psi_k (zero on it, at any pitch),
/// c_k the effort's quadrature weights, over knots 0..N. Receding-horizon windows follow
/// their full plan with it: a window that must only meet the full plan at its end defers
/// what the full plan does early (it lags it by metres along a fast flight), and, near the
/// goal where nothing else holds it, swings its nose.
struct PathReference {
  const Vector3* p = nullptr;   ///< N + 1 positions (m), not owned; must outlive the solver
  const double* yaw = nullptr;  ///< N + 1 headings (rad), not owned; null: no heading term
  double weight = 0.0;          ///< 1/(m^2 s), against the effort's N^2 s; 0: none
  double heading_weight = 0.0;  ///< 1/s; 0: none
  /// Present (its Hessian blocks are in the pattern, zero at weight 0).
  bool enabled() const { return p != nullptr; }
  bool heading_enabled() const { return yaw != nullptr; }
  bool any() const { return enabled() || heading_enabled(); }
};

/// Separation from other vehicles' broadcast plans (section VI's interaction constraints,
/// planned decentrally: each vehicle against its neighbours' latest plans). At knot k, at
/// time t_k = start_time + k h on the neighbours' clock, for each neighbour i:
/// |S (p_k - q_i(t_k))| >= distance + r_i, S = diag(1, 1, 1 / vertical_scale), q_i its
/// plan (held beyond its ends), r_i its hull's radius: below and above a vehicle (its
/// downwash) the distance is vertical_scale times longer; r_i grows by the neighbour's
/// allowance at t_k (past its plan's end, or silent). `capacity` rows per knot, fixed with
/// the problem's structure; rows beyond the neighbours held are constant (1) and inactive.
/// Elastic in solves with an elastic penalty, like the terrain rows.
struct Separation {
  int capacity = 0;
  const Neighbours* neighbours = nullptr;  ///< not owned; must outlive the solver
  double start_time = 0.0;                 ///< t_0 (s)
  double distance = 1.0;                   ///< d_v plus this vehicle's hull radius (m)
  double vertical_scale = 2.0;
  double now = 0.0;  ///< the planner's time (s): the neighbours' messages' age
  NeighbourAllowance allowance{};
  /// Where neighbour i is planned around: at q_i(t_k) + offset[i], constant over a solve,
  /// with |S offset[i]| added to the distance (so |S (p_k - q_i)| >= distance + r_i still
  /// holds). The passing rule's bias (RecedingHorizonOptions::passing_offset); 0: none.
  std::array<Vector3, kMaxNeighbours> offset{};
  /// Added to neighbour i's distance besides |S offset[i]| (m), constant over a solve: what
  /// the pair can close between knots (half a segment at their relative speed).
  std::array<double, kMaxNeighbours> sweep{};
  /// Neighbours not planned around here (their rows vacant, and the check skips them):
  /// those without right of way over this vehicle, in a full plan.
  std::array<bool, kMaxNeighbours> ignored{};
  /// What the pair closes between knots, from the iterate itself (full plans): each row's
  /// distance grows by half its segment's relative motion,
  /// w_k = |S ((p_{k+1} - p_k) - h q_i'(t_k))|_eps / 2 (the last knot: its segment before),
  /// in place of a constant guess of it in `sweep`: a neighbour flying alongside costs no
  /// extra distance, a head-on one half their closing per segment. The row at k < N also
  /// keeps what the neighbour's allowance grows over the half segment ahead,
  /// h A'(t_k) / 2 + h^2 A''(t_k) / 8 (past its plan's end; A between knots is then held).
  bool segment_sweep = false;
  /// Each row is multiplied by this: with an elastic penalty rho a metre of violation costs
  /// scale rho, which must outweigh what tracking a reference through a neighbour gains.
  double scale = 1.0;
  bool enabled() const { return capacity > 0; }
  /// S's diagonal.
  Vector3 downwash() const { return {1.0, 1.0, 1.0 / vertical_scale}; }
  /// What |S (p - q_i(t) - offset[i])| must reach for the neighbour held in slot i at time t:
  /// distance + r_i + A_i(t) + |S offset[i]| + sweep[i]; A_i's first and second
  /// t-derivatives when asked for.
  double required(int i, double t, double* rate = nullptr, double* curvature = nullptr) const;
  /// S (p - q_i(t) - offset[i]): how far p is from neighbour i at time t, scaled.
  Vector3 apart(int i, const Vector3& p, double t) const;
  /// |apart(i, p, t)| < required(i, t) + extra: p is inside what neighbour i may reach.
  bool within_reach(int i, const Vector3& p, double t, double extra = 0.0) const {
    return apart(i, p, t).norm() < required(i, t) + extra;
  }
};

/// A spherical obstacle: |p_k - center| >= radius at every knot.
struct SphereObstacle {
  Vector3 center = Vector3::Zero();
  double radius = 0.0;
};

/// Recovery of a bound the fixed initial knot violates: `shortfall` at knot 0, falling as
/// 1 - s^2 (s = k / K, a climb-out at constant acceleration from rest) to zero at knot
/// K = recovery_fraction N.
inline double recovery_allowance(double shortfall, double recovery_fraction, double k, int N) {
  if (!(shortfall > 0.0)) return 0.0;
  const double s = std::min(1.0, k / std::max(1.0, recovery_fraction * N));
  return shortfall * (1.0 - s * s);
}

/// An analytic floor z >= amplitude sin(frequency_x x) cos(frequency_y y) + offset, less
/// recovery_allowance(shortfall, recovery_fraction, k, N) at knot k (0: none).
struct AnalyticFloor {
  bool enabled = false;
  double amplitude = 0.0;
  double frequency_x = 0.0;
  double frequency_y = 0.0;
  double offset = 0.0;
  double shortfall = 0.0;
  double recovery_fraction = 0.25;
  double height(double x, double y) const;
};

inline constexpr int kMaxSphereObstacles = 16;
inline constexpr int kMaxGuessWaypoints = 64;

/// The initial guess: p along start -> waypoints -> goal, R = R_initial, Omega = 0, hover
/// thrust, h = duration / N clipped to its bounds. Without waypoints this is the straight
/// line of the scenarios. Timing along the path: acceleration = 0 spaces the knots
/// evenly by arc length (p_0 = p_1 and p_{N-1} = p_N); acceleration > 0 flies it rest to
/// rest at constant acceleration, cruise and deceleration (a trapezoidal speed profile
/// over N h; triangular, with a higher acceleration, when N h is too short for it).
struct InitialGuess {
  double duration = 5.0;
  std::array<Vector3, kMaxGuessWaypoints> waypoints{};
  int waypoint_count = 0;
  double acceleration = 0.0;  ///< m/s^2 (0: even spacing)
};

class SignedDistanceField;

/// Terrain clearance (section V): for every body sphere (vehicle.body.spheres) at every
/// knot, and at segment midpoints when at_midpoints, phi(centre) - radius - d_s >= 0.
struct TerrainClearance {
  const SignedDistanceField* field = nullptr;  ///< not owned; must outlive the solver
  double safety_distance = 0.5;                ///< d_s (m)
  bool at_midpoints = true;
  /// Recovery from inside d_s (the initial knot is fixed by the measurement): d_s is
  /// lowered by recovery_allowance(shortfall, recovery_fraction, k, N). 0: none.
  double shortfall = 0.0;
  double recovery_fraction = 0.25;
  bool enabled() const { return field != nullptr; }
  /// d_s at (fractional) knot k of N.
  double safety_at(double k, int N) const {
    return safety_distance - recovery_allowance(shortfall, recovery_fraction, k, N);
  }
};

struct ProblemDefinition {
  Transcription transcription = Transcription::cayley_dmoc;
  HelicopterParameters vehicle{};
  BoundaryConditions boundary{};
  CostWeights weights{};
  int N = 16;
  double h_min = 0.02;
  double h_max = 0.5;
  /// > 0: the duration T = N h is fixed to this (within kDurationPlay relative), e.g. a
  /// goal's arrival time; it overrides [h_min, h_max], which the caller should check
  /// duration / N against. 0: T is free.
  double duration = 0.0;
  /// true (with duration > 0): h is held at duration / N by an equality row instead of a
  /// narrow box, so a Newton step is not cut by a barrier on h (receding-horizon windows).
  bool hold_duration = false;
  /// Optional bounds (hard rows); a value <= 0 disables them.
  double Omega_max = 0.0;  ///< |Omega_k| <= Omega_max (rad/s)
  double tilt_max = 0.0;   ///< angle between body z and world z <= tilt_max (rad)
  double speed_max = 0.0;  ///< |p_{k+1} - p_k| / h <= speed_max on every segment (m/s)
  /// The vehicle's own limits, kept by a penalty that is zero inside them.
  FlightEnvelope envelope{};
  PathReference reference{};
  Separation separation{};
  std::array<SphereObstacle, kMaxSphereObstacles> spheres{};
  int sphere_count = 0;
  AnalyticFloor floor{};
  TerrainClearance terrain{};
  InitialGuess guess{};
  /// Optional ceiling z_k <= ceiling at every knot (+inf: none).
  double ceiling = std::numeric_limits<double>::infinity();
  /// Optional horizontal corridor x_min <= x_k <= x_max, y_min <= y_k <= y_max (4 rows
  /// per knot when enabled).
  struct Corridor {
    bool enabled = false;
    double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
  } corridor{};
};

/// True when every number of the definition that enters the NLP is finite, N >= 2 and
/// 0 < h_min <= h_max (and N even for Hermite-Simpson).
bool is_valid(const ProblemDefinition& problem);

/// The iterate: knots 0..N, Omega, h, and the transcription it belongs to. Storage is
/// sized for N_max once. DMOC: Omega_k is segment k's body rate (k < N) and v is unused;
/// collocation: Omega_k and v_k are the continuous velocities at knot k (k <= N).
struct Trajectory {
  std::vector<Knot> knots;
  std::vector<Vector3> Omega;
  std::vector<Vector3> v;
  double h = 0.1;
  int N = 0;
  Transcription transcription = Transcription::cayley_dmoc;

  Trajectory() = default;
  explicit Trajectory(int N_max) : knots(N_max + 1), Omega(N_max + 1), v(N_max + 1) {}
  int capacity() const { return static_cast<int>(knots.size()) - 1; }
  /// Omega and v are the velocities at the knots (collocation).
  bool knot_velocities() const { return has_knot_velocities(transcription); }
  /// Copies the first N + 1 knots without reallocating (capacity must suffice).
  void assign(const Trajectory& other);
  double duration() const { return N * h; }
};

/// Tangent variables, interleaved by knot so the KKT matrix is banded:
/// DMOC [delta_0 p_0 u_0 alpha_0 Omega_0 | delta_1 ... | delta_N p_N u_N alpha_N | h];
/// collocation [delta_0 p_0 u_0 alpha_0 Omega_0 v_0 | ... | ... Omega_N v_N | h].
struct VariableLayout {
  static constexpr int kKnotSize = 10;  // delta(3) p(3) u(2) alpha(2)
  static constexpr int kDelta = 0, kP = 3, kU = 6, kAlpha = 8, kOmega = 10, kV = 13;
  int N = 0;
  int stride = 13;     ///< 13: knot + Omega (DMOC); 16: knot + Omega + v (collocation)
  int last_knot = 10;  ///< variables of knot N: 10 (DMOC) or 16
  static VariableLayout of(Transcription transcription, int N) {
    const bool velocities = has_knot_velocities(transcription);
    return {N, velocities ? 16 : 13, velocities ? 16 : 10};
  }
  bool knot_velocities() const { return stride == 16; }
  int knot(int k) const { return stride * k; }
  int delta(int k) const { return knot(k) + kDelta; }
  int p(int k) const { return knot(k) + kP; }
  int u(int k) const { return knot(k) + kU; }
  int alpha(int k) const { return knot(k) + kAlpha; }
  int Omega(int k) const { return knot(k) + kOmega; }
  int v(int k) const { return knot(k) + kV; }
  int h() const { return stride * N + last_knot; }
  int size() const { return h() + 1; }
};

}  // namespace dmoc::planner
