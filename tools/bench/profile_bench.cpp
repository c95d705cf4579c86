// dmoc-bench-profile: where an SQP iteration's time goes (SolverOptions::profile), for
// scenarios A and B and the canyon at N = 40 and 64, cold from each scenario's guess (the
// canyon's from the global guide's route, as dmoc-solve does), summed over the repeats:
// a Markdown table of milliseconds per iteration by category and their shares.
//   dmoc-bench-profile [--scenarios DIR] [--repeats R] [--json FILE]
// The real-time QP iteration's table: dmoc-bench-replan --profile.
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"
#include "profile_table.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

struct Profiled {
  std::string scenario;
  int N = 0, iterations = 0, solves = 0;  // iterations summed over the solves
  double seconds = 0.0;                   // the solves' time
  SolveProfile profile;                   // summed over the solves
  std::string status;
};

Profiled profile_solves(const config::Scenario& scenario, int N, int repeats) {
  ProblemDefinition P = scenario.problem;
  P.N = N;
  if (P.guess.waypoint_count == 0 && scenario.use_guide) plan_guide(P, scenario.guide);
  SolverOptions options;
  options.profile = true;
  InteriorPointSolver solver(P, options);
  Trajectory x(N);
  Profiled p;
  p.scenario = scenario.name;
  p.N = N;
  for (int r = 0; r < repeats; ++r) {
    solver.nlp().initial_guess(x);
    const SolveSummary s = solver.solve(x);
    for (int c = 0; c < kProfileCategories; ++c)
      p.profile.seconds[c] += s.profile.seconds[c];
    p.seconds += 1e-3 * s.solve_ms;
    p.iterations += s.iterations;
    ++p.solves;
    p.status = to_string(s.status);
  }
  return p;
}

nlohmann::json profile_json(const Profiled& p) {
  nlohmann::json categories = nlohmann::json::object();
  for (int c = 0; c < kProfileCategories; ++c)
    categories[to_string(static_cast<ProfileCategory>(c))] =
        1e3 * p.profile.seconds[c] / std::max(1, p.iterations);
  return {{"scenario", p.scenario},
          {"N", p.N},
          {"iterations_per_solve", p.iterations / std::max(1, p.solves)},
          {"status", p.status},
          {"ms_per_iteration", 1e3 * p.seconds / std::max(1, p.iterations)},
          {"ms_per_iteration_by_category", categories}};
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenarios = "config/scenarios", json;
  int repeats = 5;
  process::CommandLine command_line(
      "dmoc-bench-profile", "Where an SQP iteration's time goes, by category (cold solves).");
  command_line.option("--scenarios", scenarios,
                      "folder of a_reach.yaml, b_spheres.yaml and canyon.yaml");
  command_line.option("--repeats", repeats, "cold solves per case (times are summed)", 1);
  command_line.option("--json", json, "write the results here");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::vector<Profiled> rows;
  for (const char* file : {"a_reach.yaml", "b_spheres.yaml", "canyon.yaml"}) {
    config::Scenario scenario;
    const config::LoadResult loaded = config::load_scenario(
        scenarios + "/" + file, scenario, config::LoadOptions{config::default_map_cache()});
    if (!loaded.ok) {
      std::fprintf(stderr, "dmoc-bench-profile: %s\n", loaded.error.c_str());
      return 2;
    }
    for (int N : {40, 64})
      rows.push_back(profile_solves(scenario, N, repeats));
  }
  std::printf("ms per SQP iteration (share of the solve), cold, %d solves per case\n\n", repeats);
  bench::print_profile_header("scenario | N | iterations | status", "---|---:|---:|---|");
  nlohmann::json results = {{"repeats", repeats}, {"cases", nlohmann::json::array()}};
  for (const Profiled& p : rows) {
    const std::string cells = p.scenario + " | " + std::to_string(p.N) + " | " +
                              std::to_string(p.iterations / std::max(1, p.solves)) + " | " +
                              p.status;
    bench::print_profile_row(cells, p.profile, p.seconds, p.iterations);
    results["cases"].push_back(profile_json(p));
  }
  if (!json.empty() && !process::write_json_file(json, results)) {
    std::fprintf(stderr, "dmoc-bench-profile: cannot write %s\n", json.c_str());
    return 1;
  }
  return 0;
}
