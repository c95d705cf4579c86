// dmoc-flight-report: reads an LCM log of a flight (states, plans, planner status) and
// writes summary.json: arrival, tracking error against the plan in force, the exact
// clearance of the flown path against the scenario's map, and replan latencies.
#include <octomap/OcTree.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double position = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(position);
  const double s = position - i;
  return i + 1 < v.size() ? (1 - s) * v[i] + s * v[i + 1] : v[i];
}

// Position of a plan at time t_us, from its knots (linear between knots).
Vector3 plan_position(const plan_t& plan, std::int64_t t_us) {
  const double t = 1e-6 * static_cast<double>(t_us - plan.start_utime);
  if (t <= plan.knots[0].t)
    return Vector3(plan.knots[0].p[0], plan.knots[0].p[1], plan.knots[0].p[2]);
  for (int k = 0; k + 1 < plan.n; ++k) {
    const plan_knot_t& a = plan.knots[k];
    const plan_knot_t& b = plan.knots[k + 1];
    if (t <= b.t) {
      const double s = (t - a.t) / (b.t - a.t);
      return (1 - s) * Vector3(a.p[0], a.p[1], a.p[2]) + s * Vector3(b.p[0], b.p[1], b.p[2]);
    }
  }
  const plan_knot_t& last = plan.knots[plan.n - 1];
  return Vector3(last.p[0], last.p[1], last.p[2]);
}

// The flown path (10 Hz) and the goal's first full plan, for tools/scripts/plot_flight.
nlohmann::json flown_json(const std::vector<vehicle_state_t>& states, const plan_t& plan,
                          const Vector3& goal) {
  nlohmann::json flown = nlohmann::json::array(), planned = nlohmann::json::array();
  const std::int64_t t0 = states.front().utime;
  for (std::size_t i = 0; i < states.size(); i += 10) {
    const vehicle_state_t& s = states[i];
    flown.push_back({{"t", 1e-6 * static_cast<double>(s.utime - t0)},
                     {"p", {s.p[0], s.p[1], s.p[2]}},
                     {"q", {s.q[0], s.q[1], s.q[2], s.q[3]}}});
  }
  for (int k = 0; k < plan.n; ++k) {
    const plan_knot_t& knot = plan.knots[k];
    planned.push_back({{"t", 1e-6 * static_cast<double>(plan.start_utime - t0) + knot.t},
                       {"p", {knot.p[0], knot.p[1], knot.p[2]}}});
  }
  return {{"goal", {goal.x(), goal.y(), goal.z()}}, {"flown", flown}, {"planned", planned}};
}

// A CSV field: quoted, with quotes doubled (status texts hold commas).
std::string csv_quoted(const char* text) {
  std::string quoted = "\"";
  for (const char* c = text; *c; ++c) {
    if (*c == '"') quoted += '"';
    quoted += *c;
  }
  return quoted + '"';
}

double maximum(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

}  // namespace

