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

#include "dmoc/planner/exact_check.hpp"
#include "messages.hpp"
#include "scenario_config.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: dmoc-flight-report LOG SCENARIO.yaml GOAL_X,GOAL_Y,GOAL_Z SUMMARY.json\n");
    return 2;
  }
  const std::string log_path = argv[1], scenario_path = argv[2], output = argv[4];
  Vector3 goal;
  if (std::sscanf(argv[3], "%lf,%lf,%lf", &goal.x(), &goal.y(), &goal.z()) != 3) {
    std::fprintf(stderr, "dmoc-flight-report: goal must be x,y,z\n");
    return 2;
  }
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
  std::vector<double> replan_ms;
  plan_t plan{};
  bool has_plan = false;
  double tracking_max = 0.0;
  int plans = 0, fallbacks = 0, bad = 0;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    const std::string channel = event->channel;
    dmoc::messages::Check reason;
    if (channel == "DMOC_STATE") {
      vehicle_state_t state;
      if (!dmoc::messages::decode(event->data, event->datalen, state, reason)) {
        ++bad;
        continue;
      }
      if (has_plan) {
        const Vector3 p(state.p[0], state.p[1], state.p[2]);
        tracking_max = std::max(tracking_max, (p - plan_position(plan, state.utime)).norm());
      }
      states.push_back(state);
    } else if (channel == "DMOC_PLAN") {
      plan_t incoming;
      if (!dmoc::messages::decode(event->data, event->datalen, incoming, reason) ||
          !dmoc::messages::check(incoming).empty()) {
        ++bad;
        continue;
      }
      plan = incoming;
      has_plan = true;
      ++plans;
      if (plan.status != plan_t::STATUS_OK) ++fallbacks;
    } else if (channel == "DMOC_PLANNER_STATUS") {
      planner_status_t status;
      if (status.decode(event->data, 0, event->datalen) < 0) {
        ++bad;
        continue;
      }
      if (status.plan_id > 0) replan_ms.push_back(1e-3 * static_cast<double>(status.solve_us));
    }
  }
  if (states.empty()) {
    std::fprintf(stderr, "dmoc-flight-report: no states in %s\n", log_path.c_str());
    return 1;
  }
  // Arrival: within 1 m of the goal and slower than 0.5 m/s.
  double arrival = -1.0;
  const std::int64_t t0 = states.front().utime;
  for (const vehicle_state_t& s : states) {
    const Vector3 p(s.p[0], s.p[1], s.p[2]);
    const Vector3 v(s.velocity[0], s.velocity[1], s.velocity[2]);
    if ((p - goal).norm() < 1.0 && v.norm() < 0.5) {
      arrival = 1e-6 * static_cast<double>(s.utime - t0);
      break;
    }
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
  std::FILE* out = std::fopen(output.c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "dmoc-flight-report: cannot write %s\n", output.c_str());
    return 1;
  }
  std::fprintf(
      out,
      "{\n  \"arrived\": %s,\n  \"arrival_time_s\": %.3f,\n  \"tracking_error_max_m\": %.4f,\n"
      "  \"min_clearance\": %.4f,\n  \"replan_ms\": {\"p50\": %.3f, \"p99\": %.3f, \"max\": "
      "%.3f},\n"
      "  \"allocations_per_replan\": null,\n  \"plans\": %d,\n  \"fallback_plans\": %d,\n"
      "  \"undecodable_messages\": %d,\n  \"states\": %zu\n}\n",
      arrival >= 0.0 ? "true" : "false", arrival, tracking_max, min_clearance,
      percentile(replan_ms, 0.5), percentile(replan_ms, 0.99),
      replan_ms.empty() ? 0.0 : *std::max_element(replan_ms.begin(), replan_ms.end()), plans,
      fallbacks, bad, states.size());
  std::fclose(out);
  std::printf(
      "arrived %s (t = %.2f s), tracking error max %.2f m, min clearance %.2f m, replan ms p50 "
      "%.2f p99 %.2f\n",
      arrival >= 0.0 ? "yes" : "no", arrival, tracking_max, min_clearance,
      percentile(replan_ms, 0.5), percentile(replan_ms, 0.99));
  return 0;
}
