// dmoc-bench: scenario x N x backend x {cold, coarse-to-fine, warm re-solve after moving
// the goal 0.5 m in y}, medians over repeats, as a Markdown table and JSON; then the time
// per SQP iteration against N.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/refine/coarse_to_fine.hpp"
#include "dmoc/planner/solver/reference/reference_solvers.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/process/statistics.hpp"

namespace {

using namespace dmoc;
using process::median;
using namespace dmoc::planner;

struct Cell {
  std::string scenario, backend, mode;
  int N = 0;
  double median_ms = 0.0;
  int iterations = 0;
  double cost = 0.0, violation = 0.0;
  std::string status;
};

double now_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Runs `solve` repeats times; each call returns a summary; time is measured around it.
template <class Solve>
Cell measure(const std::string& scenario, Backend backend, const std::string& mode, int N,
             int repeats, Solve&& solve) {
  Cell cell;
  cell.scenario = scenario;
  cell.backend = to_string(backend);
  cell.mode = mode;
  cell.N = N;
  std::vector<double> times;
  SolveSummary last;
  for (int r = 0; r < repeats; ++r) {
    const double start = now_ms();
    last = solve();
    times.push_back(now_ms() - start);
  }
  cell.median_ms = median(times);
  cell.iterations = last.iterations;
  cell.cost = last.cost;
  cell.violation = last.max_violation;
  cell.status = to_string(last.status);
  return cell;
}

std::vector<Cell> run_scenario(const config::Scenario& scenario, int N, int repeats) {
  std::vector<Cell> cells;
  ProblemDefinition P = scenario.problem;
  P.N = N;
  ProblemDefinition moved = P;
  moved.boundary.p_final.y() += 0.5;
  const SolverOptions options;
  const std::string& name = scenario.name;

  // SQP: cold, coarse-to-fine, warm (solver built once; the warm re-solve reuses it).
  {
    InteriorPointSolver solver(P, options);
    Trajectory x(N), solution(N);
    cells.push_back(measure(name, Backend::sqp, "cold", N, repeats, [&] {
      solver.update_problem(P);
      solver.nlp().initial_guess(x);
      const SolveSummary s = solver.solve(x);
      solution.assign(x);
      return s;
    }));
    const Multipliers at_solution = solver.multipliers();
    cells.push_back(measure(name, Backend::sqp, "warm", N, repeats, [&] {
      solver.update_problem(moved);
      solver.multipliers() = at_solution;  // copy into the preallocated buffers
      x.assign(solution);
      return solver.solve(x, true);
    }));
    CoarseToFineSolver c2f(P, options);
    cells.push_back(measure(name, Backend::sqp, "coarse-to-fine", N, repeats,
                            [&] { return c2f.solve(x).final; }));
  }
  // IPOPT: cold and warm (primal and multipliers from its own solution).
  {
    Trajectory x(N), solution(N);
    TrajectoryNlp nlp(P);
    cells.push_back(measure(name, Backend::ipopt, "cold", N, repeats, [&] {
      nlp.initial_guess(x);
      const SolveSummary s = solve_with_ipopt(P, x, options);
      solution.assign(x);
      return s;
    }));
    Multipliers at_solution;
    at_solution.resize(nlp.variable_count(), nlp.equality_count(), nlp.inequality_count());
    {
      Trajectory again(N);
      nlp.initial_guess(again);
      solve_with_ipopt(P, again, options, {}, &at_solution);
    }
    cells.push_back(measure(name, Backend::ipopt, "warm", N, repeats, [&] {
      x.assign(solution);
      Multipliers warm = at_solution;
      return solve_with_ipopt(moved, x, options, {}, &warm);
    }));
  }
  // NLopt SLSQP: dense, so only the smallest N.
  if (N <= 16) {
    Trajectory x(N), solution(N);
    TrajectoryNlp nlp(P);
    cells.push_back(measure(name, Backend::nlopt, "cold", N, repeats, [&] {
      nlp.initial_guess(x);
      const SolveSummary s = solve_with_nlopt(P, x, options);
      solution.assign(x);
      return s;
    }));
    cells.push_back(measure(name, Backend::nlopt, "warm", N, repeats, [&] {
      x.assign(solution);
      return solve_with_nlopt(moved, x, options);
    }));
  }
  return cells;
}

struct Scaling {
  int N, iterations;
  double ms;
};

// Time per SQP iteration against N (scenario A, cold).
std::vector<Scaling> time_per_iteration(const std::string& scenarios, int repeats) {
  config::Scenario a;
  config::load_scenario(scenarios + "/a_reach.yaml", a);
  std::printf("\n| N | iterations | median ms | ms per iteration |\n|---:|---:|---:|---:|\n");
  std::vector<Scaling> scaling;
  for (int N : {16, 32, 64, 128, 192, 256, 320}) {
    ProblemDefinition P = a.problem;
    P.N = N;
    InteriorPointSolver solver(P);
    Trajectory x(N);
    const Cell c = measure(a.name, Backend::sqp, "cold", N, repeats, [&] {
      solver.nlp().initial_guess(x);
      return solver.solve(x);
    });
    scaling.push_back({N, c.iterations, c.median_ms});
    std::printf("| %d | %d | %.2f | %.3f |\n", N, c.iterations, c.median_ms,
                c.median_ms / std::max(1, c.iterations));
  }
  return scaling;
}

nlohmann::json results_json(int repeats, const std::vector<Cell>& cells,
                            const std::vector<Scaling>& scaling) {
  nlohmann::json results = {{"repeats", repeats},
                            {"cells", nlohmann::json::array()},
                            {"sqp_scaling", nlohmann::json::array()}};
  for (const Cell& c : cells) {
    results["cells"].push_back({{"scenario", c.scenario},
                                {"N", c.N},
                                {"backend", c.backend},
                                {"mode", c.mode},
                                {"median_ms", c.median_ms},
                                {"iterations", c.iterations},
                                {"cost", c.cost},
                                {"max_violation", c.violation},
                                {"status", c.status}});
  }
  for (const Scaling& s : scaling) {
    results["sqp_scaling"].push_back({{"N", s.N},
                                      {"iterations", s.iterations},
                                      {"median_ms", s.ms},
                                      {"ms_per_iteration", s.ms / std::max(1, s.iterations)}});
  }
  return results;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json = "out/bench/planner.json";
  std::string scenarios = "config/scenarios";
  int repeats = 5;
  process::CommandLine command_line(
      "dmoc-bench", "Scenario x N x backend x mode: median solve times, iterations, costs.");
  command_line.option("--json", json, "write the results here");
  command_line.option("--scenarios", scenarios, "folder of a_reach.yaml and b_spheres.yaml");
  command_line.option("--repeats", repeats, "solves per cell (the median is reported)", 1);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::vector<Cell> cells;
  for (const char* file : {"a_reach.yaml", "b_spheres.yaml"}) {
    config::Scenario scenario;
    const config::LoadResult loaded = config::load_scenario(scenarios + "/" + file, scenario);
    if (!loaded.ok) {
      std::fprintf(stderr, "dmoc-bench: %s\n", loaded.error.c_str());
      return 2;
    }
    for (int N : {16, 32, 64, 128}) {
      for (Cell& cell : run_scenario(scenario, N, repeats))
        cells.push_back(cell);
    }
  }
  std::printf(
      "| scenario | N | backend | mode | median ms | iterations | cost | max violation | status "
      "|\n");
  std::printf("|---|---:|---|---|---:|---:|---:|---:|---|\n");
  for (const Cell& c : cells) {
    std::printf("| %s | %d | %s | %s | %.2f | %d | %.6f | %.1e | %s |\n", c.scenario.c_str(), c.N,
                c.backend.c_str(), c.mode.c_str(), c.median_ms, c.iterations, c.cost, c.violation,
                c.status.c_str());
  }

  const std::vector<Scaling> scaling = time_per_iteration(scenarios, repeats);
  std::filesystem::create_directories(std::filesystem::path(json).parent_path());
  const nlohmann::json results = results_json(repeats, cells, scaling);
  if (!process::write_json_file(json, results)) {
    std::fprintf(stderr, "dmoc-bench: cannot write %s\n", json.c_str());
    return 1;
  }
  std::printf("\nwrote %s\n", json.c_str());
  return 0;
}
