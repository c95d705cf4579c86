// dmoc-soak: the planner service and the simulated vehicle in lockstep, in process, for a
// long simulated flight: goals cycled through the canyon (to the far end and back), each
// sent once the vehicle has settled at the last one. Every message goes through the
// service's decoders as bytes, every plan published is checked (message checks, discrete
// dynamics to 1e-6). Reports replans, fallbacks, invalid plans, arrivals, and the
// process's resident memory at start, after warm-up, at its maximum and at the end.
//   dmoc-soak [SCENARIO.yaml] [--minutes m (simulated, default 60)] [--json FILE]
// Each goal's outcome is printed to stderr. Exit status 0 only with no invalid plan and
// every goal reached.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/sim/simulator.hpp"

namespace {

using namespace dmoc;
using messages::encode;

struct Report {
  long replans = 0, plans = 0, fallbacks = 0, invalid = 0;
  int goals = 0, arrived = 0;
  double worst_residual = 0.0;
  double rss_start = 0.0, rss_warm = 0.0, rss_max = 0.0, rss_end = 0.0;
  double wall_s = 0.0, simulated_s = 0.0;
};

struct Options {
  std::string path = "config/scenarios/canyon.yaml", json;
  double minutes = 60.0;
  daemon::ServiceOptions service;
};

// The option table; >= 0: exit with it.
int parse_options(int argc, char** argv, Options& o) {
  std::string window_solver = "real_time";
  process::CommandLine command_line(
      "dmoc-soak",
      "A lockstep soak: goals cycled through the canyon for an hour of simulated flight; RSS, "
      "replans, fallbacks, invalid plans, arrivals.");
  command_line.positional("scenario", o.path, "scenario YAML", false);
  command_line.option("--minutes", o.minutes, "simulated minutes", 1e-3);
  command_line.choice("--window-solver", window_solver, {"real_time", "converged"},
                      "window replans");
  command_line.option("--json", o.json, "write the report here");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  planner::parse_window_mode(window_solver.c_str(), o.service.horizon.window_mode);
  if (const std::string error = o.service.validate(); !error.empty()) {
    std::fprintf(stderr, "dmoc-soak: %s\n", error.c_str());
    return 2;
  }
  return -1;
}

// The service and the vehicle in lockstep, every plan checked as it is published.
class Soak {
 public:
  Soak(config::Scenario& scenario, const daemon::ServiceOptions& options)
      : vehicle_(scenario.problem.vehicle),
        wind_(sim::default_weather()),
        simulator_(vehicle_, wind_, start_of(scenario), kT0),
        decoded_(plan_t::MAX_KNOTS),
        ends_{scenario.problem.boundary.p_final, scenario.problem.boundary.p_initial} {
    messages::reserve(last_plan_);
    output_.plan = [this](const plan_t& plan) { on_plan(plan); };
    output_.status = [this](const planner_status_t& status) { on_status(status); };
    planner_ = std::make_unique<daemon::PlannerService>(daemon::lockstep_options(options), scenario,
                                                        output_);
  }

  void run(double minutes, Report& report) {
    report_ = &report;
    const auto wall_start = std::chrono::steady_clock::now();
    const long steps = static_cast<long>(minutes * 60.0 / wind_.dt);
    for (long i = 1; i <= steps; ++i) {
      if (!simulator_.step()) break;
      if (i % 10 != 0) continue;  // the state at 100 Hz
      simulator_.state_message(state_);
      const auto bytes = encode(state_);
      planner_->on_state(bytes.data(), static_cast<int>(bytes.size()));
      if (planner_->cycle_on_state_time()) ++report.replans;
      next_goal(i);
      if (i % 60000 == 0) {  // every simulated minute
        const double rss = process::resident_megabytes();
        report.rss_max = std::max(report.rss_max, rss);
        if (i == 5 * 60000) report.rss_warm = rss;
      }
    }
    report.simulated_s = 1e-6 * static_cast<double>(simulator_.utime() - kT0);
    report.wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  }

  const std::vector<std::pair<std::string, long>>& reasons() const { return reasons_; }

 private:
  static constexpr std::int64_t kT0 = 1000000;

  static ContinuousState start_of(const config::Scenario& scenario) {
    ContinuousState initial;
    initial.p = scenario.problem.boundary.p_initial;
    return initial;
  }

  void on_plan(const plan_t& plan) {
    ++report_->plans;
    if (plan.status != plan_t::STATUS_OK) ++report_->fallbacks;
    const double residual = plan.status == plan_t::STATUS_OK
                                ? messages::plan_dynamics_residual(vehicle_, plan, decoded_)
                                : 0.0;
    report_->worst_residual = std::max(report_->worst_residual, residual);
    if (!messages::check(plan).empty() || !(residual <= 1e-6)) ++report_->invalid;
    simulator_.set_plan(plan);
    last_plan_ = plan;
  }

  // Why plans fell back, counted; with DMOC_TRACE set, a line per cycle for diagnosis.
  void on_status(const planner_status_t& status) {
    if (trace_) print_trace(status);
    if (status.status == plan_t::STATUS_OK) return;
    const std::string text(reinterpret_cast<const char*>(status.text));
    auto found = std::find_if(reasons_.begin(), reasons_.end(),
                              [&](const auto& r) { return r.first == text; });
    if (found == reasons_.end())
      reasons_.emplace_back(text, 1);
    else
      ++found->second;
  }