int main(int argc, char** argv) {
  std::string log_path, scenario_path, output, flown_path, statuses_path;
  std::string goal_text;
  process::CommandLine command_line("dmoc-flight-report",
                                    "Summarizes a flight's LCM log: arrival, tracking error, "
                                    "exact clearance of the flown path, replan latencies.");
  command_line.positional("log", log_path, "the flight's LCM log");
  command_line.positional("scenario", scenario_path, "the scenario YAML flown");
  command_line.positional("goal", goal_text, "the last goal, x,y,z");
  command_line.positional("summary", output, "summary.json to write");
  command_line.option("--flown", flown_path, "write the flown path and the first plan (JSON)");
  command_line.option("--statuses", statuses_path, "write every planner status (CSV)");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::FILE* statuses_csv = nullptr;
  if (!statuses_path.empty()) {
    statuses_csv = std::fopen(statuses_path.c_str(), "w");
    if (!statuses_csv) {
      std::fprintf(stderr, "dmoc-flight-report: cannot write %s\n", statuses_path.c_str());
      return 1;
    }
    std::fprintf(statuses_csv,
                 "utime,plan_id,goal_id,iterations,solve_ms,check_ms,allocations,"
                 "status,text\n");
  }
  std::vector<double> goal_values;
  if (!process::parse_numbers(goal_text, goal_values, 3, 3)) {
    std::fprintf(stderr, "dmoc-flight-report: the goal is x,y,z, not '%s'\n", goal_text.c_str());
    return 2;
  }
  const Vector3 goal(goal_values[0], goal_values[1], goal_values[2]);
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(scenario_path, scenario);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-flight-report: %s\n", loaded.error.c_str());
    return 2;
  }
  lcm::LogFile log(log_path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "dmoc-flight-report: cannot read %s\n", log_path.c_str());
    return 1;
  }
  std::vector<vehicle_state_t> states;
  std::vector<double> replan_ms, full_ms, check_ms, feedback_ms, prepare_ms;
  std::vector<long> allocations;
  std::vector<plan_t> plans_by_order;  // kept only until the goal's first plan is known
  std::int64_t goal_utime = 0, goal_plan_id = 0;
  std::int64_t last_goal_id = 0, last_goal_utime = 0;  // the last goal flown (a sequence)
  plan_t goal_plan{};
  plan_t plan{}, pending{};  // the plan flown, and one that starts later
  bool has_plan = false, has_pending = false;
  std::int64_t now = 0;  // the latest state's time
  // The reference's jump where a plan takes over from the one flown: how far the new plan's
  // position is from the old one's at that instant (what the tracking controller sees).
  std::vector<double> jumps;
  auto start = [&](const plan_t& next, std::int64_t t_us) {
    if (has_plan) jumps.push_back((plan_position(next, t_us) - plan_position(plan, t_us)).norm());
    plan = next;
    has_plan = true;
    has_pending = false;
  };
  double tracking_max = 0.0;
  // The longest interval between plans as logged (the logger's clock): a planner restart.
  std::int64_t last_plan_logged = 0, gap_from = 0, gap_to = 0;
  int plans = 0, fallbacks = 0, bad = 0;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    const std::string channel = event->channel;
    dmoc::messages::Check reason;
    if (channel == process::channel::state) {
      vehicle_state_t state;
      if (!dmoc::messages::decode(event->data, event->datalen, state, reason)) {
        ++bad;
        continue;
      }
      now = state.utime;
      if (has_pending && now >= pending.start_utime) start(pending, pending.start_utime);
      if (has_plan) {
        const Vector3 p(state.p[0], state.p[1], state.p[2]);
        tracking_max = std::max(tracking_max, (p - plan_position(plan, state.utime)).norm());
      }
      states.push_back(state);
    } else if (channel == process::channel::plan) {
      plan_t incoming;
      if (!dmoc::messages::decode(event->data, event->datalen, incoming, reason) ||
          !dmoc::messages::check(incoming).empty()) {
        ++bad;
        continue;
      }
      // As the vehicle flies them: a plan that starts later waits for its start.
      if (incoming.start_utime > now) {
        pending = incoming;
        has_pending = true;
      } else {
        start(incoming, now);
      }
      if (last_plan_logged != 0 && event->timestamp - last_plan_logged > gap_to - gap_from) {
        gap_from = last_plan_logged;
        gap_to = event->timestamp;
      }
      last_plan_logged = event->timestamp;
      if (goal_plan_id == 0) plans_by_order.push_back(incoming);
      ++plans;
      if (incoming.status != plan_t::STATUS_OK) ++fallbacks;
    } else if (channel == process::channel::status) {
      planner_status_t status;
      if (status.decode(event->data, 0, event->datalen) < 0) {
        ++bad;
        continue;
      }
      if (statuses_csv) {
        std::fprintf(statuses_csv, "%lld,%lld,%lld,%d,%.3f,%.3f,%lld,%d,%s\n",
                     static_cast<long long>(status.utime), static_cast<long long>(status.plan_id),
                     static_cast<long long>(status.goal_id), status.iterations,
                     1e-3 * static_cast<double>(status.solve_us),
                     1e-3 * static_cast<double>(status.check_us),
                     static_cast<long long>(status.allocations), status.status,
                     csv_quoted(reinterpret_cast<const char*>(status.text)).c_str());
      }
      if (status.plan_id <= 0) continue;
      const double ms = 1e-3 * static_cast<double>(status.solve_us);
      check_ms.push_back(1e-3 * static_cast<double>(status.check_us));
      if (status.kind == planner_status_t::KIND_WINDOW) {
        // A window replan; a real-time one's work is its feedback plus the preparation
        // made after the previous cycle.
        const double prepare = 1e-3 * static_cast<double>(status.prepare_us);
        replan_ms.push_back(ms + prepare);
        if (status.prepare_us > 0) {
          feedback_ms.push_back(ms);
          prepare_ms.push_back(prepare);
        }
        if (status.allocations >= 0) allocations.push_back(status.allocations);  // if counted
      } else if (status.kind == planner_status_t::KIND_FULL) {
        full_ms.push_back(ms);  // a full plan (goal, hold, or from scratch)
      }
      if (status.goal_id != 0 && status.goal_id != last_goal_id) {
        last_goal_id = status.goal_id;
        last_goal_utime = status.utime;
      }
      if (status.goal_id != 0 && goal_plan_id == 0 && status.kind == planner_status_t::KIND_FULL) {
        goal_utime = status.utime;
        goal_plan_id = status.plan_id;
        for (const plan_t& p : plans_by_order)
          if (p.plan_id == goal_plan_id) goal_plan = p;
        plans_by_order.clear();
      }
    }
  }
  if (statuses_csv) std::fclose(statuses_csv);
  if (states.empty()) {
    std::fprintf(stderr, "dmoc-flight-report: no states in %s\n", log_path.c_str());
    return 1;
  }
  // Arrival (as dmoc-mission): within 0.5 m of the goal and slower than 0.3 m/s, timed
  // from the (last) goal's first plan.
  double arrival = -1.0;
  const std::int64_t t0 = last_goal_utime != 0 ? last_goal_utime : states.front().utime;
  for (const vehicle_state_t& s : states) {
    if (s.utime < t0) continue;
    const Vector3 p(s.p[0], s.p[1], s.p[2]);
    const Vector3 v(s.velocity[0], s.velocity[1], s.velocity[2]);
    if ((p - goal).norm() < 0.5 && v.norm() < 0.3) {
      arrival = 1e-6 * static_cast<double>(s.utime - t0);
      break;
    }
  }
  // Time the vehicle spent holding position for want of a fresh plan, after the first goal.
  double holding = 0.0;
  const std::int64_t first_goal = goal_utime != 0 ? goal_utime : states.front().utime;
  for (std::size_t i = 0; i + 1 < states.size(); ++i) {
    if (states[i].utime >= first_goal && states[i].mode == vehicle_state_t::MODE_HOLDING)
      holding += 1e-6 * static_cast<double>(states[i + 1].utime - states[i].utime);
  }
  // Exact clearance along the flown path (every 10th state: 10 Hz).
  double min_clearance = -1.0;
  if (scenario.map) {
    planner::ExactCheckOptions check;
    min_clearance = check.search_radius;
    for (std::size_t i = 0; i < states.size(); i += 10) {
      const vehicle_state_t& s = states[i];
      min_clearance = std::min(min_clearance,
                               planner::hull_clearance(*scenario.map, scenario.problem.vehicle.body,
                                                       dmoc::messages::rotation(s.q),
                                                       Vector3(s.p[0], s.p[1], s.p[2]), check));
    }
  }
  if (!flown_path.empty() &&
      !process::write_json_file(flown_path, flown_json(states, goal_plan, goal))) {
    std::fprintf(stderr, "dmoc-flight-report: cannot write %s\n", flown_path.c_str());
    return 1;
  }
  auto quantiles = [](const std::vector<double>& v) {
    return nlohmann::json{
        {"p50", percentile(v, 0.5)}, {"p99", percentile(v, 0.99)}, {"max", maximum(v)}};
  };
  nlohmann::json summary = {
      {"arrived", arrival >= 0.0},
      {"arrival_time_s", arrival},
      {"tracking_error_max_m", tracking_max},
      {"min_clearance", min_clearance},
      {"replan_ms", quantiles(replan_ms)},
      {"feedback_ms", quantiles(feedback_ms)},
      {"prepare_ms", quantiles(prepare_ms)},
      // The largest count per window replan (0: every replan was free; null when the daemon
      // was built without DMOC_COUNT_ALLOCATIONS).
      {"allocations_per_replan", nullptr},
      {"full_plan_ms", {{"p50", percentile(full_ms, 0.5)}, {"max", maximum(full_ms)}}},
      {"exact_check_ms", {{"p50", percentile(check_ms, 0.5)}, {"p99", percentile(check_ms, 0.99)}}},
      {"replans", replan_ms.size()},
      {"plans", plans},
      {"fallback_plans", fallbacks},
      {"reference_jump_m",
       {{"p50", percentile(jumps, 0.5)},
        {"p99", percentile(jumps, 0.99)},
        {"max", maximum(jumps)},
        {"over_0_5_m",
         std::count_if(jumps.begin(), jumps.end(), [](double d) { return d > 0.5; })}}},
      {"undecodable_messages", bad},
      {"states", states.size()},
      {"holding_s", holding},
      {"longest_plan_gap",
       {{"seconds", 1e-6 * static_cast<double>(gap_to - gap_from)},
        {"from_utime", gap_from},
        {"to_utime", gap_to}}}};
  if (!allocations.empty())
    summary["allocations_per_replan"] = *std::max_element(allocations.begin(), allocations.end());
  if (!process::write_json_file(output, summary)) {
    std::fprintf(stderr, "dmoc-flight-report: cannot write %s\n", output.c_str());
    return 1;
  }
  std::printf(
      "arrived %s (t = %.2f s), tracking error max %.2f m, min clearance %.2f m, replan ms p50 "
      "%.2f p99 %.2f, holding %.2f s, reference jump max %.2f m\n",
      arrival >= 0.0 ? "yes" : "no", arrival, tracking_max, min_clearance,
      percentile(replan_ms, 0.5), percentile(replan_ms, 0.99), holding, maximum(jumps));
  return 0;
}
