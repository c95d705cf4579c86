// dmoc-planner: the long-running planner daemon. Loads a scenario file (vehicle, weights,
// bounds, terrain), subscribes to vehicle state, goals and map updates, replans at a fixed
// rate warm-started from its last plan, publishes plans and a status every cycle, and
// survives bad messages.
#include <octomap/OcTree.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>

#include "dmoc/planner/exact_check.hpp"
#include "dmoc/planner/receding_horizon.hpp"
#include "messages.hpp"
#include "scenario_config.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;

volatile std::sig_atomic_t stop = 0;
void on_signal(int) {
  stop = 1;
}

int log_level = 2;  // 0 error, 1 warn, 2 info, 3 debug
void log(int level, const char* format, ...) {
  if (level > log_level) return;
  static const char* names[] = {"error", "warn", "info", "debug"};
  std::fprintf(stderr, "dmoc-planner [%s] ", names[level]);
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fputc('\n', stderr);
}

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct Options {
  std::string config = "config/scenarios/canyon.yaml";
  std::string url;
  std::string state_channel = "DMOC_STATE", goal_channel = "DMOC_GOAL", plan_channel = "DMOC_PLAN",
              status_channel = "DMOC_PLANNER_STATUS", map_channel = "DMOC_MAP";
  double rate = 20.0;
  bool lockstep = false;  // replan on state time, not wall time (deterministic runs)
  RecedingHorizonOptions horizon;
  double far_from_plan = 2.0;  // m: a state this far from the plan replans from scratch
};

void usage() {
  std::fprintf(stderr,
               "usage: dmoc-planner [--config SCENARIO.yaml] [--lcm-url URL] [--rate Hz]\n"
               "  [--lockstep] [--full-N n] [--horizon-N n] [--window s] [--latency s]\n"
               "  [--deadline s] [--log-level error|warn|info|debug]\n"
               "  [--state-channel C] [--goal-channel C] [--plan-channel C]\n"
               "  [--status-channel C] [--map-channel C]\n");
}

class Daemon {
 public:
  Daemon(const Options& options, config::Scenario& scenario, ::lcm::LCM& bus)
      : options_(options),
        scenario_(scenario),
        bus_(bus),
        planner_(std::make_unique<RecedingHorizonPlanner>(scenario.problem, options.horizon)) {}

  void on_state(const ::lcm::ReceiveBuffer* buffer, const std::string&) {
    vehicle_state_t message;
    messages::Check reason;
    if (!messages::decode(buffer->data, static_cast<int>(buffer->data_size), message, reason) ||
        !(reason = messages::check(message)).empty()) {
      log(1, "rejected state: %s", reason.c_str());
      return;
    }
    if (has_state_ && message.utime <= state_utime_) {
      log(1, "rejected state: stale or out of order (utime %lld <= %lld)",
          static_cast<long long>(message.utime), static_cast<long long>(state_utime_));
      return;
    }
    state_ = messages::to_state(message);
    state_utime_ = message.utime;
    has_state_ = true;
  }

  void on_goal(const ::lcm::ReceiveBuffer* buffer, const std::string&) {
    goal_t message;
    messages::Check reason;
    if (!messages::decode(buffer->data, static_cast<int>(buffer->data_size), message, reason) ||
        !(reason = messages::check(message)).empty()) {
      log(1, "rejected goal: %s", reason.c_str());
      return;
    }
    const Vector3 p(message.p[0], message.p[1], message.p[2]);
    if (const SignedDistanceField* field = scenario_.problem.terrain.field) {
      const GridGeometry& g = field->grid();
      const Vector3 high = g.origin + g.resolution * Vector3(g.nx - 1, g.ny - 1, g.nz - 1);
      if ((p.array() < g.origin.array()).any() || (p.array() > high.array()).any()) {
        log(1, "rejected goal %lld: outside the map", static_cast<long long>(message.goal_id));
        return;
      }
      if (field->distance(p) < scenario_.problem.terrain.safety_distance) {
        log(1, "rejected goal %lld: inside the terrain or closer than d_s",
            static_cast<long long>(message.goal_id));
        return;
      }
    }
    goal_ = p;
    goal_yaw_ = message.yaw;
    goal_pending_ = true;
    log(2, "goal %lld: (%.1f, %.1f, %.1f)", static_cast<long long>(message.goal_id), p.x(), p.y(),
        p.z());
  }

