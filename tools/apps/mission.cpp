// dmoc-mission: flies goals against a running dmoc-planner and dmoc-sim. Waits for the
// planner to hold position, sends the goal, and watches the vehicle until it has arrived
// (within --tolerance of the goal, slower than 0.3 m/s) and settled for --settle s, or
// until --timeout passes without arrival; then the next goal (--then), if any, or, for a
// goal given --then-at T, T s after the first goal was sent, arrived or not. While it
// settles the vehicle must stay within --hold-tolerance of the goal. --duplicate-after s
// sends each goal a second time, s after the first (as a client resending until
// acknowledged does).
// With --lockstep it also drives the simulator's clock: it advances the sim in 10 ms
// steps and, at every planner cycle, waits for that cycle's plan, so that a run is
// reproducible. Exit status 0 arrived (and held), 3 timed out, 4 left the goal while
// settling, 1 transport error, 2 usage.
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dmoc/goal_t.hpp"
#include "dmoc/messages/messages.hpp"
#include "dmoc/messages/safe_bus.hpp"
#include "dmoc/process/process.hpp"
#include "dmoc/sim_step_t.hpp"

namespace {

using namespace dmoc;

struct Options {
  std::string url;
  process::Channels channels;
  bool lockstep = false;
  double timeout = 60.0, settle = 2.0, tolerance = 0.5, goal_after = 1.0, rate = 20.0;
  double hold_tolerance = std::numeric_limits<double>::infinity(), duplicate_after = -1.0;
  int step_ms = 10;
  long id = 1;
  std::vector<std::array<double, 4>> goals;  ///< x, y, z, yaw; flown in order
  std::vector<double> at;  ///< s after the first goal each is sent (< 0: on arrival)
};

class Mission {
 public:
  Mission(const Options& options, dmoc::messages::SafeBus& bus) : options_(options), bus_(bus) {
    bus.subscribe(options.channels.state, forward(&Mission::on_state));
    bus.subscribe(options.channels.plan, forward(&Mission::on_plan));
    bus.subscribe(options.channels.status, forward(&Mission::on_status));
  }

  int run() {
    // 1. The planner is up and planning (real time: it plans at its own rate).
    if (options_.lockstep) {
      if (!step()) return 1;
    } else if (!wait([&] { return last_status_plan_ > 0; }, 60.0)) {
      std::fprintf(stderr, "dmoc-mission: no planner status within 60 s\n");
      return 1;
    }
    const std::int64_t t0 = state_utime_;
    while (1e-6 * static_cast<double>(state_utime_ - t0) < options_.goal_after) {
      if (!advance()) return 1;
    }
    for (std::size_t i = 0; i < options_.goals.size(); ++i) {
      goal_ = options_.goals[i];
      goal_id_ = options_.id + static_cast<long>(i);
      next_at_ = i + 1 < options_.goals.size() ? options_.at[i + 1] : -1.0;
      if (const int status = fly(); status != 0) return status;
    }
    return 0;
  }

 private:
  bool advance() {
    if (options_.lockstep) return step();
    bus_.handle_timeout(20, 1);
    return true;
  }
  // One goal: send it, wait for arrival, then settle within the hold tolerance.
  int fly() {
    send_goal();
    const std::int64_t goal_sent = state_utime_;
    if (first_sent_ == 0) first_sent_ = goal_sent;
    std::int64_t arrived = 0;
    double last_send_wall = wall(), worst_hold = 0.0;
    bool duplicated = options_.duplicate_after < 0.0;
    while (true) {
      const double flying = 1e-6 * static_cast<double>(state_utime_ - goal_sent);
      if (!duplicated && flying >= options_.duplicate_after) {
        send_goal();
        duplicated = true;
      }
      if (status_goal_ != goal_id_ && !options_.lockstep && wall() - last_send_wall > 0.5) {
        send_goal();  // not acknowledged yet (real time only: lockstep has no losses)
        last_send_wall = wall();
      }
      if (next_at_ >= 0.0 && 1e-6 * static_cast<double>(state_utime_ - first_sent_) >= next_at_) {
        std::printf("goal %ld changed %.2f s after it was sent\n", goal_id_, flying);
        std::fflush(stdout);
        return 0;
      }
      const double distance = (p_ - goal()).norm();
      if (arrived == 0 && distance < options_.tolerance && v_.norm() < 0.3) {
        arrived = state_utime_;
        std::printf("arrived %.2f s after the goal\n", flying);
        std::fflush(stdout);
      }
      if (arrived != 0) {
        worst_hold = std::max(worst_hold, distance);
        if (worst_hold > options_.hold_tolerance) {
          std::printf("left the goal while settling: %.2f m from it %.1f s after arrival\n",
                      distance, 1e-6 * static_cast<double>(state_utime_ - arrived));
          return 4;
        }
        if (1e-6 * static_cast<double>(state_utime_ - arrived) >= options_.settle) {
          std::printf("held within %.3f m of the goal for %.1f s (%.3f m at the end)\n", worst_hold,
                      options_.settle, distance);
          std::fflush(stdout);
          return 0;
        }
      }
      if (arrived == 0 && flying > options_.timeout) {
        std::printf("not arrived after %.0f s: %.2f m from the goal\n", flying, distance);
        return 3;
      }
      if (!advance()) return 1;
    }
  }

