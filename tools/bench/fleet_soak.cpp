// dmoc-fleet-soak: a fleet in lockstep, in process, for a long simulated flight over an
// impaired network: each vehicle, once it has held its goal for 1 s (or 60 s after it was
// sent), is sent a new random goal inside the circle fleet's disc, away from every other
// vehicle and goal. Reports the separation (the closest centres in the downwash metric,
// the steps and episodes below d_v plus both hulls' radii, and within those, the steps and
// episodes with hulls below d_v: the violations), goals sent and reached,
// plans published and invalid ones (message checks, discrete dynamics to 1e-6), stops,
// fallbacks, what the network did, and the process's resident memory at start, after
// warm-up (5 simulated minutes), at its maximum and at the end. A progress line a minute.
//   dmoc-fleet-soak [--vehicles K] [--minutes m] [--delay ms] [--loss %] [--seed S] [--json F]
//                   [--trace-from s]
// Exit status 0 only with no step below d_v (hull to hull), no invalid plan, goals reached
// and none timed out.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dmoc/fleet/fleet_setup.hpp"
#include "dmoc/fleet/lockstep_fleet.hpp"
#include "dmoc/planner/verify/separation_check.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;

struct Goals {
  std::vector<Vector3> current;
  std::vector<double> sent, held_since;
  long sent_count = 0, reached = 0, timed_out = 0;
};

// A goal in the disc (radius `radius`, altitude 3-7 m) at least `apart` from every
// vehicle and every other goal.
Vector3 random_goal(std::mt19937_64& random, const fleet::LockstepFleet& lockstep,
                    const Goals& goals, int index, double radius, double apart) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Vector3 p = Vector3::Zero();
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double r = radius * std::sqrt(unit(random)), angle = 2.0 * M_PI * unit(random);
    p = Vector3(r * std::cos(angle), r * std::sin(angle), 3.0 + 4.0 * unit(random));
    bool clear = true;
    for (int j = 0; j < lockstep.size() && clear; ++j)
      clear = (lockstep.state(j).p - p).norm() >= apart &&
              (j == index || (goals.current[static_cast<std::size_t>(j)] - p).norm() >= apart);
    if (clear) break;
  }
  return p;
}

// Every pair whose centres are below the bound now (downwash metric), with where they are.
void trace_pairs(const fleet::LockstepFleet& lockstep, const fleet::LockstepFleetOptions& options,
                 const BodyGeometry& body, double t) {
  const Vector3 downwash(1.0, 1.0, 1.0 / options.service.horizon.separation_vertical_scale);
  for (int a = 0; a < lockstep.size(); ++a)
    for (int b = a + 1; b < lockstep.size(); ++b) {
      const ContinuousState &x = lockstep.state(a), &y = lockstep.state(b);
      const double d = downwash.cwiseProduct(x.p - y.p).norm();
      if (d >= options.centre_bound) continue;
      const double hulls = planner::hull_separation(
          body, x.R, x.p, body, y.R, y.p, options.service.horizon.separation_vertical_scale);
      std::fprintf(stderr,
                   "t %8.2f vehicles %d and %d: centres %.2f m, hulls %.2f m, at (%.1f %.1f "
                   "%.1f) %.1f m/s and (%.1f %.1f %.1f) %.1f m/s\n",
                   t, lockstep.record(a).id, lockstep.record(b).id, d, hulls, x.p.x(), x.p.y(),
                   x.p.z(), x.v.norm(), y.p.x(), y.p.y(), y.p.z(), y.v.norm());
    }
}

}  // namespace

