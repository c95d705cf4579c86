// dmoc-study resolution: the paper's low-resolution claim measured. For each
// scenario, transcription and N: the optimum's cost and its error against a fine reference
// of the same transcription, the optimal controls replayed open loop by the continuous
// equations (RK4 at 1 kHz, the simulated vehicle's) from the start state, the clearance of
// the replayed path, iterations and solve time. Then a long torque-free spin at a coarse h
// by each discretization: the drift of the spatial angular momentum and of the energy.
// Writes JSON (plot it with tools/scripts/plot_study) and prints Markdown tables.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/planner/problem/trajectory_sampling.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/planner/verify/defect_check.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;
using nlohmann::json;

struct Options {
  std::string study;
  std::string scenarios =
      "config/scenarios/a_reach.yaml,config/scenarios/b_spheres.yaml,config/scenarios/canyon.yaml";
  std::string N = "8,12,16,24,32,48,64,128";
  int reference_N = 512;
  std::string variants =
      "cayley_dmoc,cayley_dmoc_average,exponential_dmoc,trapezoidal,hermite_simpson";
  double spin_seconds = 2000.0;
  double spin_h = 0.1;
  std::string json = "out/study/resolution.json";
};

// A transcription with its end conditions.
struct Variant {
  std::string name;
  Transcription transcription;
  bool exact_ends;
};

bool variant_named(const std::string& name, Variant& variant) {
  if (name == "cayley_dmoc")
    variant = {name, Transcription::cayley_dmoc, true};
  else if (name == "cayley_dmoc_average")
    variant = {name, Transcription::cayley_dmoc, false};
  else if (name == "exponential_dmoc")
    variant = {name, Transcription::exponential_dmoc, true};
  else if (name == "trapezoidal")
    variant = {name, Transcription::trapezoidal, true};
  else if (name == "hermite_simpson")
    variant = {name, Transcription::hermite_simpson, true};
  else
    return false;
  return true;
}

// One continuous problem at every N: the scenario's duration range [N0 h_min, N0 h_max]
// (N0 its own N) is what every N shares, not the h range, which would bound T by N h_min
// from below at fine N.
ProblemDefinition with_variant(ProblemDefinition P, const Variant& v, int N) {
  const double scale = static_cast<double>(P.N) / N;
  P.h_min *= scale;
  P.h_max *= scale;
  P.N = N;
  P.transcription = v.transcription;
  P.boundary.exact_initial_velocity = P.boundary.exact_final_velocity = v.exact_ends;
  return P;
}

// One solve: cold from the scenario's guess, or from `from` resampled when given.
struct Solve {
  Trajectory x;
  SolveSummary summary;
};
Solve solve(const ProblemDefinition& P, const Trajectory* from, int max_iterations = 0) {
  SolverOptions options;
  if (max_iterations > 0) options.max_iterations = max_iterations;
  InteriorPointSolver solver(P, options);
  Solve s{Trajectory(P.N), {}};
  if (from)
    resample(*from, 0.0, from->duration(), P.N, s.x);
  else
    solver.nlp().initial_guess(s.x);
  s.summary = solver.solve(s.x);
  return s;
}

// The reference of one variant: cold at 64, then doubled warm (from the resampled plan)
// up to reference_N.
Solve reference(const ProblemDefinition& base, const Variant& v, int reference_N) {
  int N = std::min(64, reference_N);
  constexpr int kReferenceIterations = 1000;  // fine references may need more than the default
  Solve s = solve(with_variant(base, v, N), nullptr, kReferenceIterations);
  while (N < reference_N && s.summary.status == SolveStatus::converged) {
    N = std::min(2 * N, reference_N);
    s = solve(with_variant(base, v, N), &s.x, kReferenceIterations);
  }
  return s;
}

