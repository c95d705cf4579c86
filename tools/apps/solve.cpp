// dmoc-solve: one-shot offline solve of a scenario file. Prints an iteration table and a
// summary; optionally writes the result as JSON. With --fleet, a fleet file's vehicles
// planned jointly (solve_fleet.cpp).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/planner/problem/plan_shape.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/refine/exact_repair.hpp"
#include "dmoc/planner/solver/reference/reference_solvers.hpp"
#include "dmoc/planner/verify/defect_check.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/process.hpp"
#include "solve_fleet.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

struct Options {
  std::string scenario;
  int N = 0;
  Backend backend = Backend::sqp;
  bool coarse_to_fine = false;
  int coarsest_N = 16;
  int max_iterations = SolverOptions{}.max_iterations;
  std::string end_conditions;  // empty: the scenario's
  std::string transcription;   // empty: the scenario's
  int refinements = 3;         // defect refinements (N doubled each), sqp only
  std::string json;
  bool quiet = false;
  bool no_guide = false;
  bool fleet = false;
  FleetSolveOptions fleet_options;
};

/// The command line; -1 to go on, else the exit code.
int parse(int argc, char** argv, Options& options) {
  process::CommandLine command_line(
      "dmoc-solve",
      "One-shot offline solve of a scenario: an iteration table, a summary, and optionally the "
      "result as JSON.");
  std::string solver = "sqp";
  command_line.positional("scenario", options.scenario,
                          "scenario YAML (a fleet YAML with --fleet)");
  command_line.option("--N", options.N, "knots (0: the scenario's)", 0, config::kMaxScenarioN);
  command_line.choice("--solver", solver, {"sqp", "ipopt", "nlopt"}, "the NLP solver");
  command_line.flag("--coarse-to-fine", options.coarse_to_fine, "solve 16 -> 32 -> ... -> N (sqp)");
  command_line.option("--coarsest", options.coarsest_N, "the coarsest level's knots", 4,
                      config::kMaxScenarioN);
  command_line.option("--max-iterations", options.max_iterations,
                      "iteration cap (per level with --coarse-to-fine)", 1, 100000);
  command_line.choice("--end-conditions", options.end_conditions, {"exact", "average"},
                      "velocities at both ends: instantaneous, through the discrete Legendre "
                      "transform (exact), or of the end segments as in the paper's (18) (average); "
                      "default: the scenario's (exact unless it says)");
  command_line.choice("--transcription", options.transcription,
                      {"cayley_dmoc", "exponential_dmoc", "trapezoidal", "hermite_simpson"},
                      "the dynamics' transcription: the paper's DMOC (cayley_dmoc), DMOC with the "
                      "exponential map (exponential_dmoc), or trapezoidal or Hermite-Simpson "
                      "collocation of the continuous equations (hermite_simpson: N even); "
                      "default: the scenario's (cayley_dmoc unless it says)");
  command_line.option("--refinements", options.refinements,
                      "a plan whose continuous-time defect is above 5 cm or 2 deg is solved again "
                      "at twice N, at most this many times (sqp; 0: none)",
                      0, 10);
  command_line.flag("--no-guide", options.no_guide,
                    "without waypoints in the scenario, start from the straight line instead of "
                    "the global guide's route");
  command_line.option("--json", options.json, "write the result here");
  command_line.flag("--quiet", options.quiet, "no iteration table");
  command_line.flag("--fleet", options.fleet,
                    "the YAML is a fleet: plan its vehicles (2 to 4, one goal each) jointly, "
                    "one NLP with pairwise separation rows (IPOPT), and each alone");
  command_line.option("--vehicles", options.fleet_options.vehicles,
                      "with --fleet: how many (0: the file's)", 0, 16);
  command_line.option("--seed", options.fleet_options.seed, "with --fleet: the circle's offsets");
  command_line.option("--separation", options.fleet_options.separation,
                      "with --fleet: d_v, hull to hull (m)", 0.0, 100.0);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  if (options.N == 1) {
    std::fprintf(stderr, "dmoc-solve: --N needs at least 2 knots\n");
    return 2;
  }
  options.backend = solver == "ipopt"   ? Backend::ipopt
                    : solver == "nlopt" ? Backend::nlopt
                                        : Backend::sqp;
  if (options.coarse_to_fine && options.backend != Backend::sqp) {
    std::fprintf(stderr, "dmoc-solve: --coarse-to-fine works with --solver sqp only\n");
    return 2;
  }
  return -1;
}

