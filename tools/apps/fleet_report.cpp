// dmoc-fleet-report: the fleet's separation monitor and summary. Reads a fleet's LCM log
// (every vehicle's states on its own channels) and the fleet file flown, and writes
// summary.json and table.md: the least hull-to-hull distance of any two vehicles (exact,
// libccd, in the downwash metric, at every state of either), which pair and when; and per
// vehicle, arrival at its last goal and the time from its first, path length and stops,
// with what dmoc-flight-report wrote for it (DIR/vehicle_N/summary.json: clearance,
// replan times, fallbacks), when present; the flown cost (18) of each vehicle from its
// first goal to arrival, and for 2 to 4 vehicles with one goal each, the fleet's joint
// reference (dmoc-solve --fleet) against it. Exit 0 when no two vehicles came within d_v.
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/config/scenario_config.hpp"
#include "dmoc/fleet/fleet_reference.hpp"
#include "dmoc/fleet/separation_monitor.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;

struct Flight {
  std::vector<fleet::TimedState> states;
  std::vector<Vector3> velocities;
  std::vector<fleet::ControlSample> controls;  // t: s since the first goal's utime (set later)
  std::int64_t first_goal = 0;
  int bad = 0;
};

void read_log(lcm::LogFile& log, const config::Fleet& fleet, std::vector<Flight>& flights) {
  vehicle_state_t state;
  goal_t goal;
  messages::Check reason;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    for (std::size_t i = 0; i < fleet.vehicles.size(); ++i) {
      const int id = fleet.vehicles[i].id;
      Flight& f = flights[i];
      if (event->channel == process::vehicle_channel(process::channel::state, id)) {
        if (!messages::decode(event->data, event->datalen, state, reason)) {
          ++f.bad;
        } else {
          const ContinuousState s = messages::to_state(state);
          f.states.push_back({state.utime, s.R, s.p});
          f.velocities.push_back(s.v);
          f.controls.push_back({1e-6 * static_cast<double>(state.utime),
                                Vector2(state.u_c, state.u_psi),
                                Vector2(state.alpha_p, state.alpha_r)});
        }
      } else if (event->channel == process::vehicle_channel(process::channel::goal, id) &&
                 f.first_goal == 0 && messages::decode(event->data, event->datalen, goal, reason)) {
        f.first_goal = goal.utime;
      }
    }
  }
}

// Arrival (within tolerance of the last goal, slower than 0.3 m/s), path length and stops
// (slower than 0.2 m/s, farther than the tolerance from the goal, after moving) from the
// first goal on.
nlohmann::json vehicle_json(const config::FleetVehicle& v, const Flight& f, double tolerance,
                            const planner::CostWeights& weights) {
  const Vector3 goal = v.goals.back().p;
  double length = 0.0, arrival = -1.0;
  int stops = 0;
  bool moving = false;
  for (std::size_t k = 1; k < f.states.size(); ++k) {
    if (f.first_goal == 0 || f.states[k].utime < f.first_goal) continue;
    const double t = 1e-6 * static_cast<double>(f.states[k].utime - f.first_goal);
    length += (f.states[k].p - f.states[k - 1].p).norm();
    const double speed = f.velocities[k].norm(), to_goal = (f.states[k].p - goal).norm();
    if (arrival < 0.0 && to_goal < tolerance && speed < 0.3) arrival = t;
    if (arrival >= 0.0) continue;
    if (speed > 1.0) moving = true;
    if (moving && speed < 0.2 && to_goal > tolerance) {
      ++stops;
      moving = false;
    }
  }
  std::vector<fleet::ControlSample> flown;
  const double first = 1e-6 * static_cast<double>(f.first_goal);
  for (const fleet::ControlSample& c : f.controls)
    if (arrival >= 0.0 && c.t >= first && c.t <= first + arrival) flown.push_back(c);
  return {{"vehicle", v.id},
          {"arrived", arrival >= 0.0},
          {"cost", arrival >= 0.0 ? nlohmann::json(fleet::control_cost(flown, weights)) : nullptr},
          {"arrival_time_s", arrival},
          {"path_length_m", length},
          {"stops", stops},
          {"states", f.states.size()},
          {"undecodable_states", f.bad}};
}