  void on_map(const ::lcm::ReceiveBuffer* buffer, const std::string&) {
    map_update_t message;
    messages::Check reason;
    if (!messages::decode(buffer->data, static_cast<int>(buffer->data_size), message, reason)) {
      log(1, "rejected map: %s", reason.c_str());
      return;
    }
    std::istringstream blob(std::string(message.data.begin(), message.data.end()));
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    if (!tree->readBinary(blob) || tree->size() == 0) {
      log(1, "rejected map %lld: not a binary OctoMap", static_cast<long long>(message.map_id));
      return;
    }
    const GridGeometry& g = scenario_.field->grid();
    const Vector3 low = g.origin - Vector3::Constant(0.5 * g.resolution);
    const Vector3 high = low + g.resolution * Vector3(g.nx, g.ny, g.nz);
    *scenario_.field = SignedDistanceField::from_octree(*tree, low, high, g.resolution);
    scenario_.map = tree;
    planner_ = std::make_unique<RecedingHorizonPlanner>(scenario_.problem, options_.horizon);
    goal_pending_ = has_goal_;  // the full plan is redone on the new map
    log(2, "map %lld loaded; replanning", static_cast<long long>(message.map_id));
  }

  // One planning cycle at time t_us.
  void cycle(std::int64_t t_us) {
    planner_status_t status{};
    status.utime = t_us;
    if (!has_state_) {
      publish_status(status, 0, "waiting for a vehicle state");
      return;
    }
    const double t = 1e-6 * static_cast<double>(t_us);
    const auto start = std::chrono::steady_clock::now();
    ReplanResult result;
    const bool far =
        has_goal_ && has_plan_ &&
        (state_.p - sample(planner_->plan(), t - plan_start_).p).norm() > options_.far_from_plan;
    if (goal_pending_ || far) {
      if (far) log(1, "state is far from the plan: replanning from scratch");
      result = planner_->set_goal(goal_, goal_yaw_, state_, t);
      goal_pending_ = false;
      has_goal_ = result.source == PlanSource::new_plan;
    } else {
      result = planner_->replan(state_, t);
    }
    const double solve_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    std::int32_t plan_status = plan_t::STATUS_OK;
    if (result.source == PlanSource::previous_shifted)
      plan_status = plan_t::STATUS_PREVIOUS_SHIFTED;
    if (result.source == PlanSource::hover) plan_status = plan_t::STATUS_HOVER;
    double min_clearance = -1.0;
    if (scenario_.map) {
      ExactCheckOptions check;
      check.substeps = 2;
      const ExactCheckResult exact =
          check_plan(planner_->plan(), scenario_.problem.vehicle.body, *scenario_.map,
                     scenario_.problem.terrain.safety_distance, check);
      min_clearance = exact.min_clearance;
      if (!exact.ok && result.source == PlanSource::new_plan) plan_status = plan_t::STATUS_FAILED;
    }
    plan_start_ = result.start_time;
    has_plan_ = true;
    ++plan_id_;
    messages::to_plan(planner_->plan(), t_us, plan_id_,
                      static_cast<std::int64_t>(std::llround(result.start_time * 1e6)), plan_status,
                      plan_);
    bus_.publish(options_.plan_channel, &plan_);
    status.plan_id = plan_id_;
    status.solve_us = static_cast<std::int64_t>(solve_us);
    status.iterations = result.summary.iterations;
    status.cost = result.summary.cost;
    status.max_violation = result.summary.max_violation;
    status.min_clearance = min_clearance;
    publish_status(status, plan_status,
                   result.source == PlanSource::new_plan ? "ok" : result.reason);
    log(3, "plan %lld: %s, %d iterations, %.0f us", static_cast<long long>(plan_id_),
        to_string(result.source), result.summary.iterations, solve_us);
  }

  bool has_state() const { return has_state_; }
  std::int64_t state_utime() const { return state_utime_; }

 private:
  void publish_status(planner_status_t& status, std::int32_t code, const char* text) {
    status.status = code;
    std::memset(status.text, 0, sizeof status.text);
    std::strncpy(reinterpret_cast<char*>(status.text), text, sizeof status.text - 1);
    bus_.publish(options_.status_channel, &status);
  }

