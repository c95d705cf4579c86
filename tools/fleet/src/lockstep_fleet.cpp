#include "dmoc/fleet/lockstep_fleet.hpp"

#include <algorithm>
#include <cmath>

#include "dmoc/messages/messages.hpp"
#include "dmoc/planner/verify/separation_check.hpp"
#include "dmoc/sim/simulator.hpp"

namespace dmoc::fleet {

using messages::encode;

struct LockstepFleet::Vehicle {
  config::FleetVehicle plan_of_goals;
  std::unique_ptr<sim::Simulator> simulator;
  std::unique_ptr<daemon::PlannerService> planner;
  plan_t made{};
  planner::Trajectory decoded{plan_t::MAX_KNOTS};  // a plan's knots, for its residual
  VehicleRecord record;
  std::size_t next_goal = 0;
  Vector3 last_p = Vector3::Zero();
};

namespace {
constexpr int kLinkedIds = 64;  // vehicle ids the impaired network keeps links for (1..64)
}  // namespace

LockstepFleet::LockstepFleet(config::Scenario& scenario, const HelicopterParameters& sim_vehicle,
                             const sim::SimulatorOptions& sim_options,
                             const LockstepFleetOptions& options)
    : scenario_(scenario), sim_vehicle_(sim_vehicle), sim_options_(sim_options), options_(options) {
  sim_options_.dt = options.dt;
  if (options.network.any()) network_ = std::make_unique<Impairment>(options.network, kLinkedIds);
  delivery_ = [this](int from, const std::vector<std::uint8_t>& bytes) {
    for (int j = 0; j < size(); ++j) {
      if (j == from) continue;
      if (!network_) {
        deliver(j, bytes);
        continue;
      }
      double arrivals[2];
      const int n =
          network_->schedule(vehicles_[static_cast<std::size_t>(from)]->record.id,
                             vehicles_[static_cast<std::size_t>(j)]->record.id, time(), arrivals);
      for (int c = 0; c < n; ++c)
        on_the_way_.emplace(arrivals[c], std::make_pair(j, bytes));
    }
  };
}

void LockstepFleet::deliver_arrived() {
  // In arrival order (ties in the order sent): what the jitter reorders comes reordered.
  const double t = time() + 1e-9;
  while (!on_the_way_.empty() && on_the_way_.begin()->first <= t) {
    const auto& [index, bytes] = on_the_way_.begin()->second;
    deliver(index, bytes);
    on_the_way_.erase(on_the_way_.begin());
  }
}

ImpairmentReport LockstepFleet::network_report() const {
  return network_ ? network_->report() : ImpairmentReport{};
}

LockstepFleet::~LockstepFleet() = default;

void LockstepFleet::deliver(int index, const std::vector<std::uint8_t>& bytes) {
  vehicles_[static_cast<std::size_t>(index)]->planner->on_traffic(bytes.data(),
                                                                  static_cast<int>(bytes.size()));
}

void LockstepFleet::add(const config::FleetVehicle& vehicle) {
  const int index = size();
  auto v = std::make_unique<Vehicle>();
  v->plan_of_goals = vehicle;
  v->record.id = vehicle.id;
  ContinuousState initial;
  initial.p = vehicle.start;
  initial.R = Eigen::AngleAxisd(vehicle.yaw, Vector3::UnitZ()).toRotationMatrix();
  v->last_p = initial.p;
  v->simulator = std::make_unique<sim::Simulator>(sim_vehicle_, sim_options_, initial, 1000000);
  daemon::ServiceOptions service = options_.service;
  service.vehicle_id = vehicle.id;
  if (service.horizon.max_neighbours < 0) service.horizon.max_neighbours = 7;  // dmoc-planner's
  Vehicle* self = v.get();
  daemon::ServiceOutput output;
  output.plan = [self](const plan_t& plan) { self->made = plan; };
  output.status = [this, self](const planner_status_t& status) {
    if (options_.status) options_.status(self->record.id, status);
    VehicleRecord& r = self->record;
    if (status.kind == planner_status_t::KIND_WINDOW) {
      if (options_.keep_flown) r.replan_ms.push_back(1e-3 * static_cast<double>(status.solve_us));
      if (status.allocations >= 0) ++r.counted_replans;
      if (status.allocations > 0) ++r.allocating_replans;
    }
    if (status.goal_id == 0 && self->next_goal > 0 && r.arrived_time < 0.0) ++r.waiting_cycles;
    if (status.plan_id != self->made.plan_id || status.plan_id == 0) return;
    ++r.plans;
    if (self->made.status != plan_t::STATUS_OK) ++r.fallbacks;
    if (self->made.status == plan_t::STATUS_HOVER && status.goal_id != 0) ++r.stops;
    if (options_.check_plans) {
      const double residual = self->made.status == plan_t::STATUS_OK
                                  ? messages::plan_dynamics_residual(scenario_.problem.vehicle,
                                                                     self->made, self->decoded)
                                  : 0.0;
      if (!messages::check(self->made).empty() || !(residual <= 1e-6)) ++r.invalid_plans;
    }
    self->simulator->set_plan(self->made);
  };
  output.traffic = [this, index](const traffic_t& traffic) {
    std::vector<std::uint8_t> bytes = encode(traffic);
    ++traffic_.messages;
    traffic_.bytes += static_cast<long>(bytes.size());
    traffic_.largest = std::max(traffic_.largest, static_cast<int>(bytes.size()));
    if (options_.deliver_after_cycle)
      in_flight_.emplace_back(index, std::move(bytes));
    else
      delivery_(index, bytes);
  };
  output.log = [this, id = vehicle.id](int level, const char* text) {
    if (options_.log) options_.log(id, level, text);
  };
  v->planner = std::make_unique<daemon::PlannerService>(service, scenario_, output);
  vehicles_.push_back(std::move(v));
}

void LockstepFleet::send_goal(int index, const Vector3& p, double yaw) {
  Vehicle& v = *vehicles_[static_cast<std::size_t>(index)];
  goal_t goal{};
  goal.utime = v.simulator->utime();
  goal.goal_id = static_cast<std::int64_t>(v.next_goal) + 1;
  for (int j = 0; j < 3; ++j)
    goal.p[j] = p[j];
  goal.yaw = yaw;
  const auto bytes = encode(goal);
  v.planner->on_goal(bytes.data(), static_cast<int>(bytes.size()));
}

const VehicleRecord& LockstepFleet::record(int index) const {
  return vehicles_[static_cast<std::size_t>(index)]->record;
}

const ContinuousState& LockstepFleet::state(int index) const {
  return vehicles_[static_cast<std::size_t>(index)]->simulator->state();
}

double LockstepFleet::time() const {
  return static_cast<double>(steps_) * options_.dt;
}

bool LockstepFleet::all_arrived() const {
  return std::all_of(vehicles_.begin(), vehicles_.end(),
                     [](const auto& v) { return v->record.arrived_time >= 0.0; });
}

void LockstepFleet::step_all(bool& ok) {
  for (auto& v : vehicles_)
    ok = v->simulator->step() && ok;
  ++steps_;
  const double t = time();
  const Vector3 downwash(1.0, 1.0, 1.0 / options_.service.horizon.separation_vertical_scale);
  const double d_v = options_.service.horizon.separation_distance;
  const BodyGeometry& body = scenario_.problem.vehicle.body;
  double nearest = 1e9, nearest_hulls = 1e9;
  for (std::size_t a = 0; a < vehicles_.size(); ++a)
    for (std::size_t b = a + 1; b < vehicles_.size(); ++b) {
      const ContinuousState &x = vehicles_[a]->simulator->state(),
                            &y = vehicles_[b]->simulator->state();
      const double d = downwash.cwiseProduct(x.p - y.p).norm();
      nearest = std::min(nearest, d);
      if (d < closest_) {
        closest_ = d;
        closest_time_ = t;
      }
      // Hull to hull (libccd) only inside the sphere bound: outside it they keep d_v.
      if (d >= options_.centre_bound) continue;
      const double hulls = planner::hull_separation(
          body, x.R, x.p, body, y.R, y.p, options_.service.horizon.separation_vertical_scale);
      nearest_hulls = std::min(nearest_hulls, hulls);
      closest_hulls_ = std::min(closest_hulls_, hulls);
    }
  const bool below = nearest < options_.centre_bound;
  steps_below_ += below;
  episodes_below_ += below && !below_;
  below_ = below;
  const bool violating = nearest_hulls < d_v;
  steps_below_d_v_ += violating;
  episodes_below_d_v_ += violating && !violating_;
  violating_ = violating;
}

bool LockstepFleet::fly(double seconds) {
  const long steps = std::lround(seconds / options_.dt);
  vehicle_state_t message{};
  bool ok = true;
  for (long i = 0; i < steps && ok; ++i) {
    step_all(ok);
    deliver_arrived();
    if (steps_ % options_.state_every != 0) continue;
    const double t = time();
    for (int index = 0; index < size(); ++index) {
      Vehicle& v = *vehicles_[static_cast<std::size_t>(index)];
      const ContinuousState& s = v.simulator->state();
      const auto& goals = v.plan_of_goals.goals;
      const double since_goals = t - options_.settle_before;
      // The first goal and those with a time when it comes; the others on arrival at the
      // goal before.
      auto due = [&](const config::FleetGoal& goal) {
        if (v.next_goal == 0 || goal.at > 0.0) return since_goals >= goal.at;
        return (s.p - goals[v.next_goal - 1].p).norm() < tolerance_ && s.v.norm() < 0.3;
      };
      while (v.next_goal < goals.size() && due(goals[v.next_goal])) {
        send_goal(index, goals[v.next_goal].p, goals[v.next_goal].yaw);
        if (++v.next_goal == goals.size()) v.record.goal_time = t;
      }
      VehicleRecord& r = v.record;
      if (v.next_goal > 0) r.path_length += (s.p - v.last_p).norm();
      v.last_p = s.p;
      if (r.goal_time >= 0.0 && r.arrived_time < 0.0 &&
          (s.p - goals.back().p).norm() < tolerance_ && s.v.norm() < 0.3)
        r.arrived_time = t;
      v.simulator->state_message(message);
      if (options_.keep_flown)
        r.flown.push_back({t, s.R, s.p, s.v, Vector2(message.u_c, message.u_psi),
                           Vector2(message.alpha_p, message.alpha_r)});
      const auto bytes = encode(message);
      v.planner->on_state(bytes.data(), static_cast<int>(bytes.size()));
    }
    for (auto& v : vehicles_) {
      v->planner->cycle_on_state_time();
      v->record.yields = v->planner->yields();
      v->record.dropped_ahead = v->planner->dropped_ahead();
      v->record.dropped_windows = v->planner->dropped_windows();
    }
    for (const auto& [from, bytes] : in_flight_)
      delivery_(from, bytes);
    in_flight_.clear();
  }
  return ok;
}

bool LockstepFleet::run(const config::Fleet& fleet, double settle) {
  tolerance_ = fleet.tolerance;
  double last_goal = 0.0;
  for (const auto& v : vehicles_)
    last_goal = std::max(last_goal, v->plan_of_goals.goals.back().at);
  const double end = options_.settle_before + last_goal + fleet.timeout;
  while (time() < end) {
    if (!fly(0.1)) return false;
    if (!all_arrived()) continue;
    double latest = 0.0;
    for (const auto& v : vehicles_)
      latest = std::max(latest, v->record.arrived_time);
    if (time() >= latest + settle) break;
  }
  return true;
}

}  // namespace dmoc::fleet
