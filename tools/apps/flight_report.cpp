// dmoc-flight-report: reads an LCM log of a flight (states, plans, planner status) and
// writes summary.json: arrival, tracking error against the plan in force, the exact
// clearance of the flown path against the scenario's map, replan latencies, and the first
// goal's end-game against its full plan (dmoc/flight/end_game.hpp).
#include <octomap/OcTree.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/flight/end_game.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/process/statistics.hpp"

namespace {

using namespace dmoc;
using process::percentile;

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

// What a flight's log holds, read in log order as the vehicle saw it: the states, the plan in
// force at each (a plan that starts later waits for its start), the jumps of the reference
// where a plan takes over, the planner's statuses and their latencies.
class FlightLog {
 public:
  FlightLog(const process::Channels& channels, std::FILE* statuses_csv)
      : channels_(channels), statuses_csv_(statuses_csv) {}

  void read(lcm::LogFile& log) {
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      const std::string channel = event->channel;
      if (channel == channels_.state) {
        on_state(*event);
      } else if (channel == channels_.plan) {
        on_plan(*event);
      } else if (channel == channels_.status) {
        on_status(*event);
      }
    }
  }

  std::vector<vehicle_state_t> states;
  std::vector<double> replan_ms, full_ms, check_ms, feedback_ms, prepare_ms, jumps;
  std::vector<long> allocations;
  plan_t goal_plan{};  // the first goal's first full plan
  std::int64_t goal_utime = 0, last_goal_utime = 0;
  std::int64_t gap_from = 0, gap_to = 0;  // the longest interval between plans logged
  double tracking_max = 0.0;
  int plans = 0, fallbacks = 0, bad = 0;

 private:
  void start(const plan_t& next, std::int64_t t_us) {
    // The reference's jump: how far the new plan's position is from the old one's at that
    // instant (what the tracking controller sees).
    if (has_plan_) jumps.push_back((plan_position(next, t_us) - plan_position(plan_, t_us)).norm());
    plan_ = next;
    has_plan_ = true;
    has_pending_ = false;
  }

  void on_state(const lcm::LogEvent& event) {
    vehicle_state_t state;
    messages::Check reason;
    if (!messages::decode(event.data, event.datalen, state, reason)) {
      ++bad;
      return;
    }
    now_ = state.utime;
    if (has_pending_ && now_ >= pending_.start_utime) start(pending_, pending_.start_utime);
    if (has_plan_) {
      const Vector3 p(state.p[0], state.p[1], state.p[2]);
      tracking_max = std::max(tracking_max, (p - plan_position(plan_, state.utime)).norm());
    }
    states.push_back(state);
  }

  void on_plan(const lcm::LogEvent& event) {
    plan_t incoming;
    messages::Check reason;
    if (!messages::decode(event.data, event.datalen, incoming, reason) ||
        !messages::check(incoming).empty()) {
      ++bad;
      return;
    }
    // As the vehicle flies them: a plan that starts later waits for its start.
    if (incoming.start_utime > now_) {
      pending_ = incoming;
      has_pending_ = true;
    } else {
      start(incoming, now_);
    }
    if (last_plan_logged_ != 0 && event.timestamp - last_plan_logged_ > gap_to - gap_from) {
      gap_from = last_plan_logged_;
      gap_to = event.timestamp;
    }
    last_plan_logged_ = event.timestamp;
    if (goal_plan_id_ == 0) plans_by_order_.push_back(incoming);
    ++plans;
    if (incoming.status != plan_t::STATUS_OK) ++fallbacks;
  }