  const Options& options_;
  config::Scenario& scenario_;
  ::lcm::LCM& bus_;
  std::unique_ptr<RecedingHorizonPlanner> planner_;
  ContinuousState state_;
  std::int64_t state_utime_ = 0, plan_id_ = 0;
  bool has_state_ = false, has_goal_ = false, goal_pending_ = false, has_plan_ = false;
  double plan_start_ = 0.0;
  Vector3 goal_ = Vector3::Zero();
  double goal_yaw_ = 0.0;
  plan_t plan_{};
};

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--config" && has_value)
      options.config = argv[++i];
    else if (arg == "--lcm-url" && has_value)
      options.url = argv[++i];
    else if (arg == "--rate" && has_value)
      options.rate = std::atof(argv[++i]);
    else if (arg == "--lockstep")
      options.lockstep = true;
    else if (arg == "--full-N" && has_value)
      options.horizon.full_N = std::atoi(argv[++i]);
    else if (arg == "--horizon-N" && has_value)
      options.horizon.horizon_N = std::atoi(argv[++i]);
    else if (arg == "--window" && has_value)
      options.horizon.window = std::atof(argv[++i]);
    else if (arg == "--latency" && has_value)
      options.horizon.latency = std::atof(argv[++i]);
    else if (arg == "--deadline" && has_value)
      options.horizon.replan_deadline = std::atof(argv[++i]);
    else if (arg == "--state-channel" && has_value)
      options.state_channel = argv[++i];
    else if (arg == "--goal-channel" && has_value)
      options.goal_channel = argv[++i];
    else if (arg == "--plan-channel" && has_value)
      options.plan_channel = argv[++i];
    else if (arg == "--status-channel" && has_value)
      options.status_channel = argv[++i];
    else if (arg == "--map-channel" && has_value)
      options.map_channel = argv[++i];
    else if (arg == "--log-level" && has_value) {
      const std::string level = argv[++i];
      log_level = level == "error" ? 0 : level == "warn" ? 1 : level == "debug" ? 3 : 2;
    } else {
      usage();
      return 2;
    }
  }
  if (!(options.rate > 0.0 && options.rate <= 1000.0) || options.horizon.full_N < 4 ||
      options.horizon.horizon_N < 4 || options.horizon.full_N > plan_t::MAX_KNOTS - 1 ||
      options.horizon.horizon_N > plan_t::MAX_KNOTS - 1 || !(options.horizon.window > 0.0)) {
    std::fprintf(stderr, "dmoc-planner: need 0 < rate <= 1000, 4 <= N < %d, window > 0\n",
                 plan_t::MAX_KNOTS);
    return 2;
  }
  config::Scenario scenario;
  const config::LoadResult loaded = config::load_scenario(options.config, scenario);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-planner: %s\n", loaded.error.c_str());
    return 2;
  }
  ::lcm::LCM bus(options.url);
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-planner: cannot open LCM at '%s'\n", options.url.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Daemon daemon(options, scenario, bus);
  bus.subscribe(options.state_channel, &Daemon::on_state, &daemon);
  bus.subscribe(options.goal_channel, &Daemon::on_goal, &daemon);
  bus.subscribe(options.map_channel, &Daemon::on_map, &daemon);
  log(2, "ready: %s, %.0f Hz, full N = %d, window N = %d over %.1f s", scenario.name.c_str(),
      options.rate, options.horizon.full_N, options.horizon.horizon_N, options.horizon.window);

  const std::int64_t period_us = static_cast<std::int64_t>(std::llround(1e6 / options.rate));
  std::int64_t next = 0;
  while (!stop) {
    if (options.lockstep) {
      // Replan when the vehicle's clock passes the next cycle time.
      bus.handleTimeout(100);
      if (!daemon.has_state()) continue;
      if (next == 0) next = daemon.state_utime();
      if (daemon.state_utime() >= next) {
        daemon.cycle(daemon.state_utime());
        next += period_us;
      }
      continue;
    }
    const std::int64_t now = now_us();
    if (next == 0) next = now;
    if (now >= next) {
      daemon.cycle(now);
      next += period_us;
      if (next < now) next = now + period_us;  // overran: skip, do not burst
      continue;
    }
    bus.handleTimeout(static_cast<int>(std::max<std::int64_t>(1, (next - now) / 1000)));
  }
  log(2, "stopped");
  return 0;
}