void print_row(const IterationInfo& i) {
  std::printf("%4d  %15.8e  %8.2e  %8.2e  %8.2e  %5.1f  %5s  %8.2e  %2d  %9.2f\n", i.iteration,
              i.cost, i.primal, i.dual, i.complementarity, std::log10(std::max(i.mu, 1e-300)),
              i.delta_w > 0.0
                  ? (std::to_string(static_cast<int>(std::lround(std::log10(i.delta_w))))).c_str()
                  : "-",
              i.step, i.line_search_trials, i.elapsed_ms);
}

struct Clearance {
  bool checked = false;
  ExactCheckResult result;
};

// Surface heights over the distance field's box for plots: on a grid of twice the field's
// resolution (at least 0.5 m), the highest zero crossing of the field along z, found by
// descending in half-voxel steps and interpolating linearly between the last free and the
// first occupied sample (a smooth surface, not voxel steps). A corridor's field: over its
// world box, null outside the corridor.
nlohmann::json heightmap(const SignedDistanceField& field) {
  const GridGeometry& g = field.grid();
  const double step = std::max(0.5, 2.0 * g.resolution);
  Vector3 low, high;
  g.world_bounds(low, high);
  const int nx = static_cast<int>((high.x() - low.x()) / step) + 1;
  const int ny = static_cast<int>((high.y() - low.y()) / step) + 1;
  nlohmann::json rows = nlohmann::json::array();
  for (int j = 0; j < ny; ++j) {
    nlohmann::json row = nlohmann::json::array();
    for (int i = 0; i < nx; ++i) {
      const double x = low.x() + i * step, y = low.y() + j * step;
      if (!g.contains(Vector3(x, y, low.z()))) {
        row.push_back(nullptr);
        continue;
      }
      double z = low.z();
      double above = high.z(), d_above = field.distance(Vector3(x, y, above));
      if (d_above <= 0.0) z = above;  // occupied to the top of the box
      for (double zz = high.z() - 0.5 * g.resolution; d_above > 0.0 && zz >= low.z();
           zz -= 0.5 * g.resolution) {
        const double d = field.distance(Vector3(x, y, zz));
        if (d <= 0.0) {
          z = zz + (above - zz) * (-d) / (d_above - d);
          break;
        }
        above = zz;
        d_above = d;
      }
      row.push_back(std::round(z * 1e3) / 1e3);
    }
    rows.push_back(row);
  }
  return {{"x0", low.x()}, {"y0", low.y()}, {"step", step}, {"z", rows}};
}

std::vector<double> values(const double* v, int n) {
  return std::vector<double>(v, v + n);
}