json measure(const config::Scenario& scenario, const ProblemDefinition& P, const Solve& s,
             double reference_cost) {
  json row = {{"N", P.N},
              {"status", to_string(s.summary.status)},
              {"cost", s.summary.cost},
              {"cost_error", std::abs(s.summary.cost - reference_cost) / reference_cost},
              {"iterations", s.summary.iterations},
              {"solve_ms", s.summary.solve_ms},
              {"T", s.x.duration()}};
  const DefectCheckResult defect = check_defects(P.vehicle, s.x);
  if (defect.status == Status::ok) {
    row["max_defect"] = {{"position_m", defect.max_position},
                         {"attitude_deg", defect.max_attitude * 180.0 / M_PI}};
  }
  ContinuousState start;
  start.R = P.boundary.R_initial;
  start.p = P.boundary.p_initial;
  start.Omega = P.boundary.Omega_initial;
  start.v = P.boundary.velocity_initial;
  Trajectory flown(P.N);
  const ReplayResult replay = replay_open_loop(P.vehicle, s.x, start, 1e-3, &flown);
  if (replay.status == Status::ok) {
    row["replay"] = {{"end_position_m", replay.end_position},
                     {"end_attitude_deg", replay.end_attitude * 180.0 / M_PI},
                     {"max_position_m", replay.max_position},
                     {"max_attitude_deg", replay.max_attitude * 180.0 / M_PI}};
    if (scenario.map) {
      ExactCheckOptions check;
      check.substeps = 8;
      const ExactCheckResult flown_check =
          check_plan(flown, P.vehicle.body, *scenario.map, P.terrain.safety_distance, check);
      const ExactCheckResult plan_check =
          check_plan(s.x, P.vehicle.body, *scenario.map, P.terrain.safety_distance, check);
      row["replay"]["min_clearance_m"] = flown_check.min_clearance;
      row["plan_min_clearance_m"] = plan_check.min_clearance;
    }
  } else {
    row["replay"] = {{"status", to_string(replay.status)}};
  }
  return row;
}

// The torque-free spin: the errors |pi - pi_0| / |pi_0| (pi the spatial angular momentum)
// and |E - E_0| / E_0.
// A drift grows over the run; a bounded error does not: the maxima over the first tenth
// of the run and over all of it tell them apart.
struct Drift {
  double momentum = 0.0, energy = 0.0;
  double energy_first_tenth = 0.0, momentum_first_tenth = 0.0;
  int samples = 0, tenth = 1;
  void add(const Vector3& pi, const Vector3& pi0, double E, double E0) {
    momentum = std::max(momentum, (pi - pi0).norm() / pi0.norm());
    energy = std::max(energy, std::abs(E - E0) / E0);
    if (++samples <= tenth) {
      momentum_first_tenth = momentum;
      energy_first_tenth = energy;
    }
  }
};

// The drift of a spin from Omega0 about I over `steps` samples, nothing recorded yet.
struct SpinStart {
  Vector3 pi0;
  double E0;
  Drift drift;
};
SpinStart start_spin(const Matrix3& I, const Vector3& Omega0, int steps) {
  SpinStart s{I * Omega0, rotational_energy(I, Omega0), {}};
  s.drift.tenth = std::max(1, steps / 10);
  return s;
}

Drift failed() {
  Drift d;
  d.momentum = d.energy = d.momentum_first_tenth = d.energy_first_tenth = NAN;
  return d;
}

template <class Map>
Drift spin_dmoc(const Matrix3& I, const Vector3& Omega0, double h, int steps) {
  HelicopterParameters body;
  body.inertia = I;
  body.g = 0.0;
  std::vector<Knot> knots(steps + 1);
  std::vector<Vector3> Omega(steps);
  StepResult first;
  if (initial_step<Map>(body, knots[0], Vector2::Zero(), Vector2::Zero(), Omega0, Vector3::Zero(),
                        h, {}, first) != Status::ok)
    return failed();
  Omega[0] = first.Omega;
  knots[1].R = first.R_next;
  if (simulate<Map>(body, knots, Omega, h) != Status::ok) return failed();
  auto [pi0, E0, drift] = start_spin(I, Omega0, steps);
  for (int k = 0; k < steps; ++k) {
    // The continuous velocity at t_k the discrete motion carries (Legendre transform).
    const SegmentVelocities v = segment_velocities<Map>(body, knots[k], knots[k + 1], Omega[k], h);
    drift.add(knots[k].R * I * v.Omega_start, pi0, rotational_energy(I, v.Omega_start), E0);
  }
  return drift;
}