  Vector3 goal() const { return Vector3(goal_[0], goal_[1], goal_[2]); }
  static double wall() { return process::monotonic_seconds(); }
  bool wait(const std::function<bool()>& done, double seconds) {
    const double until = wall() + seconds;
    while (!done()) {
      if (wall() > until) return false;
      bus_.handle_timeout(10, 1);
    }
    return true;
  }
  // Lockstep: advance the sim, take its state and, at a planner cycle, that cycle's plan.
  bool step() {
    const std::int64_t before = state_utime_;
    sim_step_t message{};
    message.utime = before;
    message.steps = options_.step_ms;
    bus_.publish(options_.channels.sim_step, &message);
    if (!wait([&] { return state_utime_ > before; }, 10.0)) {
      std::fprintf(stderr, "dmoc-mission: the simulator did not step\n");
      return false;
    }
    const auto period = static_cast<std::int64_t>(std::llround(1e6 / options_.rate));
    if (next_cycle_ == 0) {
      // The first state the planner saw started its schedule: learn it from its first plan.
      if (!wait([&] { return plan_utime_ > 0; }, 120.0)) {
        std::fprintf(stderr, "dmoc-mission: no plan from the planner\n");
        return false;
      }
      next_cycle_ = plan_utime_ + period;
    }
    if (state_utime_ < next_cycle_) return true;
    const std::int64_t cycle = next_cycle_;
    if (!wait([&] { return plan_utime_ >= cycle; }, 120.0)) {
      std::fprintf(stderr, "dmoc-mission: no plan for the cycle at %lld\n",
                   static_cast<long long>(cycle));
      return false;
    }
    next_cycle_ = plan_utime_ + period;
    return true;
  }
  void send_goal() {
    goal_t message{};
    message.utime = state_utime_;
    message.goal_id = goal_id_;
    for (int i = 0; i < 3; ++i)
      message.p[i] = goal_[i];
    message.yaw = goal_[3];
    bus_.publish(options_.channels.goal, &message);
    std::printf("sent goal %ld: (%g, %g, %g), yaw %g\n", goal_id_, goal_[0], goal_[1], goal_[2],
                goal_[3]);
    std::fflush(stdout);
  }
  void on_state(const lcm::ReceiveBuffer* b, const std::string&) {
    vehicle_state_t message;
    messages::Check reason;
    if (!messages::decode(b->data, static_cast<int>(b->data_size), message, reason)) return;
    if (message.utime <= state_utime_) return;
    state_utime_ = message.utime;
    p_ = Vector3(message.p[0], message.p[1], message.p[2]);
    v_ = Vector3(message.velocity[0], message.velocity[1], message.velocity[2]);
  }
  void on_plan(const lcm::ReceiveBuffer* b, const std::string&) {
    plan_t message;
    messages::Check reason;
    if (messages::decode(b->data, static_cast<int>(b->data_size), message, reason))
      plan_utime_ = message.utime;
  }
  void on_status(const lcm::ReceiveBuffer* b, const std::string&) {
    planner_status_t message;
    if (message.decode(b->data, 0, static_cast<int>(b->data_size)) < 0) return;
    last_status_plan_ = message.plan_id;
    status_goal_ = message.goal_id;
  }