// The solve as JSON (nlohmann::json: names and paths are escaped; NaN or inf is null).
bool write_json(const std::string& path, const SolveSummary& s, const Trajectory& x,
                const std::string& scenario, Backend backend, const Clearance& clearance,
                const DefectCheckResult& defect, const ReplayResult& replay, const PlanShape& shape,
                const char* status, const SignedDistanceField* field, const char* end_conditions,
                Transcription transcription, const std::vector<int>& refined_from,
                const BodyGeometry& body) {
  nlohmann::json out = {{"scenario", scenario},
                        {"solver", to_string(backend)},
                        {"end_conditions", end_conditions},
                        {"transcription", to_string(transcription)},
                        {"status", status},
                        {"cost", s.cost},
                        {"T", x.duration()}};
  if (clearance.checked) {
    out["min_clearance"] = clearance.result.min_clearance;
    out["clearance_ok"] = clearance.result.ok;
    out["min_clearance_time"] = clearance.result.min_clearance_time;
    out["first_violation_time"] = clearance.result.first_violation_time;
  }
  out["N"] = x.N;
  out["refined_from_N"] = refined_from;  // the Ns whose defect was above the tolerance
  out["h"] = x.h;
  out["iterations"] = s.iterations;
  out["solve_ms"] = s.solve_ms;
  out["max_violation"] = s.max_violation;
  out["kkt_primal"] = s.primal;
  out["kkt_dual"] = s.dual;
  if (defect.status == Status::ok) {
    out["max_defect"] = {
        {"position_m", defect.max_position},   {"attitude_deg", defect.max_attitude * 180.0 / M_PI},
        {"velocity_m_s", defect.max_velocity}, {"rate_rad_s", defect.max_rate},
        {"segment", defect.worst_segment},     {"within_tolerance", defect.ok}};
  }
  if (replay.status == Status::ok) {
    out["open_loop_replay"] = {{"end_position_m", replay.end_position},
                               {"end_attitude_deg", replay.end_attitude * 180.0 / M_PI},
                               {"max_position_m", replay.max_position},
                               {"max_attitude_deg", replay.max_attitude * 180.0 / M_PI}};
  }
  out["plan_shape"] = {{"max_tilt_deg", shape.max_tilt * 180.0 / M_PI},
                       {"max_sideslip_m_s", shape.max_sideslip},
                       {"max_speed_m_s", shape.max_speed},
                       {"max_rate_rad_s", shape.max_rate},
                       {"u_psi_alternation", shape.u_psi_alternation},
                       {"alpha_r_alternation", shape.alpha_r_alternation},
                       {"u_psi_at_bound", shape.u_psi_at_bound}};
  if (field) out["terrain"] = heightmap(*field);
  nlohmann::json hull = nlohmann::json::array();  // body frame (m), for drawing the vehicle
  for (int i = 0; i < body.hull_vertex_count; ++i)
    hull.push_back(values(body.hull_vertices[i].data(), 3));
  out["body_hull"] = hull;
  nlohmann::json trajectory = nlohmann::json::array();
  for (int k = 0; k <= x.N; ++k) {
    const Knot& knot = x.knots[k];
    const Eigen::Quaterniond q(knot.R);
    const double quaternion[4] = {q.w(), q.x(), q.y(), q.z()};
    const Vector3 Omega = x.Omega[std::min(k, x.N - 1)];
    trajectory.push_back({{"t", k * x.h},
                          {"q", values(quaternion, 4)},
                          {"p", values(knot.p.data(), 3)},
                          {"Omega", values(Omega.data(), 3)},
                          {"u", values(knot.u.data(), 2)},
                          {"alpha", values(knot.alpha.data(), 2)}});
  }
  out["trajectory"] = trajectory;
  std::ofstream file(path);
  file << out.dump(2) << '\n';
  return static_cast<bool>(file);
}

int fail(const std::string& message) {
  std::fprintf(stderr, "dmoc-solve: %s\n", message.c_str());
  return 2;
}

// The command line's overrides of the scenario, checked; -1 to go on, else the exit code.
int apply_options(const Options& options, ProblemDefinition& problem) {
  if (options.N > 0) problem.N = options.N;
  if (!options.end_conditions.empty()) {
    problem.boundary.exact_initial_velocity = problem.boundary.exact_final_velocity =
        options.end_conditions == "exact";
  }
  if (!options.transcription.empty())
    planner::transcription_named(options.transcription, problem.transcription);
  if (const std::string problem_error = config::check_problem(problem); !problem_error.empty())
    return fail(problem_error);
  if (options.backend == Backend::nlopt && problem.N > 64)
    return fail("nlopt (dense SLSQP) is limited to N <= 64");
  return -1;
}

// The global guide's route when the scenario gives none.
void run_guide(const Options& options, config::Scenario& scenario) {
  ProblemDefinition& problem = scenario.problem;
  if (problem.guess.waypoint_count != 0 || !scenario.use_guide || options.no_guide) return;
  const GuideResult guide = plan_guide(problem, scenario.guide);
  if (guide.ok()) {
    std::printf(
        "guide          %s: %d waypoints, %.1f m, timed %.2f s, clearance %.2f m beyond the "
        "rows, %d samples, %.1f ms\n",
        to_string(guide.status), guide.waypoints, guide.length, guide.duration, guide.clearance,
        guide.samples, guide.milliseconds);
  } else {
    std::printf("guide          %s after %d samples, %.1f ms: from the straight line\n",
                to_string(guide.status), guide.samples, guide.milliseconds);
  }
}