Drift spin_rk4(const Matrix3& I, const Vector3& Omega0, double h, int steps) {
  HelicopterParameters body;
  body.inertia = I;
  body.g = 0.0;
  ContinuousState state;
  state.Omega = Omega0;
  auto [pi0, E0, drift] = start_spin(I, Omega0, steps);
  const ControlInput none;
  for (int k = 0; k < steps; ++k) {
    if (rk4_step(body, state, none, none, none, h, true, state) != Status::ok) return failed();
    drift.add(state.R * I * state.Omega, pi0, rotational_energy(I, state.Omega), E0);
  }
  return drift;
}

// The trapezoidal rows of Transcription::trapezoidal, stepped: I (Omega_1 - Omega_0) =
// h/2 (I Omega_0 x Omega_0 + I Omega_1 x Omega_1) by Newton, R_1 = R_0 cay(h (Omega_0 +
// Omega_1)/2).
Drift spin_trapezoidal(const Matrix3& I, const Vector3& Omega0, double h, int steps) {
  Matrix3 R = Matrix3::Identity();
  Vector3 Omega = Omega0;
  auto [pi0, E0, drift] = start_spin(I, Omega0, steps);
  auto G = [&](const Vector3& w) { return Vector3((I * w).cross(w)); };
  for (int k = 0; k < steps; ++k) {
    const Vector3 known = I * Omega + 0.5 * h * G(Omega);
    Vector3 next = Omega;
    for (int i = 0; i < 30; ++i) {
      const Vector3 residual = I * next - 0.5 * h * G(next) - known;
      if (residual.lpNorm<Eigen::Infinity>() < 1e-15 * known.norm()) break;
      const Matrix3 J = I - 0.5 * h * (so3::hat(I * next) - so3::hat(next) * I);
      next -= J.partialPivLu().solve(residual);
    }
    R = R * so3::cay(0.5 * h * (Omega + next));
    Omega = next;
    drift.add(R * I * Omega, pi0, rotational_energy(I, Omega), E0);
  }
  return drift;
}

// The Hermite-Simpson rows of Transcription::hermite_simpson for a free body, stepped two
// knots (H = 2h) at a time by fixed-point iteration: I Omega by Simpson and the Hermite
// midpoint, then the chart xi_m, xi_b with xi' = dcay^-1(-xi) Omega.
Drift spin_hermite_simpson(const Matrix3& I, const Vector3& Omega0, double h, int steps) {
  const Matrix3 I_inverse = I.inverse();
  const double H = 2.0 * h;
  Matrix3 R = Matrix3::Identity();
  Vector3 Omega = Omega0;
  auto [pi0, E0, drift] = start_spin(I, Omega0, steps);
  auto G = [&](const Vector3& w) { return Vector3((I * w).cross(w)); };
  auto g = [](const Vector3& xi, const Vector3& w) { return Vector3(so3::dcay_inverse(-xi) * w); };
  for (int k = 0; k + 1 < steps; k += 2) {
    Vector3 Omega_m = Omega, Omega_b = Omega, xi_m = Vector3::Zero(), xi_b = Vector3::Zero();
    bool converged = false;
    for (int i = 0; i < 200 && !converged; ++i) {
      const Vector3 b = Omega + I_inverse * (H / 6.0 * (G(Omega) + 4.0 * G(Omega_m) + G(Omega_b)));
      const Vector3 m = 0.5 * (Omega + b) + I_inverse * (H / 8.0 * (G(Omega) - G(b)));
      const Vector3 x_b = H / 6.0 * (Omega + 4.0 * g(xi_m, m) + g(xi_b, b));
      const Vector3 x_m = 0.5 * x_b + H / 8.0 * (Omega - g(x_b, b));
      const double change =
          (b - Omega_b).norm() + (m - Omega_m).norm() + (x_b - xi_b).norm() + (x_m - xi_m).norm();
      converged = change < 1e-15 * (1.0 + Omega.norm());
      Omega_b = b, Omega_m = m, xi_b = x_b, xi_m = x_m;
    }
    if (!converged) return failed();
    const Matrix3 R_m = R * so3::cay(xi_m);
    R = R * so3::cay(xi_b);
    drift.add(R_m * I * Omega_m, pi0, rotational_energy(I, Omega_m), E0);
    drift.add(R * I * Omega_b, pi0, rotational_energy(I, Omega_b), E0);
    Omega = Omega_b;
  }
  return drift;
}