// The flown cost of the fleet against its joint reference's, when there is one.
nlohmann::json cost_json(const fleet::FleetSetup& setup, double d_v, const nlohmann::json& rows) {
  double flown = 0.0;
  for (const nlohmann::json& v : rows) {
    if (!v["cost"].is_number()) return {{"reference", "not every vehicle arrived"}};
    flown += v["cost"].get<double>();
  }
  fleet::FleetReferenceOptions options;
  options.separation_distance = d_v;
  const fleet::FleetReference r = fleet::solve_fleet_reference(setup, options);
  if (!r.error.empty()) return {{"flown", flown}, {"reference", r.error}};
  const planner::SolveSummary& joint = r.joint.summary;
  nlohmann::json out = {{"flown", flown},
                        {"joint", joint.cost},
                        {"reference", planner::to_string(joint.status)},
                        {"joint_closest_m", r.joint.closest}};
  if (joint.status == planner::SolveStatus::converged) out["flown_over_joint"] = flown / joint.cost;
  return out;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream file(path);
  if (!file) return nullptr;
  nlohmann::json value = nlohmann::json::parse(file, nullptr, false);
  return value.is_discarded() ? nlohmann::json(nullptr) : value;
}

std::string number(const nlohmann::json& value, const char* format) {
  if (!value.is_number()) return "-";
  char text[32];
  std::snprintf(text, sizeof text, format, value.get<double>());
  return text;
}