// The solve's header line and the iteration table's columns; returns the end conditions.
const char* print_header(const Options& options, const config::Scenario& scenario) {
  const ProblemDefinition& problem = scenario.problem;
  // Collocation's end velocities are variables: its end conditions are exact.
  const bool collocation = planner::has_knot_velocities(problem.transcription);
  const bool exact = collocation || (problem.boundary.exact_initial_velocity &&
                                     problem.boundary.exact_final_velocity);
  const char* end_conditions = exact                                     ? "exact"
                               : problem.boundary.exact_initial_velocity ? "exact start"
                               : problem.boundary.exact_final_velocity   ? "exact end"
                                                                         : "average";
  std::printf("dmoc-solve: %s, N = %d, %s, solver %s%s, end conditions %s\n", scenario.name.c_str(),
              problem.N, to_string(problem.transcription), to_string(options.backend),
              options.coarse_to_fine ? ", coarse-to-fine" : "", end_conditions);
  if (!options.quiet) {
    std::printf(
        "iter        objective    inf_pr    inf_du     compl  lg(mu) lg(rg)  alpha_pr  ls    "
        "time_ms\n");
  }
  return end_conditions;
}

// The iteration table's row printer, unless --quiet.
std::function<void(const IterationInfo&)> iteration_callback(const Options& options) {
  if (options.quiet) return {};
  return print_row;
}

// A solve of the scenario: the plan, its summary, its exact check and its defect.
struct Solved {
  explicit Solved(int N) : x(N) {}
  Trajectory x;
  SolveSummary summary;
  Clearance clearance;
  DefectCheckResult defect;
  std::vector<int> refined_from;  // the Ns whose defect was above the tolerance
};

// With a map, every plan is checked exactly; a violation larger than 1 cm is repaired by
// raising the optimizer's margin and re-solving warm (SQP only).
void check_exactly(const config::Scenario& scenario, InteriorPointSolver* solver, Solved& s) {
  if (!scenario.map) return;
  s.clearance.checked = true;
  if (!solver) {
    s.clearance.result = check_plan(s.x, scenario.problem.vehicle.body, *scenario.map,
                                    scenario.problem.terrain.safety_distance);
    return;
  }
  const RepairResult repaired = enforce_exact_clearance(*solver, s.x, s.summary, *scenario.map);
  s.summary = repaired.summary;
  s.clearance.result = repaired.check;
  if (repaired.repairs > 0) {
    std::printf("exact check    %d repair(s): optimizer margin +%.3f m\n", repaired.repairs,
                repaired.margin);
  }
}

void solve_scenario(const Options& options, const SolverOptions& solver_options,
                    const config::Scenario& scenario, Solved& s) {
  const ProblemDefinition& problem = scenario.problem;
  const std::function<void(const IterationInfo&)> callback = iteration_callback(options);
  if (options.coarse_to_fine) {
    CoarseToFineSolver solver(problem, solver_options, options.coarsest_N);
    solver.set_iteration_callback(callback);
    const CoarseToFineSummary& result = solver.solve(s.x);
    s.summary = result.final;
    std::printf("levels:");
    for (int l = 0; l < result.levels; ++l)
      std::printf(" N=%d (%d it)", result.level_N[l], result.level_iterations[l]);
    std::printf("\n");
    check_exactly(scenario, &solver.finest(), s);
  } else if (options.backend == Backend::sqp) {
    InteriorPointSolver solver(problem, solver_options);
    if (callback) solver.set_iteration_callback(callback);
    solver.nlp().initial_guess(s.x);
    s.summary = solver.solve(s.x);
    check_exactly(scenario, &solver, s);
  } else {
    TrajectoryNlp(problem).initial_guess(s.x);
    s.summary = solve_with(options.backend, problem, s.x, solver_options, callback);
    check_exactly(scenario, nullptr, s);
  }
}