  void print_trace(const planner_status_t& status) const {
    const ContinuousState& s = simulator_.state();
    const plan_knot_t& first = last_plan_.knots[0];
    const plan_knot_t& end = last_plan_.knots[last_plan_.n - 1];
    std::fprintf(
        stderr,
        "%9.2f goal %lld mode %d p (%6.2f %5.2f %5.2f) |v| %.2f it %3d %d plan "
        "(%6.2f %5.2f %5.2f) -> (%6.2f %5.2f %5.2f) in %.2f s, d (%.3f %.3f %.3f) "
        "tracking error %.3f m, %s\n",
        1e-6 * static_cast<double>(status.utime - kT0), static_cast<long long>(status.goal_id),
        simulator_.mode(), s.p.x(), s.p.y(), s.p.z(), s.v.norm(), status.iterations, status.status,
        first.p[0], first.p[1], first.p[2], end.p[0], end.p[1], end.p[2], end.t,
        last_plan_.external_force[0], last_plan_.external_force[1], last_plan_.external_force[2],
        (s.p - simulator_.reference().p).norm(), reinterpret_cast<const char*>(status.text));
  }

  // The next end of the canyon once the vehicle has held the last one for 2 s (or after
  // 90 s in flight, a time-out); the first after 10 s at rest.
  void next_goal(long i) {
    Report& report = *report_;
    const ContinuousState& s = simulator_.state();
    const bool at_rest =
        s.v.norm() < 0.3 && (!flying_ || (s.p - ends_[(report.goals + 1) % 2]).norm() < 0.5);
    settled_since_ = at_rest ? (settled_since_ == 0 ? state_.utime : settled_since_) : 0;
    const bool timed_out = flying_ && state_.utime - goal_sent_ > 90000000;
    if (!((settled_since_ != 0 && state_.utime - settled_since_ >= 2000000) || timed_out ||
          (!flying_ && i > 1000)))
      return;
    if (flying_ && !timed_out) ++report.arrived;
    if (flying_)
      std::fprintf(stderr, "goal %d %s after %.1f s at (%.1f, %.1f, %.1f), %ld replans\n",
                   report.goals, timed_out ? "timed out" : "reached",
                   1e-6 * static_cast<double>(state_.utime - goal_sent_), s.p.x(), s.p.y(), s.p.z(),
                   report.replans);
    goal_t goal{};
    goal.utime = state_.utime;
    goal.goal_id = ++report.goals;
    const Vector3 target = ends_[(report.goals - 1) % 2];
    for (int j = 0; j < 3; ++j)
      goal.p[j] = target[j];
    goal.yaw = report.goals % 2 == 1 ? 0.0 : 3.14159265358979;
    const auto goal_bytes = encode(goal);
    planner_->on_goal(goal_bytes.data(), static_cast<int>(goal_bytes.size()));
    goal_sent_ = state_.utime;
    settled_since_ = 0;
    flying_ = true;
  }

  const HelicopterParameters vehicle_;
  const sim::SimulatorOptions wind_;
  sim::Simulator simulator_;
  planner::Trajectory decoded_;
  const Vector3 ends_[2];
  plan_t last_plan_;
  daemon::ServiceOutput output_;
  std::unique_ptr<daemon::PlannerService> planner_;
  std::vector<std::pair<std::string, long>> reasons_;
  const bool trace_ = std::getenv("DMOC_TRACE") != nullptr;
  Report* report_ = nullptr;
  vehicle_state_t state_{};
  std::int64_t settled_since_ = 0, goal_sent_ = 0;
  bool flying_ = false;
};

void print_report(const Report& report, const std::vector<std::pair<std::string, long>>& reasons) {
  std::printf(
      "soak: %.0f s simulated in %.0f s, %ld replans, %ld plans, %ld fallbacks, %ld invalid "
      "(worst dynamics residual %.2g), goals %d, arrived %d\n"
      "resident memory (MB): start %.1f, after 5 min %.1f, max %.1f, end %.1f (growth after "
      "warm-up %.2f MB/h)\n",
      report.simulated_s, report.wall_s, report.replans, report.plans, report.fallbacks,
      report.invalid, report.worst_residual, report.goals, report.arrived, report.rss_start,
      report.rss_warm, report.rss_max, report.rss_end,
      (report.rss_end - report.rss_warm) / std::max(1e-9, (report.simulated_s - 300.0) / 3600.0));
  for (const auto& [text, count] : reasons)
    std::printf("  fallback: %ld x %s\n", count, text.c_str());
}

nlohmann::json summary_json(const Report& report) {
  return {{"simulated_s", report.simulated_s},
          {"wall_s", report.wall_s},
          {"replans", report.replans},
          {"plans", report.plans},
          {"fallbacks", report.fallbacks},
          {"invalid", report.invalid},
          {"worst_dynamics_residual", report.worst_residual},
          {"goals", report.goals},
          {"arrived", report.arrived},
          {"rss_mb",
           {{"start", report.rss_start},
            {"warm", report.rss_warm},
            {"max", report.rss_max},
            {"end", report.rss_end}}}};
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const int code = parse_options(argc, argv, options); code >= 0) return code;
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(options.path, scenario);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-soak: %s\n", loaded.error.c_str());
    return 2;
  }
  Report report;
  report.rss_start = process::resident_megabytes();
  Soak soak(scenario, options.service);
  soak.run(options.minutes, report);
  report.rss_end = process::resident_megabytes();
  report.rss_max = std::max(report.rss_max, report.rss_end);
  if (report.rss_warm == 0.0) report.rss_warm = report.rss_end;
  print_report(report, soak.reasons());
  if (!options.json.empty() && !process::write_json_file(options.json, summary_json(report))) {
    std::fprintf(stderr, "dmoc-soak: cannot write %s\n", options.json.c_str());
    return 1;
  }
  const int reached_needed = std::max(0, report.goals - 1);  // the last one may be in flight
  return report.invalid == 0 && report.arrived >= reached_needed ? 0 : 1;
}