  void on_status(const lcm::LogEvent& event) {
    planner_status_t status;
    if (status.decode(event.data, 0, event.datalen) < 0) {
      ++bad;
      return;
    }
    if (statuses_csv_) {
      std::fprintf(statuses_csv_, "%lld,%lld,%lld,%d,%.3f,%.3f,%lld,%d,%s\n",
                   static_cast<long long>(status.utime), static_cast<long long>(status.plan_id),
                   static_cast<long long>(status.goal_id), status.iterations,
                   1e-3 * static_cast<double>(status.solve_us),
                   1e-3 * static_cast<double>(status.check_us),
                   static_cast<long long>(status.allocations), status.status,
                   csv_quoted(reinterpret_cast<const char*>(status.text)).c_str());
    }
    if (status.plan_id <= 0) return;
    const double ms = 1e-3 * static_cast<double>(status.solve_us);
    check_ms.push_back(1e-3 * static_cast<double>(status.check_us));
    if (status.kind == planner_status_t::KIND_WINDOW) {
      // A real-time replan's work is its feedback plus the preparation made after the
      // previous cycle.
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
    if (status.goal_id != 0 && status.goal_id != last_goal_id_) {
      last_goal_id_ = status.goal_id;
      last_goal_utime = status.utime;
    }
    if (status.goal_id != 0 && goal_plan_id_ == 0 && status.kind == planner_status_t::KIND_FULL) {
      goal_utime = status.utime;
      goal_plan_id_ = status.plan_id;
      for (const plan_t& p : plans_by_order_)
        if (p.plan_id == goal_plan_id_) goal_plan = p;
      plans_by_order_.clear();
    }
  }

  process::Channels channels_;
  std::FILE* statuses_csv_;
  std::vector<plan_t> plans_by_order_;  // kept only until the goal's first plan is known
  std::int64_t goal_plan_id_ = 0, last_goal_id_ = 0, last_plan_logged_ = 0;
  plan_t plan_{}, pending_{};  // the plan flown, and one that starts later
  bool has_plan_ = false, has_pending_ = false;
  std::int64_t now_ = 0;  // the latest state's time
};

// Arrival (as dmoc-mission): within 0.5 m of the goal and slower than 0.3 m/s, timed from
// the (last) goal's first plan; -1 if never.
double arrival_time(const FlightLog& flight, const Vector3& goal) {
  const std::int64_t t0 =
      flight.last_goal_utime != 0 ? flight.last_goal_utime : flight.states.front().utime;
  for (const vehicle_state_t& s : flight.states) {
    if (s.utime < t0) continue;
    const Vector3 p(s.p[0], s.p[1], s.p[2]);
    const Vector3 v(s.velocity[0], s.velocity[1], s.velocity[2]);
    if ((p - goal).norm() < 0.5 && v.norm() < 0.3) return 1e-6 * static_cast<double>(s.utime - t0);
  }
  return -1.0;
}

// Time the vehicle spent holding position for want of a fresh plan, after the first goal.
double holding_seconds(const FlightLog& flight) {
  const std::vector<vehicle_state_t>& states = flight.states;
  const std::int64_t first_goal = flight.goal_utime != 0 ? flight.goal_utime : states.front().utime;
  double holding = 0.0;
  for (std::size_t i = 0; i + 1 < states.size(); ++i) {
    if (states[i].utime >= first_goal && states[i].mode == vehicle_state_t::MODE_HOLDING)
      holding += 1e-6 * static_cast<double>(states[i + 1].utime - states[i].utime);
  }
  return holding;
}

// Exact clearance along the flown path (every 10th state: 10 Hz); -1 without a map.
double flown_clearance(const FlightLog& flight, const config::Scenario& scenario) {
  if (!scenario.map) return -1.0;
  planner::ExactCheckOptions check;
  double clearance = check.search_radius;
  for (std::size_t i = 0; i < flight.states.size(); i += 10) {
    const vehicle_state_t& s = flight.states[i];
    clearance =
        std::min(clearance, planner::hull_clearance(*scenario.map, scenario.problem.vehicle.body,
                                                    messages::rotation(s.q),
                                                    Vector3(s.p[0], s.p[1], s.p[2]), check));
  }
  return clearance;
}

// The first goal's end-game: the states from its full plan's start until the next goal (or
// the log's end) against that plan, the goal at the plan's end. Times from the plan's start.
flight::EndGame first_goal_end_game(const FlightLog& f) {
  const plan_t& plan = f.goal_plan;
  if (plan.n < 1) return {};
  const std::int64_t t0 = plan.start_utime;
  std::vector<flight::TimedPose> planned, flown;
  for (int k = 0; k < plan.n; ++k) {
    const plan_knot_t& knot = plan.knots[k];
    planned.push_back({knot.t, Vector3(knot.p[0], knot.p[1], knot.p[2]),
                       so3::heading(messages::rotation(knot.q))});
  }
  const bool later_goal = f.last_goal_utime > f.goal_utime;
  for (const vehicle_state_t& s : f.states) {
    if (s.utime < t0) continue;
    if (later_goal && s.utime >= f.last_goal_utime) break;
    flown.push_back({1e-6 * static_cast<double>(s.utime - t0), Vector3(s.p[0], s.p[1], s.p[2]),
                     so3::heading(messages::rotation(s.q))});
  }
  return flight::end_game(planned, flown, planned.back().p);
}

nlohmann::json end_game_json(const flight::EndGame& e) {
  return {{"arrived", e.arrived},
          {"settled", e.settled},
          {"planned_arrival_s", e.planned_arrival},
          {"arrival_delay_s", e.arrival_delay},
          {"settle_delay_s", e.settle_delay},
          {"max_distance_at_equal_times_m", e.max_distance_at_equal_times},
          {"max_distance_in_space_m", e.max_distance_in_space},
          {"max_sink_m", e.max_sink},
          {"max_heading_deviation_deg", e.max_heading_deviation * 180.0 / M_PI}};
}

nlohmann::json summary_json(const FlightLog& f, double arrival, double min_clearance,
                            double holding) {
  auto quantiles = [](const std::vector<double>& v) {
    return nlohmann::json{
        {"p50", percentile(v, 0.5)}, {"p99", percentile(v, 0.99)}, {"max", maximum(v)}};
  };
  nlohmann::json summary = {
      {"arrived", arrival >= 0.0},
      {"arrival_time_s", arrival},
      {"tracking_error_max_m", f.tracking_max},
      {"min_clearance", min_clearance},
      {"replan_ms", quantiles(f.replan_ms)},
      {"feedback_ms", quantiles(f.feedback_ms)},
      {"prepare_ms", quantiles(f.prepare_ms)},
      // The largest count per window replan (0: every replan was free; null when the daemon
      // was built without DMOC_COUNT_ALLOCATIONS).
      {"allocations_per_replan", nullptr},
      {"full_plan_ms", {{"p50", percentile(f.full_ms, 0.5)}, {"max", maximum(f.full_ms)}}},
      {"exact_check_ms",
       {{"p50", percentile(f.check_ms, 0.5)}, {"p99", percentile(f.check_ms, 0.99)}}},
      {"replans", f.replan_ms.size()},
      {"plans", f.plans},
      {"fallback_plans", f.fallbacks},
      {"reference_jump_m",
       {{"p50", percentile(f.jumps, 0.5)},
        {"p99", percentile(f.jumps, 0.99)},
        {"max", maximum(f.jumps)},
        {"over_0_5_m",
         std::count_if(f.jumps.begin(), f.jumps.end(), [](double d) { return d > 0.5; })}}},
      {"undecodable_messages", f.bad},
      {"states", f.states.size()},
      {"holding_s", holding},
      {"longest_plan_gap",
       {{"seconds", 1e-6 * static_cast<double>(f.gap_to - f.gap_from)},
        {"from_utime", f.gap_from},
        {"to_utime", f.gap_to}}}};
  summary["end_game"] = end_game_json(first_goal_end_game(f));
  if (!f.allocations.empty())
    summary["allocations_per_replan"] =
        *std::max_element(f.allocations.begin(), f.allocations.end());
  return summary;
}

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "dmoc-flight-report: %s\n", message.c_str());
  return code;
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
  process::Channels channels;  // the vehicle's (--vehicle) channels in the log
  command_line.channels(channels, process::uses_state | process::uses_plan | process::uses_status);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::vector<double> goal_values;
  if (!process::parse_numbers(goal_text, goal_values, 3, 3))
    return fail(2, "the goal is x,y,z, not '" + goal_text + "'");
  const Vector3 goal(goal_values[0], goal_values[1], goal_values[2]);
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(scenario_path, scenario);
  if (!loaded.ok) return fail(2, loaded.error);
  lcm::LogFile log(log_path, "r");
  if (!log.good()) return fail(1, "cannot read " + log_path);
  std::FILE* statuses_csv = nullptr;
  if (!statuses_path.empty()) {
    statuses_csv = std::fopen(statuses_path.c_str(), "w");
    if (!statuses_csv) return fail(1, "cannot write " + statuses_path);
    std::fprintf(statuses_csv,
                 "utime,plan_id,goal_id,iterations,solve_ms,check_ms,allocations,status,text\n");
  }
  FlightLog flight(channels, statuses_csv);
  flight.read(log);
  if (statuses_csv) std::fclose(statuses_csv);
  if (flight.states.empty()) return fail(1, "no states in " + log_path);
  const double arrival = arrival_time(flight, goal);
  const double holding = holding_seconds(flight);
  const double min_clearance = flown_clearance(flight, scenario);
  if (!flown_path.empty() &&
      !process::write_json_file(flown_path, flown_json(flight.states, flight.goal_plan, goal)))
    return fail(1, "cannot write " + flown_path);
  if (!process::write_json_file(output, summary_json(flight, arrival, min_clearance, holding)))
    return fail(1, "cannot write " + output);
  std::printf(
      "arrived %s (t = %.2f s), tracking error max %.2f m, min clearance %.2f m, replan ms p50 "
      "%.2f p99 %.2f, holding %.2f s, reference jump max %.2f m\n",
      arrival >= 0.0 ? "yes" : "no", arrival, flight.tracking_max, min_clearance,
      percentile(flight.replan_ms, 0.5), percentile(flight.replan_ms, 0.99), holding,
      maximum(flight.jumps));
  return 0;
}