// The option table; >= 0: exit with it.
int parse_options(int argc, char** argv, Options& options) {
  process::CommandLine command_line(
      "dmoc-study",
      "Studies of the transcriptions of problem (18). resolution: error against N for each "
      "transcription, and the invariants of a long torque-free spin.");
  command_line.positional("study", options.study, "the study: resolution");
  command_line.option("--scenarios", options.scenarios, "scenario YAML files, comma-separated");
  command_line.option("--N", options.N, "knot counts, comma-separated");
  command_line.option("--reference-N", options.reference_N, "knots of the fine reference", 16,
                      config::kMaxScenarioN);
  command_line.option("--variants", options.variants,
                      "comma-separated: cayley_dmoc (exact ends), cayley_dmoc_average (the "
                      "paper's ends), exponential_dmoc, trapezoidal, hermite_simpson");
  command_line.option("--spin-seconds", options.spin_seconds, "length of the torque-free spin", 0.0,
                      1e5);
  command_line.option("--spin-h", options.spin_h, "its step (s)", 1e-4, 1.0);
  command_line.option("--json", options.json, "write the results here");
  return command_line.parse(argc, argv);
}

// The study, the variants and the knot counts named by the options; else why not.
std::string parse_lists(const Options& options, std::vector<Variant>& variants,
                        std::vector<int>& knot_counts) {
  if (options.study != "resolution")
    return "unknown study '" + options.study + "' (known: resolution)";
  for (const std::string& name : process::split_list(options.variants)) {
    Variant v;
    if (!variant_named(name, v)) return "unknown variant '" + name + "'";
    variants.push_back(v);
  }
  for (const std::string& text : process::split_list(options.N)) {
    char* end = nullptr;
    const long N = std::strtol(text.c_str(), &end, 10);
    if (*end != '\0' || N < 2 || N > config::kMaxScenarioN)
      return "--N: '" + text + "' is not a knot count in [2, " +
             std::to_string(config::kMaxScenarioN) + "]";
    knot_counts.push_back(static_cast<int>(N));
  }
  return "";
}

// One variant on one scenario: its fine reference, then a row per knot count.
json study_variant(const config::Scenario& scenario, const Variant& v,
                   const std::vector<int>& knot_counts, int reference_N) {
  const Solve fine = reference(scenario.problem, v, reference_N);
  json variant = {{"name", v.name},
                  {"reference",
                   {{"N", fine.x.N},
                    {"status", to_string(fine.summary.status)},
                    {"cost", fine.summary.cost},
                    {"T", fine.x.duration()}}},
                  {"rows", json::array()}};
  std::printf("\n%s: reference N = %d %s, cost %.6f\n\n", v.name.c_str(), fine.x.N,
              to_string(fine.summary.status), fine.summary.cost);
  std::printf(
      "| N | status | cost error | replay end (m) | replay end (deg) | defect (deg) | "
      "replay clearance (m) | iterations | ms "
      "|\n|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int N : knot_counts) {
    const ProblemDefinition P = with_variant(scenario.problem, v, N);
    const Solve s = solve(P, nullptr);
    const json row = measure(scenario, P, s, fine.summary.cost);
    const json& replay = row["replay"];
    std::printf("| %d | %s | %.2e | %.3g | %.3g | %.3g | %.3g | %d | %.1f |\n", N,
                to_string(s.summary.status), row["cost_error"].get<double>(),
                replay.value("end_position_m", NAN), replay.value("end_attitude_deg", NAN),
                row.contains("max_defect") ? row["max_defect"]["attitude_deg"].get<double>() : NAN,
                replay.value("min_clearance_m", NAN), s.summary.iterations, s.summary.solve_ms);
    variant["rows"].push_back(row);
  }
  return variant;
}