  const Options& options_;
  dmoc::messages::SafeBus& bus_;
  // The handlers below take liblcm's receive buffer; the safe bus gives bytes.
  dmoc::messages::SafeBus::Handler forward(void (Mission::*handler)(const lcm::ReceiveBuffer*,
                                                                    const std::string&)) {
    return [this, handler](const std::uint8_t* data, int size) {
      lcm::ReceiveBuffer buffer{const_cast<std::uint8_t*>(data), static_cast<std::uint32_t>(size),
                                0};
      (this->*handler)(&buffer, std::string());
    };
  }
  std::int64_t state_utime_ = 0, plan_utime_ = 0, next_cycle_ = 0, last_status_plan_ = 0,
               status_goal_ = 0, first_sent_ = 0;
  double next_at_ = -1.0;
  Vector3 p_ = Vector3::Zero(), v_ = Vector3::Zero();
  std::array<double, 4> goal_{};
  long goal_id_ = 0;
};

// "x y z [yaw]" (spaces or commas) into a goal; with `at`, "T x y z [yaw]".
bool parse_goal(const std::string& text, std::array<double, 4>& goal, double* at = nullptr) {
  std::vector<double> values;
  const int first = at ? 1 : 0;
  if (!process::parse_numbers(text, values, 3 + first, 4 + first)) return false;
  if (at) *at = values[0];
  goal = {0, 0, 0, 0};
  std::copy(values.begin() + first, values.end(), goal.begin());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  std::vector<double> first;
  std::vector<std::string> then;
  process::CommandLine command_line(
      "dmoc-mission",
      "Flies goals against a running dmoc-planner and dmoc-sim, and watches the vehicle arrive "
      "and hold. Exit 0 arrived (and held), 3 timed out, 4 left the goal while settling, 1 "
      "transport error, 2 usage.");
  command_line.bus(options.url);
  command_line.flag("--lockstep", options.lockstep, "drive the simulator's clock in 10 ms steps");
  command_line.option("--timeout", options.timeout, "s per goal without arrival", 1e-3);
  command_line.option("--settle", options.settle, "s to hold at the goal", 0.0);
  command_line.option("--tolerance", options.tolerance, "arrival radius (m)", 0.0);
  command_line.option("--hold-tolerance", options.hold_tolerance, "radius kept while settling (m)",
                      0.0);
  command_line.option("--duplicate-after", options.duplicate_after,
                      "send each goal again this many s later (< 0: never)");
  command_line.option("--goal-after", options.goal_after, "s of hold before the first goal", 0.0);
  command_line.option("--rate", options.rate, "the planner's rate (Hz, lockstep)", 1e-3);
  command_line.option("--id", options.id, "the first goal's id");
  command_line.positionals("goal", first, "x y z [yaw]", 3, 4);
  command_line.repeated("--then", then, "a further goal, \"x y z [yaw]\" (repeatable)");
  std::vector<std::string> then_at;
  command_line.repeated("--then-at", then_at,
                        "a further goal sent T s after the first, arrived or not: \"T x y z "
                        "[yaw]\" (repeatable; after every --then)");
  command_line.channels(options.channels, process::uses_state | process::uses_goal |
                                              process::uses_plan | process::uses_status |
                                              process::uses_sim_step);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  std::array<double, 4> goal = {first[0], first[1], first[2], first.size() > 3 ? first[3] : 0.0};
  bool ok = std::isfinite(goal[0] + goal[1] + goal[2] + goal[3]);
  options.goals.push_back(goal);
  options.at.push_back(-1.0);
  for (const std::string& text : then) {
    ok = ok && parse_goal(text, goal);
    options.goals.push_back(goal);
    options.at.push_back(-1.0);
  }
  double last_at = 0.0;
  for (const std::string& text : then_at) {
    double at = 0.0;
    ok = ok && parse_goal(text, goal, &at) && at > last_at;
    last_at = at;
    options.goals.push_back(goal);
    options.at.push_back(at);
  }
  if (!ok) {
    std::fprintf(stderr,
                 "dmoc-mission: a goal is x y z [yaw], each a finite number; --then-at's T "
                 "comes first and grows from goal to goal\n");
    return 2;
  }
  dmoc::messages::SafeBus bus(options.url);  // dmoc's checked receive path for udpm
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-mission: cannot open LCM at '%s'\n", options.url.c_str());
    return 1;
  }
  Mission mission(options, bus);
  return mission.run();
}
