// dmoc-bench-fleet: fleets flown in one process in lockstep (LockstepFleet), planners
// cycling at once and traffic delivered after each cycle, over seeds (start and goal
// jitter, wind): per fleet size, separation violations (the closest centres in the
// downwash metric against d_v plus both hulls' radii, at every 1 ms step), arrivals, the
// travel time against each vehicle's solo flight, yields, holds, fallbacks, window replan
// times; with --cost (K <= 4), the fleet's flown cost (18) against its joint reference
// (one NLP, dmoc-solve --fleet), and each solo flight's against its own plan alone; the
// traffic's bus load per simulated second and its largest message. With --delay, --loss
// and the rest, the traffic crosses a seeded impaired network (fleet/impairment.hpp), in
// simulated time, and the delay and loss it had are reported.
// Medians over the runs; the JSON has every run.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/fleet/fleet_reference.hpp"
#include "dmoc/fleet/lockstep_fleet.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/process/statistics.hpp"

namespace {

using namespace dmoc;

using Setup = fleet::FleetSetup;

struct Run {
  double closest = 0.0;
  int arrived = 0, yields = 0, holds = 0, fallbacks = 0, plans = 0, stops = 0, dropped_ahead = 0;
  std::vector<double> travel, replan_ms;
  std::vector<double> cost;   ///< flown cost (18) from the last goal to arrival (-1: none)
  double traffic_rate = 0.0;  ///< bytes of traffic per simulated second, all planners
  int largest_traffic = 0;    ///< bytes
  fleet::ImpairmentReport network;
};

// Every full plan's outcome, to stderr: when, which vehicle, its SQP iterations and time;
// every window that fell back, with why; and the planners' warnings.
void trace_full_plans(fleet::LockstepFleetOptions& options, const fleet::LockstepFleet*& clock) {
  options.log = [&clock](int id, int level, const char* text) {
    if (level <= 1)
      std::fprintf(stderr, "t %6.2f vehicle %d: %s\n", clock ? clock->time() : 0.0, id, text);
  };
  options.status = [&clock](int id, const planner_status_t& status) {
    if (status.kind == planner_status_t::KIND_WINDOW && status.status != plan_t::STATUS_OK) {
      std::fprintf(stderr, "t %6.2f vehicle %d: window fell back: %s\n",
                   clock ? clock->time() : 0.0, id, reinterpret_cast<const char*>(status.text));
      return;
    }
    if (status.kind != planner_status_t::KIND_FULL) return;
    std::fprintf(stderr, "t %6.2f vehicle %d: full plan, %d iterations, %.0f ms, status %d: %s\n",
                 clock ? clock->time() : 0.0, id, status.iterations, 1e-3 * status.solve_us,
                 status.status, reinterpret_cast<const char*>(status.text));
  };
}

// `base`: the network and the planners' options every vehicle of the fleet flies with.
Run fly(Setup& s, const fleet::LockstepFleetOptions& base, int only = -1, bool trace = false) {
  fleet::LockstepFleetOptions options = base;
  // Rows for every other vehicle of the fleet (up to 15): the exact check covers them all,
  // and a plan blind to one it is checked against fails the check.
  const int others = static_cast<int>(s.fleet.vehicles.size()) - 1;
  if (only < 0) options.service.horizon.max_neighbours = std::min(others, planner::kMaxNeighbours);
  const fleet::LockstepFleet* clock = nullptr;
  if (trace) trace_full_plans(options, clock);
  fleet::LockstepFleet lockstep(s.scenario, s.vehicle, s.sim_options, options);
  clock = &lockstep;
  for (int i = 0; i < static_cast<int>(s.fleet.vehicles.size()); ++i)
    if (only < 0 || only == i) lockstep.add(s.fleet.vehicles[static_cast<std::size_t>(i)]);
  lockstep.run(s.fleet);
  Run run;
  run.closest = lockstep.closest_centres();
  run.traffic_rate = static_cast<double>(lockstep.traffic().bytes) / lockstep.time();
  run.largest_traffic = lockstep.traffic().largest;
  run.network = lockstep.network_report();
  for (int i = 0; i < lockstep.size(); ++i) {
    const fleet::VehicleRecord& r = lockstep.record(i);
    run.arrived += r.arrived_time >= 0.0;
    run.travel.push_back(r.arrived_time >= 0.0 ? r.arrived_time - r.goal_time : -1.0);
    const planner::CostWeights weights = fleet::paper_weights(s.scenario.problem.weights);
    run.cost.push_back(
        r.arrived_time >= 0.0
            ? fleet::control_cost(fleet::flown_controls(r, r.goal_time, r.arrived_time), weights)
            : -1.0);
    run.replan_ms.insert(run.replan_ms.end(), r.replan_ms.begin(), r.replan_ms.end());
    run.yields += r.yields;
    run.holds += r.waiting_cycles > 0;
    run.fallbacks += r.fallbacks;
    run.stops += r.stops;
    run.dropped_ahead += r.dropped_ahead;
    run.plans += r.plans;
  }
  return run;
}

bool load(const std::string& path, int vehicles, int seed, Setup& s) {
  const config::LoadResult loaded =
      fleet::load_fleet_setup(path, {vehicles, static_cast<std::uint64_t>(seed)},
                              config::LoadOptions{config::default_map_cache()}, s);
  if (!loaded.ok) std::fprintf(stderr, "dmoc-bench-fleet: %s\n", loaded.error.c_str());
  return loaded.ok;
}

// One fleet size over the seeds: its table row, every run into `runs`.
struct Cell {
  int violations = 0, arrived = 0, vehicles = 0, held = 0, fallbacks = 0, plans = 0, yields = 0,
      stops = 0;
  std::vector<double> ratios, closest, replan_ms, cost_ratios, solo_cost_ratios, traffic_rates;
  std::vector<double> delay_p50, delay_p99, lost;  ///< per run: ms, ms, %
  int largest_traffic = 0;
};

// The flown cost against the joint reference's (fleet) and each solo flight's against its
// plan alone; empty (-1) where a flight did not arrive or the reference did not converge.
void compare_costs(const Setup& s, const Run& run, const std::vector<Run>& solo, Cell& cell,
                   nlohmann::json& json) {
  fleet::FleetReferenceOptions options;
  options.separation_distance = daemon::ServiceOptions{}.horizon.separation_distance;
  const fleet::FleetReference reference = fleet::solve_fleet_reference(s, options);
  double flown = 0.0, solo_flown = 0.0, solo_plans = 0.0;
  bool all =
      reference.error.empty() && reference.joint.summary.status == planner::SolveStatus::converged;
  for (std::size_t i = 0; all && i < run.cost.size(); ++i) {
    all = run.cost[i] > 0.0 && solo[i].cost[0] > 0.0;
    flown += run.cost[i];
    solo_flown += all ? solo[i].cost[0] : 0.0;
    solo_plans += all ? reference.solo_costs[i] : 0.0;
  }
  json["cost_flown"] = run.cost;
  json["cost_joint"] = reference.joint.costs;
  json["cost_solo_plans"] = reference.solo_costs;
  json["joint_status"] = reference.error.empty()
                             ? planner::to_string(reference.joint.summary.status)
                             : reference.error;
  if (!all) return;
  cell.cost_ratios.push_back(flown / reference.joint.summary.cost);
  cell.solo_cost_ratios.push_back(solo_flown / solo_plans);
}

Cell measure(const std::string& path, int K, int first_seed, int seeds, bool trace, bool cost,
             fleet::LockstepFleetOptions base, nlohmann::json& runs) {
  Cell cell;
  for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
    Setup s;
    if (!load(path, K, seed, s)) std::exit(1);
    const double bound = s.centre_bound();
    base.network.seed = static_cast<std::uint64_t>(seed);
    const Run run = fly(s, base, -1, trace);
    std::vector<double> solo;
    std::vector<Run> solo_runs;
    for (int i = 0; i < K; ++i) {
      solo_runs.push_back(fly(s, {}, i));
      solo.push_back(solo_runs.back().travel[0]);
      if (run.travel[i] > 0.0 && solo.back() > 0.0)
        cell.ratios.push_back(run.travel[i] / solo.back());
    }
    cell.violations += run.closest < bound;
    cell.arrived += run.arrived;
    cell.vehicles += K;
    cell.held += run.holds;
    cell.yields += run.yields;
    cell.fallbacks += run.fallbacks;
    cell.stops += run.stops;
    cell.plans += run.plans;
    cell.closest.push_back(run.closest);
    cell.traffic_rates.push_back(run.traffic_rate);
    cell.largest_traffic = std::max(cell.largest_traffic, run.largest_traffic);
    cell.delay_p50.push_back(1e3 * run.network.delay_p50);
    cell.delay_p99.push_back(1e3 * run.network.delay_p99);
    cell.lost.push_back(100.0 * run.network.lost_fraction());
    cell.replan_ms.insert(cell.replan_ms.end(), run.replan_ms.begin(), run.replan_ms.end());
    nlohmann::json json = {{"vehicles", K},
                           {"seed", seed},
                           {"closest_centres", run.closest},
                           {"bound", bound},
                           {"arrived", run.arrived},
                           {"travel", run.travel},
                           {"solo", solo},
                           {"yields", run.yields},
                           {"held", run.holds},
                           {"fallbacks", run.fallbacks},
                           {"stops", run.stops},
                           {"dropped_ahead", run.dropped_ahead},
                           {"plans", run.plans},
                           {"traffic_bytes_per_s", run.traffic_rate},
                           {"largest_traffic_bytes", run.largest_traffic},
                           {"network",
                            {{"sent", run.network.sent},
                             {"lost", run.network.lost},
                             {"cut", run.network.cut},
                             {"duplicated", run.network.duplicated},
                             {"longest_burst", run.network.longest_burst},
                             {"delay_p50_s", run.network.delay_p50},
                             {"delay_p99_s", run.network.delay_p99}}}};
    if (cost && K <= fleet::kMaxReferenceVehicles) compare_costs(s, run, solo_runs, cell, json);
    runs.push_back(json);
    std::fprintf(stderr, "K %d seed %d: closest %.2f m, arrived %d of %d\n", K, seed, run.closest,
                 run.arrived, K);
  }
  return cell;
}