int main(int argc, char** argv) {
  int vehicles = 8;
  double minutes = 60.0, delay_ms = 100.0, loss_percent = 10.0;
  std::uint64_t seed = 1;
  std::string json_path;
  double trace_from = -1.0;
  process::CommandLine command_line(
      "dmoc-fleet-soak",
      "A lockstep fleet soak: random goals over an impaired network for simulated minutes; "
      "separation, arrivals, invalid plans, RSS.");
  command_line.option("--vehicles", vehicles, "fleet size", 2, 16);
  command_line.option("--minutes", minutes, "simulated minutes", 0.1, 1e4);
  command_line.option("--delay", delay_ms, "ms added to every traffic datagram", 0.0, 60000.0);
  command_line.option("--loss", loss_percent, "% of datagrams lost (independently)", 0.0, 99.0);
  command_line.option("--seed", seed, "the goals', the wind's and the network's seed");
  command_line.option("--json", json_path, "write the report here");
  command_line.option("--trace-from", trace_from,
                      "from this simulated second on, the planners' warnings and every pair "
                      "below the bound, to stderr (-1: none)");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;

  fleet::FleetSetup setup;
  const config::LoadResult loaded =
      fleet::load_fleet_setup("config/fleets/circle.yaml", {vehicles, seed},
                              config::LoadOptions{config::default_map_cache()}, setup);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-fleet-soak: %s (run it from the repository's root)\n",
                 loaded.error.c_str());
    return 1;
  }
  fleet::LockstepFleetOptions options;
  options.keep_flown = false;
  options.check_plans = true;
  options.centre_bound = setup.centre_bound();
  options.service.horizon.max_neighbours = std::min(vehicles - 1, planner::kMaxNeighbours);
  options.network.delay = 1e-3 * delay_ms;
  options.network.loss = 1e-2 * loss_percent;
  options.network.seed = seed;
  const fleet::LockstepFleet* clock = nullptr;
  if (trace_from >= 0.0)
    options.log = [&clock, trace_from](int id, int level, const char* text) {
      if (clock && clock->time() >= trace_from && level <= 1)
        std::fprintf(stderr, "t %8.2f vehicle %d: %s\n", clock->time(), id, text);
    };
  fleet::LockstepFleet lockstep(setup.scenario, setup.vehicle, setup.sim_options, options);
  clock = &lockstep;
  Goals goals;
  for (const config::FleetVehicle& v : setup.fleet.vehicles) {
    config::FleetVehicle hovering = v;
    hovering.goals.clear();  // goals come from the soak
    lockstep.add(hovering);
    goals.current.push_back(v.start);
    goals.sent.push_back(-1.0);
    goals.held_since.push_back(-1.0);
  }
  std::mt19937_64 random(seed);
  const double rss_start = process::resident_megabytes();
  double rss_warm = 0.0, rss_max = rss_start;
  const auto wall_start = std::chrono::steady_clock::now();
  const double end = 60.0 * minutes, tolerance = setup.fleet.tolerance;
  double next_minute = 60.0;
  while (lockstep.time() < end) {
    if (!lockstep.fly(0.1)) {
      std::fprintf(stderr, "dmoc-fleet-soak: a simulator failed to integrate\n");
      break;
    }
    const double t = lockstep.time();
    if (trace_from >= 0.0 && t >= trace_from)
      trace_pairs(lockstep, options, setup.scenario.problem.vehicle.body, t);
    for (int i = 0; i < lockstep.size(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      const ContinuousState& s = lockstep.state(i);
      const bool held = (s.p - goals.current[k]).norm() < tolerance && s.v.norm() < 0.3;
      goals.held_since[k] = held ? (goals.held_since[k] < 0.0 ? t : goals.held_since[k]) : -1.0;
      const bool reached = goals.sent[k] >= 0.0 && held && t - goals.held_since[k] >= 1.0;
      const bool timed_out = goals.sent[k] >= 0.0 && t - goals.sent[k] > 60.0;
      if (!(reached || timed_out || (goals.sent[k] < 0.0 && t >= 1.0 + 0.5 * i))) continue;
      goals.reached += reached;
      goals.timed_out += timed_out && !reached;
      goals.current[k] = random_goal(random, lockstep, goals, i, 25.0, 6.0);
      lockstep.send_goal(i, goals.current[k],
                         2.0 * M_PI * std::uniform_real_distribution<double>(0.0, 1.0)(random));
      goals.sent[k] = t;
      goals.held_since[k] = -1.0;
      ++goals.sent_count;
    }
    if (t >= next_minute) {
      const double rss = process::resident_megabytes();
      rss_max = std::max(rss_max, rss);
      if (next_minute == 300.0) rss_warm = rss;
      std::fprintf(stderr,
                   "%5.0f s: goals %ld sent, %ld reached, %ld timed out; closest %.2f m; "
                   "%ld steps below the bound, %ld below d_v; RSS %.1f MB\n",
                   t, goals.sent_count, goals.reached, goals.timed_out, lockstep.closest_centres(),
                   lockstep.steps_below(), lockstep.steps_below_d_v(), rss);
      next_minute += 60.0;
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  long plans = 0, fallbacks = 0, stops = 0, invalid = 0;
  for (int i = 0; i < lockstep.size(); ++i) {
    const fleet::VehicleRecord& r = lockstep.record(i);
    plans += r.plans;
    fallbacks += r.fallbacks;
    stops += r.stops;
    invalid += r.invalid_plans;
  }
  const double rss_end = process::resident_megabytes();
  const fleet::ImpairmentReport network = lockstep.network_report();
  const nlohmann::json report = {
      {"vehicles", vehicles},
      {"simulated_s", lockstep.time()},
      {"wall_s", wall},
      {"delay_ms", delay_ms},
      {"loss_percent", loss_percent},
      {"seed", seed},
      {"closest_centres_m", lockstep.closest_centres()},
      {"closest_time_s", lockstep.closest_time()},
      {"centre_bound_m", options.centre_bound},
      {"steps_below", lockstep.steps_below()},
      {"episodes_below", lockstep.episodes_below()},
      {"closest_hulls_m", lockstep.closest_hulls()},
      {"steps_below_d_v", lockstep.steps_below_d_v()},
      {"episodes_below_d_v", lockstep.episodes_below_d_v()},
      {"goals_sent", goals.sent_count},
      {"goals_reached", goals.reached},
      {"goals_timed_out", goals.timed_out},
      {"plans", plans},
      {"fallbacks", fallbacks},
      {"stops", stops},
      {"invalid_plans", invalid},
      {"network",
       {{"sent", network.sent},
        {"lost_percent", 100.0 * network.lost_fraction()},
        {"delay_p50_ms", 1e3 * network.delay_p50},
        {"delay_p99_ms", 1e3 * network.delay_p99}}},
      {"rss_mb", {{"start", rss_start}, {"warm", rss_warm}, {"max", rss_max}, {"end", rss_end}}}};
  std::printf("%s\n", report.dump(2).c_str());
  if (!json_path.empty() && !process::write_json_file(json_path, report)) {
    std::fprintf(stderr, "dmoc-fleet-soak: cannot write %s\n", json_path.c_str());
    return 1;
  }
  return lockstep.steps_below_d_v() == 0 && invalid == 0 && goals.reached > 0 &&
                 goals.timed_out == 0
             ? 0
             : 1;
}