void write_table(const std::string& path, const nlohmann::json& summary) {
  std::ofstream out(path);
  const nlohmann::json& s = summary["separation"];
  out << "Closest: vehicles " << s["vehicles"][0] << " and " << s["vehicles"][1] << ", "
      << number(s["min_separation_m"], "%.2f") << " m hull to hull (downwash metric; d_v "
      << number(s["d_v_m"], "%.2f") << " m) at " << number(s["time_s"], "%.2f") << " s; "
      << s["violations"] << " instants below d_v.\n\n";
  if (summary.contains("network")) {
    const nlohmann::json& n = summary["network"];
    out << "Network (dmoc-fleet-relay): " << n["offered"] << " datagrams between vehicles, "
        << number(n["lost_percent"], "%.1f") << " % lost or cut (longest burst "
        << n["longest_burst"] << "), " << n["duplicated"] << " duplicated; delay measured p50 "
        << number(n["measured_delay_ms"]["p50"], "%.1f") << " ms, p99 "
        << number(n["measured_delay_ms"]["p99"], "%.1f") << " ms.\n\n";
  }
  out << "| vehicle | arrived | time (s) | path (m) | closest (m) | clearance (m) | replan p50 / "
         "p99 (ms) | fallbacks | stops |\n|---:|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const nlohmann::json& v : summary["vehicles"]) {
    const nlohmann::json& r = v["report"];
    const bool has = r.is_object();
    out << "| " << v["vehicle"] << " | " << (v["arrived"].get<bool>() ? "yes" : "no") << " | "
        << number(v["arrival_time_s"], "%.2f") << " | " << number(v["path_length_m"], "%.1f")
        << " | " << number(v["closest_m"], "%.2f") << " | "
        << (has && r["min_clearance"].is_number() && r["min_clearance"].get<double>() >= 0.0
                ? number(r["min_clearance"], "%.2f")
                : "-")
        << " | " << (has ? number(r["replan_ms"]["p50"], "%.2f") : "-") << " / "
        << (has ? number(r["replan_ms"]["p99"], "%.2f") : "-") << " | "
        << (has ? number(r["fallback_plans"], "%.0f") : "-") << " | " << v["stops"] << " |\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string log_path, fleet_path, output = ".";
  int vehicles = 0;
  std::uint64_t seed = 0;
  double d_v = 1.0;  // the daemon's --separation default
  process::CommandLine command_line("dmoc-fleet-report",
                                    "A fleet's separation monitor and summary, from its log.");
  command_line.positional("log", log_path, "the fleet's LCM log");
  command_line.positional("fleet", fleet_path, "the fleet YAML flown");
  command_line.option("--vehicles", vehicles, "as flown (0: the file's)", 0, 16);
  command_line.option("--seed", seed, "as flown");
  command_line.option("--separation", d_v, "d_v (m)", 0.0, 100.0);
  command_line.option("--output", output, "where summary.json and table.md go");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  fleet::FleetSetup setup;  // the fleet, its scenario (maps cached) and simulated vehicle
  const config::LoadResult loaded = fleet::load_fleet_setup(
      fleet_path, {vehicles, seed}, config::LoadOptions{config::default_map_cache()}, setup);
  const config::Fleet& fleet = setup.fleet;
  const config::Scenario& scenario = setup.scenario;
  if (!loaded.ok) return std::fprintf(stderr, "dmoc-fleet-report: %s\n", loaded.error.c_str()), 2;
  lcm::LogFile log(log_path, "r");
  if (!log.good())
    return std::fprintf(stderr, "dmoc-fleet-report: cannot read %s\n", log_path.c_str()), 1;
  std::vector<Flight> flights(fleet.vehicles.size());
  read_log(log, fleet, flights);
  std::vector<int> ids;
  std::vector<std::vector<fleet::TimedState>> flown;
  std::int64_t t0 = 0;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    ids.push_back(fleet.vehicles[i].id);
    flown.push_back(flights[i].states);
    if (!flights[i].states.empty() && (t0 == 0 || flights[i].states[0].utime < t0))
      t0 = flights[i].states[0].utime;
  }
  fleet::MonitorOptions monitor;
  monitor.d_v = d_v;
  const fleet::SeparationReport report =
      fleet::monitor_separation(ids, flown, scenario.problem.vehicle.body, monitor);
  nlohmann::json summary;
  summary["fleet"] = fleet.name;
  summary["separation"] = {{"min_separation_m", report.closest.min_separation},
                           {"vehicles", {report.closest.vehicle_a, report.closest.vehicle_b}},
                           {"time_s", 1e-6 * static_cast<double>(report.closest.utime - t0)},
                           {"violations", report.violations},
                           {"d_v_m", d_v}};
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < flights.size(); ++i) {
    nlohmann::json v = vehicle_json(fleet.vehicles[i], flights[i], fleet.tolerance,
                                    fleet::paper_weights(scenario.problem.weights));
    double closest = monitor.cap;
    for (const fleet::PairSeparation& p : report.pairs)
      if (p.vehicle_a == ids[i] || p.vehicle_b == ids[i])
        closest = std::min(closest, p.min_separation);
    v["closest_m"] = closest;
    v["report"] = read_json(output + "/vehicle_" + std::to_string(ids[i]) + "/summary.json");
    rows.push_back(v);
  }
  summary["vehicles"] = rows;
  summary["cost"] = cost_json(setup, d_v, rows);
  // An impaired network's report (dmoc-fleet-relay), when the run had one.
  if (const nlohmann::json network = read_json(output + "/network.json"); network.is_object())
    summary["network"] = network;
  if (!process::write_json_file(output + "/summary.json", summary))
    return std::fprintf(stderr, "dmoc-fleet-report: cannot write %s\n", output.c_str()), 1;
  write_table(output + "/table.md", summary);
  std::printf("closest: vehicles %d and %d, %.2f m at %.2f s; %d instants below d_v %.2f m\n",
              report.closest.vehicle_a, report.closest.vehicle_b, report.closest.min_separation,
              1e-6 * static_cast<double>(report.closest.utime - t0), report.violations, d_v);
  return report.violations == 0 ? 0 : 3;
}