double median_or_zero(const std::vector<double>& values) {
  return values.empty() ? 0.0 : process::median(values);
}

double worst(const std::vector<double>& values) {
  return values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "config/fleets/circle.yaml", sizes = "2,4,8", json_path;
  int seeds = 10, first_seed = 1;
  bool trace = false, cost = false;
  process::CommandLine command_line("dmoc-bench-fleet",
                                    "fleets flown in lockstep in one process, over seeds");
  command_line.positional("fleet", path, "fleet YAML", false);
  command_line.option("--vehicles", sizes, "fleet sizes, comma-separated");
  command_line.option("--seeds", seeds, "how many seeds", 1, 1000);
  command_line.option("--first-seed", first_seed, "the first seed", 1, 1000000);
  command_line.option("--json", json_path, "every run, as JSON");
  command_line.flag("--trace", trace, "every fleet full plan's outcome, to stderr");
  fleet::ImpairmentOptions network;
  double delay_ms = 0.0, jitter_ms = 0.0, loss_percent = 0.0, duplicate_percent = 0.0;
  std::string outages;
  command_line.option("--delay", delay_ms, "ms added to every traffic datagram", 0.0, 60000.0);
  command_line.option("--jitter", jitter_ms, "ms more, uniform (reorders past the send interval)",
                      0.0, 60000.0);
  command_line.option("--loss", loss_percent, "% of datagrams lost (per receiver)", 0.0, 99.0);
  command_line.option("--burst", network.burst, "mean run of losses (datagrams; 1: independent)",
                      1.0, 1e6);
  command_line.option("--duplicate", duplicate_percent, "% of datagrams delivered twice", 0.0,
                      100.0);
  command_line.option("--outage", outages,
                      "links cut, comma-separated ID:FROM-TO (s of simulated time), e.g. 2:10-11");
  double commit_delay = daemon::ServiceOptions{}.commit_delay;
  command_line.option("--commit-delay", commit_delay,
                      "s: the windows' delay check (-1: measured, 0: none)", -1.0, 10.0);
  command_line.flag("--cost", cost,
                    "K <= 4: the flown cost against the joint reference's, and solo flights' "
                    "against their plans");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  network.delay = 1e-3 * delay_ms;
  network.jitter = 1e-3 * jitter_ms;
  network.loss = 1e-2 * loss_percent;
  network.duplicate = 1e-2 * duplicate_percent;
  for (const std::string& text : process::split_list(outages)) {
    fleet::Outage outage;
    if (!fleet::parse_outage(text, outage)) {
      std::fprintf(stderr, "dmoc-bench-fleet: --outage %s: want ID:FROM-TO, e.g. 2:10-11\n",
                   text.c_str());
      return 2;
    }
    network.outages.push_back(outage);
  }
  if (const std::string error = network.validate(); !error.empty()) {
    std::fprintf(stderr, "dmoc-bench-fleet: the network: %s\n", error.c_str());
    return 2;
  }
  fleet::LockstepFleetOptions base;
  base.network = network;
  base.service.commit_delay = commit_delay;
  nlohmann::json runs = nlohmann::json::array();
  std::printf(
      "| K | runs | violations | arrived | travel / solo (median, worst) | closest (m) | "
      "yields / vehicle | stops / vehicle | held | fallbacks | replan p50 / p99 (ms) | cost flown "
      "/ joint "
      "(median, worst) | solo flown / plan | traffic (kB/s; largest, B) | network delay p50 / "
      "p99 (ms), lost |\n"
      "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& size : process::split_list(sizes)) {
    const int K = std::stoi(size);
    const Cell c = measure(path, K, first_seed, seeds, trace, cost, base, runs);
    std::printf(
        "| %d | %d | %d | %d / %d | %.2f, %.2f | %.2f (min %.2f) | %.2f | %.2f | %d | %.1f %% | "
        "%.2f / %.2f | %.3f, %.3f | %.3f | %.1f; %d | %.0f / %.0f, %.1f %% |\n",
        K, seeds, c.violations, c.arrived, c.vehicles, median_or_zero(c.ratios), worst(c.ratios),
        process::median(c.closest), *std::min_element(c.closest.begin(), c.closest.end()),
        static_cast<double>(c.yields) / c.vehicles, static_cast<double>(c.stops) / c.vehicles,
        c.held, c.plans ? 100.0 * c.fallbacks / c.plans : 0.0,
        process::percentile(c.replan_ms, 0.5), process::percentile(c.replan_ms, 0.99),
        median_or_zero(c.cost_ratios), worst(c.cost_ratios), median_or_zero(c.solo_cost_ratios),
        1e-3 * median_or_zero(c.traffic_rates), c.largest_traffic, median_or_zero(c.delay_p50),
        median_or_zero(c.delay_p99), median_or_zero(c.lost));
    std::fflush(stdout);
  }
  if (!json_path.empty()) std::ofstream(json_path) << runs.dump(1) << "\n";
  return 0;
}