// The continuous-time defect of every segment (RK4 at 1 kHz from each knot). A plan above
// the tolerance is refined: solved again at twice N from itself resampled (the defect falls
// at third order per segment), then checked again.
void refine_for_defects(const Options& options, const SolverOptions& solver_options,
                        config::Scenario& scenario, Solved& s) {
  ProblemDefinition& problem = scenario.problem;
  const std::function<void(const IterationInfo&)> callback = iteration_callback(options);
  s.defect = check_defects(problem.vehicle, s.x);
  while (options.backend == Backend::sqp && s.summary.status == SolveStatus::converged &&
         s.defect.status == Status::ok && !s.defect.ok &&
         static_cast<int>(s.refined_from.size()) < options.refinements &&
         2 * problem.N <= config::kMaxScenarioN) {
    s.refined_from.push_back(problem.N);
    std::printf(
        "defect check   %.3g m, %.3g deg at N = %d: above 5 cm or 2 deg, refining to N = %d\n",
        s.defect.max_position, s.defect.max_attitude * 180.0 / M_PI, problem.N, 2 * problem.N);
    problem.N *= 2;
    Trajectory finer(problem.N);
    resample(s.x, 0.0, s.x.duration(), problem.N, finer);
    s.x = std::move(finer);
    InteriorPointSolver solver(problem, solver_options);
    if (callback) solver.set_iteration_callback(callback);
    const int iterations = s.summary.iterations;
    const double milliseconds = s.summary.solve_ms;
    s.summary = solver.solve(s.x);
    check_exactly(scenario, &solver, s);
    s.summary.iterations += iterations;  // the totals over every resolution
    s.summary.solve_ms += milliseconds;
    s.defect = check_defects(problem.vehicle, s.x);
  }
}

// "converged" only for a plan that is exactly clear and flies as planned.
const char* status_of(const Solved& s) {
  if (s.clearance.checked && !s.clearance.result.ok && s.summary.status == SolveStatus::converged)
    return "clearance_violation";
  if (s.summary.status == SolveStatus::converged && s.defect.status == Status::ok && !s.defect.ok)
    return "defect_above_tolerance";
  return to_string(s.summary.status);
}

void print_summary(const Solved& s, const char* status) {
  std::printf("\nstatus         %s\n", status);
  std::printf("cost           %.10g\n", s.summary.cost);
  std::printf("T              %.6f s (h = %.6f s)\n", s.x.duration(), s.x.h);
  std::printf("iterations     %d\n", s.summary.iterations);
  std::printf("solve time     %.3f ms\n", s.summary.solve_ms);
  std::printf("max violation  %.3e\n", s.summary.max_violation);
  std::printf("kkt primal     %.3e\nkkt dual       %.3e\n", s.summary.primal, s.summary.dual);
  const DefectCheckResult& defect = s.defect;
  if (defect.status == Status::ok) {
    std::printf(
        "defect check   max per segment %.3g m, %.3g deg, %.3g m/s, %.3g rad/s (segment %d), %s\n",
        defect.max_position, defect.max_attitude * 180.0 / M_PI, defect.max_velocity,
        defect.max_rate, defect.worst_segment,
        defect.ok ? "within 5 cm and 2 deg" : "ABOVE 5 cm or 2 deg");
  }
}

// The optimal controls flown open loop from the start state (the vehicle's: velocities as
// the start gives them).
ReplayResult print_replay(const ProblemDefinition& problem, const Trajectory& x) {
  ContinuousState start;
  start.R = problem.boundary.R_initial;
  start.p = problem.boundary.p_initial;
  start.Omega = problem.boundary.Omega_initial;
  start.v = problem.boundary.velocity_initial;
  const ReplayResult replay = replay_open_loop(problem.vehicle, x, start);
  if (replay.status == Status::ok) {
    std::printf("open-loop     end %.3g m, %.3g deg; max over knots %.3g m, %.3g deg\n",
                replay.end_position, replay.end_attitude * 180.0 / M_PI, replay.max_position,
                replay.max_attitude * 180.0 / M_PI);
  }
  return replay;
}

