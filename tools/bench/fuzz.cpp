// dmoc-fuzz: the in-repo fuzzer run long (tests/test_fuzz.cpp runs a short deterministic
// corpus). Each target for --seconds of CPU: decoders and message checks, dmoc's UDP
// framing and reassembly, and the planner service under hostile and mutated messages.
// Reports executions per second and findings (invariant violations); a crash kills the
// process, and the seed and target it printed first replay it.
//   dmoc-fuzz [--seconds s (per target, default 10)] [--service-seconds s]
//             [--service-steps n (replay)] [--seed n] [--json FILE]
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/fuzz/fuzz_targets.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;
using Clock = std::chrono::steady_clock;

struct Run {
  const char* name;
  fuzz::Findings findings;
  double seconds = 0.0;
};

// For `seconds`, or (steps > 0) for exactly that many executions, which replays a run:
// every target is deterministic for its seed.
template <class Step>
void run_for(double seconds, long steps, Run& run, Step&& step) {
  const auto start = Clock::now();
  do {
    for (int i = 0; i < 100 && (steps <= 0 || run.findings.executions < steps); ++i)
      step(run.findings);
    run.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  } while (steps > 0 ? run.findings.executions < steps : run.seconds < seconds);
}

struct Options {
  double seconds = 10.0;
  std::uint64_t seed = 1;
  std::string json, scenario_path = "config/scenarios/canyon.yaml";
  double service_seconds = -1.0;
  long service_steps = 0;
};

// The option table; >= 0: exit with it.
int parse_options(int argc, char** argv, Options& o) {
  process::CommandLine command_line(
      "dmoc-fuzz",
      "The fuzzer: decoders and message checks, dmoc's UDP framing, and the planner service "
      "flying the simulated vehicle through hostile messages.");
  command_line.option("--seconds", o.seconds, "per target", 1e-3);
  command_line.option("--service-seconds", o.service_seconds,
                      "for the planner service target (< 0: --seconds)");
  command_line.option("--service-steps", o.service_steps,
                      "run the service target for exactly this many steps (replays a run)", 0);
  command_line.option("--seed", o.seed, "mutation seed");
  command_line.option("--json", o.json, "write the summary here");
  return command_line.parse(argc, argv);
}

// The decoders and the UDP framing, each fed mutated seeds for `seconds`.
void fuzz_messages(const Options& o, Run& decoders, Run& datagrams) {
  {
    fuzz::Mutator mutator(o.seed);
    const std::vector<fuzz::Seed> seeds = fuzz::message_seeds(1000000);
    std::size_t i = 0;
    run_for(o.seconds, 0, decoders, [&](fuzz::Findings& f) {
      fuzz::fuzz_decoders(mutator.mutate(seeds[i++ % seeds.size()].bytes), f);
    });
  }
  fuzz::Mutator mutator(o.seed + 1);
  messages::Reassembler reassembler(1u << 20);
  const std::vector<fuzz::Bytes> seeds = fuzz::datagram_seeds(10);
  std::size_t i = 0;
  run_for(o.seconds, 0, datagrams, [&](fuzz::Findings& f) {
    fuzz::fuzz_datagram(mutator.mutate(seeds[i++ % seeds.size()]), reassembler, f);
  });
}

// The table and the service's state after the storm; the findings' total.
long print_report(const Run (&runs)[3], const fuzz::ServiceHarness& harness, bool recovered) {
  long violations = 0;
  std::printf("%-10s %12s %12s %12s %12s %10s\n", "target", "executions", "per second", "accepted",
              "rejected", "findings");
  for (const Run& r : runs) {
    std::printf("%-10s %12ld %12.0f %12ld %12ld %10ld%s%s\n", r.name, r.findings.executions,
                r.findings.executions / r.seconds, r.findings.accepted, r.findings.rejected,
                r.findings.violations, r.findings.violations ? "  first: " : "",
                r.findings.first.c_str());
    violations += r.findings.violations;
  }
  const Vector3 p = harness.vehicle_position();
  std::printf(
      "service: %ld plans published (%ld new, the last at step %ld), %s after the storm (last "
      "status: %s; the vehicle at %.1f, %.1f, %.1f)\n",
      harness.plans(), harness.new_plans(), harness.last_new_plan_step(),
      recovered ? "planning again" : "NOT planning", harness.last_status().c_str(), p.x(), p.y(),
      p.z());
  return violations;
}

nlohmann::json summary_json(std::uint64_t seed, const Run (&runs)[3],
                            const fuzz::ServiceHarness& harness, bool recovered) {
  nlohmann::json targets = nlohmann::json::array();
  for (const Run& r : runs) {
    targets.push_back({{"name", r.name},
                       {"executions", r.findings.executions},
                       {"per_second", r.findings.executions / r.seconds},
                       {"findings", r.findings.violations},
                       {"first_finding", r.findings.first}});
  }
  return {{"seed", seed},
          {"targets", targets},
          {"service_plans", harness.plans()},
          {"service_new_plans", harness.new_plans()},
          {"service_last_new_plan_step", harness.last_new_plan_step()},
          {"recovered", recovered}};
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int code = parse_options(argc, argv, o); code >= 0) return code;
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(o.scenario_path, scenario);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-fuzz: %s\n", loaded.error.c_str());
    return 2;
  }
  std::fprintf(stderr, "dmoc-fuzz: seed %llu, %.0f s per target\n",
               static_cast<unsigned long long>(o.seed), o.seconds);
  // OctoMap's reader prints a line for every blob it reads: quiet while fuzzing (the
  // seed above replays a crash), stderr back for the report.
  std::fflush(stderr);
  const int saved_stderr = dup(2);
  const int null = open("/dev/null", O_WRONLY);
  if (null >= 0) dup2(null, 2);
  Run runs[3] = {{"decoders", {}, 0.0}, {"datagrams", {}, 0.0}, {"service", {}, 0.0}};
  fuzz_messages(o, runs[0], runs[1]);
  fuzz::ServiceHarness harness(scenario, o.seed + 2);
  run_for(o.service_seconds >= 0.0 ? o.service_seconds : o.seconds, o.service_steps, runs[2],
          [&](fuzz::Findings& f) { harness.step(f); });
  const bool recovered = harness.recovers(10);
  if (saved_stderr >= 0) dup2(saved_stderr, 2);
  if (null >= 0) close(null);
  const long violations = print_report(runs, harness, recovered);
  if (!o.json.empty() &&
      !process::write_json_file(o.json, summary_json(o.seed, runs, harness, recovered))) {
    std::fprintf(stderr, "dmoc-fuzz: cannot write %s\n", o.json.c_str());
    return 1;
  }
  return violations == 0 && recovered ? 0 : 1;
}