// The spin: an asymmetric body (the vehicle's inertia is symmetric, I_x = I_z, and its
// free spin too easy) tumbling about an axis near its unstable middle one.
json spin_study(double seconds, double h) {
  const Matrix3 I = Vector3(0.04, 0.07, 0.10).asDiagonal();
  const Vector3 Omega0(0.2, 3.0, 0.2);
  const int steps = static_cast<int>(std::lround(seconds / h));
  const std::pair<const char*, Drift> spins[] = {
      {"cayley_dmoc", spin_dmoc<Cayley>(I, Omega0, h, steps)},
      {"exponential_dmoc", spin_dmoc<Exponential>(I, Omega0, h, steps)},
      {"trapezoidal", spin_trapezoidal(I, Omega0, h, steps)},
      {"hermite_simpson", spin_hermite_simpson(I, Omega0, h, steps)},
      {"rk4", spin_rk4(I, Omega0, h, steps)}};
  json spin = {
      {"seconds", seconds}, {"h", h}, {"Omega0", {0.2, 3.0, 0.2}}, {"inertia", {0.04, 0.07, 0.10}}};
  std::printf(
      "\n## torque-free spin, %.0f s at h = %.3g s: largest relative errors\n\n| integrator | "
      "momentum, first tenth | momentum, all | energy, first tenth | energy, all |\n"
      "|---|---:|---:|---:|---:|\n",
      seconds, h);
  for (const auto& [name, drift] : spins) {
    spin[name] = {{"momentum_error", drift.momentum},
                  {"energy_error", drift.energy},
                  {"momentum_error_first_tenth", drift.momentum_first_tenth},
                  {"energy_error_first_tenth", drift.energy_first_tenth}};
    std::printf("| %s | %.2e | %.2e | %.2e | %.2e |\n", name, drift.momentum_first_tenth,
                drift.momentum, drift.energy_first_tenth, drift.energy);
  }
  return spin;
}

bool write_output(const std::string& file_name, const json& out) {
  const std::filesystem::path path(file_name);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream file(file_name);
  file << out.dump(2) << "\n";
  return static_cast<bool>(file);
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const int code = parse_options(argc, argv, options); code >= 0) return code;
  std::vector<Variant> variants;
  std::vector<int> knot_counts;
  if (const std::string why = parse_lists(options, variants, knot_counts); !why.empty()) {
    std::fprintf(stderr, "dmoc-study: %s\n", why.c_str());
    return 2;
  }
  json out = {
      {"study", "resolution"}, {"reference_N", options.reference_N}, {"scenarios", json::array()}};
  for (const std::string& path : process::split_list(options.scenarios)) {
    config::Scenario scenario;
    const config::LoadResult loaded = config::load_scenario(path, scenario);
    if (!loaded.ok) {
      std::fprintf(stderr, "dmoc-study: %s\n", loaded.error.c_str());
      return 2;
    }
    for (const std::string& warning : scenario.warnings)
      std::fprintf(stderr, "dmoc-study: warning: %s\n", warning.c_str());
    json entry = {{"name", scenario.name}, {"variants", json::array()}};
    std::printf("\n## %s\n", scenario.name.c_str());
    for (const Variant& v : variants)
      entry["variants"].push_back(study_variant(scenario, v, knot_counts, options.reference_N));
    out["scenarios"].push_back(entry);
  }
  if (std::lround(options.spin_seconds / options.spin_h) > 0)
    out["spin"] = spin_study(options.spin_seconds, options.spin_h);
  if (!options.json.empty()) {
    if (!write_output(options.json, out)) {
      std::fprintf(stderr, "dmoc-study: cannot write %s\n", options.json.c_str());
      return 1;
    }
    std::printf("\nwrote %s\n", options.json.c_str());
  }
  return 0;
}