void print_terrain(const config::Scenario& scenario, const Clearance& clearance) {
  if (!clearance.checked) return;
  std::printf("exact check    min clearance %.3f m at t = %.2f s (d_s = %.2f m), %s, %d samples\n",
              clearance.result.min_clearance, clearance.result.min_clearance_time,
              scenario.problem.terrain.safety_distance, clearance.result.ok ? "clear" : "VIOLATION",
              clearance.result.samples);
  const planner::GridGeometry& g = scenario.field->grid();
  std::printf(
      "map            built in %.2f s; distance field %d x %d x %d, %.1f MB, built in %.2f s\n",
      scenario.map_build_seconds, g.nx, g.ny, g.nz, scenario.field->memory_bytes() / 1e6,
      scenario.field_build_seconds);
  if (!scenario.field->sides_occupied()) return;
  std::printf("field          a corridor %.0f m long, %.0f m wide, turned %.1f deg",
              g.nx * g.resolution, g.ny * g.resolution, g.yaw * 180.0 / M_PI);
  if (scenario.corridor_route.status != planner::GuideStatus::not_run) {
    std::printf("; the guide in a coarse field %s (%s, waypoints %d, %.2f s)",
                scenario.corridor_widened ? "found no route in it: widened to the route "
                                            "over the map"
                                          : "found a route in it",
                planner::to_string(scenario.corridor_route.status),
                scenario.corridor_route.waypoints, scenario.corridor_route_seconds);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const int code = parse(argc, argv, options); code >= 0) return code;
  if (options.fleet) {
    FleetSolveOptions& fleet = options.fleet_options;
    fleet.path = options.scenario;
    fleet.N = options.N;
    fleet.json = options.json;
    if (options.max_iterations != SolverOptions{}.max_iterations)
      fleet.max_iterations = options.max_iterations;
    return solve_fleet(fleet);
  }
  SolverOptions solver_options;
  solver_options.max_iterations = options.max_iterations;
  if (const std::string error = solver_options.validate(); !error.empty()) return fail(error);
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(options.scenario, scenario);
  if (!loaded.ok) return fail(loaded.error);
  for (const std::string& warning : scenario.warnings)
    std::fprintf(stderr, "dmoc-solve: warning: %s\n", warning.c_str());
  if (const int code = apply_options(options, scenario.problem); code >= 0) return code;
  run_guide(options, scenario);
  const char* end_conditions = print_header(options, scenario);
  Solved s(scenario.problem.N);
  solve_scenario(options, solver_options, scenario, s);
  refine_for_defects(options, solver_options, scenario, s);
  const ProblemDefinition& problem = scenario.problem;
  const char* status = status_of(s);
  print_summary(s, status);
  const ReplayResult replay = print_replay(problem, s.x);
  const PlanShape shape = plan_shape(problem.vehicle, s.x);
  std::printf(
      "plan shape     tilt max %.1f deg, speed max %.1f m/s, body rate max %.2f rad/s, "
      "sideslip max %.2f m/s; alternating u_psi %.0f %%, alpha_r %.0f %% of knots; u_psi at "
      "its bound %.0f %%\n",
      shape.max_tilt * 180.0 / M_PI, shape.max_speed, shape.max_rate, shape.max_sideslip,
      100.0 * shape.u_psi_alternation, 100.0 * shape.alpha_r_alternation,
      100.0 * shape.u_psi_at_bound);
  print_terrain(scenario, s.clearance);
  if (!options.json.empty()) {
    if (!write_json(options.json, s.summary, s.x, scenario.name, options.backend, s.clearance,
                    s.defect, replay, shape, status, scenario.field.get(), end_conditions,
                    problem.transcription, s.refined_from, problem.vehicle.body)) {
      std::fprintf(stderr, "dmoc-solve: cannot write %s\n", options.json.c_str());
      return 1;
    }
    std::printf("wrote %s\n", options.json.c_str());
  }
  const bool safe = !s.clearance.checked || s.clearance.result.ok;
  const bool flies = s.defect.status == Status::ok && s.defect.ok;
  return s.summary.status == SolveStatus::converged && safe && flies ? 0 : 1;
}
