// The global guide: RRT-Connect (OMPL) in the problem's clearance, shortened, corners cut,
// timed rest to rest (global_guide.hpp).
#include "dmoc/planner/guide/global_guide.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "dmoc/core/option_check.hpp"
#include "dmoc/planner/map/distance_field.hpp"

namespace dmoc::planner {

std::string GuideOptions::validate() const {
  return OptionCheck("GuideOptions")
      .range("margin", margin, 0.0, 1e3)
      .range("max_samples", max_samples, 1, 1e9)
      .above("time_limit", time_limit, 0.0, 3600.0)
      .range("range", range, 0.0)
      .range("cruise_speed", cruise_speed, 0.0)
      .range("acceleration", acceleration, 0.0)
      .range("lift_max", lift_max, 0.0)
      .range("box_margin", box_margin, 0.0)
      .message();
}
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

using Clock = std::chrono::steady_clock;

Vector3 position_of(const ob::State* state) {
  const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  return {values[0], values[1], values[2]};
}

// The body's bounding sphere about p (the terrain rows hold every body sphere off by d_s).
double body_radius(const BodyGeometry& body) {
  double radius = 0.0;
  for (int j = 0; j < body.sphere_count; ++j)
    radius = std::max(radius, body.spheres[j].center.norm() + body.spheres[j].radius);
  return radius;
}

// What the guide asks of a point, beyond the rows: distances, so that sphere tracing
// (steps of the clearance) cannot step over an obstacle.
struct Clearance {
  const ProblemDefinition& problem;
  double reach = 0.0;        // body radius + d_s
  double floor_slope = 1.0;  // Lipschitz bound of z - floor(x, y)
  explicit Clearance(const ProblemDefinition& P) : problem(P) {
    reach = body_radius(P.vehicle.body) + P.terrain.safety_distance;
    const AnalyticFloor& f = P.floor;
    if (f.enabled) {
      const double gx = f.amplitude * f.frequency_x, gy = f.amplitude * f.frequency_y;
      floor_slope = std::sqrt(1.0 + gx * gx + gy * gy);
    }
  }
  double operator()(const Vector3& p) const {
    const ProblemDefinition& P = problem;
    double c = std::numeric_limits<double>::infinity();
    if (P.terrain.enabled()) {
      c = P.terrain.field->distance(p) - reach;
      const GridGeometry& g = P.terrain.field->grid();
      if (g.yaw != 0.0) {  // a corridor's field: the route stays in it
        const Vector3 q = g.to_grid(p), low = g.first(), high = g.last();
        c = std::min({c, q.x() - low.x(), high.x() - q.x(), q.y() - low.y(), high.y() - q.y()});
      }
    }
    for (int j = 0; j < P.sphere_count; ++j)
      c = std::min(c, (p - P.spheres[j].center).norm() - P.spheres[j].radius);
    if (P.floor.enabled) c = std::min(c, (p.z() - P.floor.height(p.x(), p.y())) / floor_slope);
    if (std::isfinite(P.ceiling)) c = std::min(c, P.ceiling - p.z());
    if (P.corridor.enabled) {
      const auto& k = P.corridor;
      c = std::min({c, p.x() - k.x_min, k.x_max - p.x(), p.y() - k.y_min, k.y_max - p.y()});
    }
    return c;
  }
};

// Sphere tracing from a to b: clear when every point keeps `needed`; the least clearance.
// Bounded work: a segment that takes more than kMaxTraceSteps steps (absurdly long for the
// map: 12.5 km grazing obstacles at a 0.5 m field) counts as not clear.
constexpr int kMaxTraceSteps = 100000;
bool segment_clear(const Clearance& clearance, const Vector3& a, const Vector3& b, double needed,
                   double min_step, double* least = nullptr) {
  const double length = (b - a).norm();
  double t = 0.0;
  for (int step = 0; step < kMaxTraceSteps; ++step) {
    const Vector3 p = length > 0.0 ? Vector3(a + (t / length) * (b - a)) : a;
    const double c = clearance(p);
    const double slack = c - needed;
    if (!(slack >= 0.0)) return false;
    if (least) *least = std::min(*least, c);
    if (t >= length) return true;
    t = std::min(length, t + std::max(min_step, 0.9 * slack));
  }
  return false;
}

// Uniform samples of the clear space (rejection, at most 64 draws a sample) from the
// guide's own generator (OMPL's are seeded process-wide). Clear samples only: the free
// space over terrain under a ceiling is a thin slab that uniform samples seldom hit. Drawn
// in a box of the sampling frame: the world's, or a corridor field's turned grid.
struct SamplingBox {
  Vector3 low, high;             // in the frame
  const GridGeometry* turned{};  // the frame's grid, or null: the world
  Vector3 to_world(const Vector3& q) const { return turned ? turned->to_world(q) : q; }
};

class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed, const Clearance& clearance,
                double needed, const SamplingBox& box, int& count)
      : ob::StateSampler(space),
        generator_(seed),
        clearance_(clearance),
        needed_(needed),
        box_(box),
        count_(count) {}
  void sampleUniform(ob::State* state) override {
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (int draw = 0; draw < 64; ++draw) {
      ++count_;
      Vector3 q;
      for (int i = 0; i < 3; ++i)
        q[i] = std::uniform_real_distribution<double>(box_.low[i], box_.high[i])(generator_);
      const Vector3 p = box_.to_world(q);
      for (int i = 0; i < 3; ++i)
        values[i] = p[i];
      if (clearance_(p) >= needed_) return;
    }
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto* centre = near->as<ob::RealVectorStateSpace::StateType>()->values;
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (int i = 0; i < 3; ++i)
      values[i] = std::uniform_real_distribution<double>(centre[i] - distance,
                                                         centre[i] + distance)(generator_);
    space_->enforceBounds(state);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double deviation) override {
    const auto* centre = mean->as<ob::RealVectorStateSpace::StateType>()->values;
    auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (int i = 0; i < 3; ++i)
      values[i] = std::normal_distribution<double>(centre[i], deviation)(generator_);
    space_->enforceBounds(state);
  }

 private:
  std::mt19937 generator_;
  const Clearance& clearance_;
  double needed_;
  SamplingBox box_;
  int& count_;
};

class TracingMotionValidator : public ob::MotionValidator {
 public:
  TracingMotionValidator(const ob::SpaceInformationPtr& si, const Clearance& clearance,
                         double needed, double min_step)
      : ob::MotionValidator(si), clearance_(clearance), needed_(needed), min_step_(min_step) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool clear =
        segment_clear(clearance_, position_of(s1), position_of(s2), needed_, min_step_);
    clear ? ++valid_ : ++invalid_;
    return clear;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    // Bisection for the last clear fraction (OMPL's contract; RRT-Connect does not ask).
    if (checkMotion(s1, s2)) return true;
    const Vector3 a = position_of(s1), b = position_of(s2);
    double low = 0.0, high = 1.0;
    for (int i = 0; i < 20; ++i) {
      const double mid = 0.5 * (low + high);
      (segment_clear(clearance_, a, a + mid * (b - a), needed_, min_step_) ? low : high) = mid;
    }
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, low, last_valid.first);
    last_valid.second = low;
    return false;
  }

 private:
  const Clearance& clearance_;
  double needed_, min_step_;
};

// OMPL logs on stderr by default; a library prints nothing, so its handler is swapped out
// while the guide runs.
class SilentOutput : public ompl::msg::OutputHandler {
 public:
  void log(const std::string&, ompl::msg::LogLevel, const char*, int) override {}
};
class SilenceOmpl {
 public:
  SilenceOmpl() : previous_(ompl::msg::getOutputHandler()) {
    ompl::msg::useOutputHandler(&silent_);
  }
  ~SilenceOmpl() { ompl::msg::useOutputHandler(previous_); }
  SilenceOmpl(const SilenceOmpl&) = delete;
  SilenceOmpl& operator=(const SilenceOmpl&) = delete;

 private:
  SilentOutput silent_;
  ompl::msg::OutputHandler* previous_;
};

// The first point within lift_max of p, straight above it or along the field's gradient,
// that keeps `needed`.
bool lift_clear(const Clearance& clearance, const Vector3& p, double needed, double step,
                double lift_max, Vector3& lifted) {
  if (clearance(p) >= needed) {
    lifted = p;
    return true;
  }
  Vector3 away = Vector3::UnitZ();
  Vector3 gradient = Vector3::Zero();
  if (clearance.problem.terrain.enabled()) clearance.problem.terrain.field->distance(p, &gradient);
  const Vector3 directions[2] = {Vector3::UnitZ(),
                                 gradient.norm() > 1e-9 ? Vector3(gradient.normalized()) : away};
  for (double d = step; d <= lift_max + 1e-12; d += step) {
    for (const Vector3& direction : directions) {
      const Vector3 q = p + d * direction;
      if (clearance(q) >= needed) {
        lifted = q;
        return true;
      }
    }
  }
  return false;
}

// From each vertex to the farthest one it sees (deterministic shortcutting).
std::vector<Vector3> shortcut(const Clearance& clearance, const std::vector<Vector3>& path,
                              double needed, double min_step) {
  std::vector<Vector3> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !segment_clear(clearance, path[i], path[j], needed, min_step))
      --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

// Each corner replaced by two points a quarter of the way along its edges, where the cut
// stays clear; rounds while the route keeps within the waypoint budget.
std::vector<Vector3> cut_corners(const Clearance& clearance, std::vector<Vector3> path,
                                 double needed, double min_step, std::size_t max_points) {
  for (int round = 0; round < 3; ++round) {
    if (path.size() < 3 || 2 * path.size() - 2 > max_points) break;
    std::vector<Vector3> out{path.front()};
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      const Vector3 q1 = path[i] + 0.25 * (path[i - 1] - path[i]);
      const Vector3 q2 = path[i] + 0.25 * (path[i + 1] - path[i]);
      if (segment_clear(clearance, q1, q2, needed, min_step)) {
        out.push_back(q1);
        out.push_back(q2);
      } else {
        out.push_back(path[i]);
      }
    }
    out.push_back(path.back());
    path = std::move(out);
  }
  return path;
}

double polyline_length(const std::vector<Vector3>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace

const char* to_string(GuideStatus status) {
  switch (status) {
    case GuideStatus::direct:
      return "direct";
    case GuideStatus::routed:
      return "routed";
    case GuideStatus::start_blocked:
      return "start_blocked";
    case GuideStatus::goal_blocked:
      return "goal_blocked";
    case GuideStatus::no_route:
      return "no_route";
    case GuideStatus::invalid_input:
      return "invalid_input";
    case GuideStatus::not_run:
      return "not_run";
  }
  return "unknown";
}

double guide_clearance(const ProblemDefinition& problem, const Vector3& p) {
  return Clearance(problem)(p);
}

namespace {

// The sampling box: the field's (in its grid's frame when turned), else around start and
// goal; within corridor and ceiling. world_low/high: OMPL's bounds, its world box holding
// the route's ends.
SamplingBox sampling_box(const ProblemDefinition& problem, const GuideOptions& options,
                         const Vector3& route_start, const Vector3& route_goal, Vector3& world_low,
                         Vector3& world_high) {
  const Vector3 start = problem.boundary.p_initial, goal = problem.boundary.p_final;
  SamplingBox box;
  Vector3& low = box.low;
  Vector3& high = box.high;
  if (problem.terrain.enabled()) {
    const GridGeometry& g = problem.terrain.field->grid();
    low = g.first();
    high = g.last();
    if (g.yaw != 0.0) box.turned = &g;
  } else {
    const double grow = std::max(options.box_margin, 0.5 * (goal - start).norm());
    low = start.cwiseMin(goal) - Vector3::Constant(grow);
    high = start.cwiseMax(goal) + Vector3::Constant(grow);
  }
  if (problem.corridor.enabled && !box.turned) {
    low.x() = std::max(low.x(), problem.corridor.x_min);
    high.x() = std::min(high.x(), problem.corridor.x_max);
    low.y() = std::max(low.y(), problem.corridor.y_min);
    high.y() = std::min(high.y(), problem.corridor.y_max);
  }
  if (std::isfinite(problem.ceiling)) high.z() = std::min(high.z(), problem.ceiling);
  if (box.turned) {
    box.turned->world_box(low, high, world_low, world_high);
  } else {
    low = low.cwiseMin(route_start).cwiseMin(route_goal);
    high = high.cwiseMax(route_start).cwiseMax(route_goal);
    world_low = low;
    world_high = high;
  }
  world_low = world_low.cwiseMin(route_start).cwiseMin(route_goal);
  world_high = world_high.cwiseMax(route_start).cwiseMax(route_goal);
  world_high = world_high.cwiseMax(world_low + Vector3::Constant(1e-3));
  high = high.cwiseMax(low + Vector3::Constant(1e-3));
  return box;
}

// RRT-Connect from route_start to route_goal in the clearance, then shortcut. False when
// the caps (samples, time since `started`) end the search first.
bool search_route(const Clearance& clearance, const SamplingBox& box, const Vector3& world_low,
                  const Vector3& world_high, const Vector3& route_start, const Vector3& route_goal,
                  const GuideOptions& options, double needed, double min_step,
                  Clock::time_point started, std::vector<Vector3>& route, int& samples) {
  const SilenceOmpl silence;
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(i, world_low[i]);
    bounds.setHigh(i, world_high[i]);
  }
  space->setBounds(bounds);
  space->setStateSamplerAllocator([&](const ob::StateSpace* s) {
    return std::make_shared<SeededSampler>(s, options.seed, clearance, needed, box, samples);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&](const ob::State* state) { return clearance(position_of(state)) >= needed; });
  si->setMotionValidator(std::make_shared<TracingMotionValidator>(si, clearance, needed, min_step));
  si->setup();
  ob::ScopedState<> from(space), to(space);
  for (int i = 0; i < 3; ++i) {
    from[i] = route_start[i];
    to[i] = route_goal[i];
  }
  auto definition = std::make_shared<ob::ProblemDefinition>(si);
  definition->setStartAndGoalStates(from, to);
  og::RRTConnect planner(si);
  planner.setProblemDefinition(definition);
  if (options.range > 0.0) planner.setRange(options.range);
  const ob::PlannerTerminationCondition stop([&] {
    return samples >= options.max_samples ||
           std::chrono::duration<double>(Clock::now() - started).count() > options.time_limit;
  });
  if (planner.solve(stop) != ob::PlannerStatus::EXACT_SOLUTION) return false;
  const auto& states = definition->getSolutionPath()->as<og::PathGeometric>()->getStates();
  for (const ob::State* state : states)
    route.push_back(position_of(state));
  route = shortcut(clearance, route, needed, min_step);
  return true;
}

// Rest to rest along `length` (InitialGuess::acceleration): accelerate, cruise, decelerate,
// within [N h_min, N h_max], or the problem's duration when it fixes one.
double route_duration(const ProblemDefinition& problem, const GuideOptions& options, double length,
                      double& acceleration) {
  const double speed = options.cruise_speed > 0.0 ? options.cruise_speed
                       : problem.speed_max > 0.0  ? 0.7 * problem.speed_max
                                                  : 5.0;
  acceleration = options.acceleration > 0.0
                     ? options.acceleration
                     : (problem.tilt_max > 0.0 && problem.tilt_max < 1.5
                            ? 0.25 * problem.vehicle.g * std::tan(problem.tilt_max)
                            : 2.0);
  const double L = length;
  double T = L >= speed * speed / acceleration ? L / speed + speed / acceleration
                                               : 2.0 * std::sqrt(L / acceleration);
  T = std::clamp(T, problem.N * problem.h_min, problem.N * problem.h_max);
  if (problem.duration > 0.0) T = problem.duration;
  return T;
}

}  // namespace

GuideResult plan_guide(ProblemDefinition& problem, const GuideOptions& options) {
  const auto started = Clock::now();
  GuideResult result;
  auto finish = [&](GuideStatus status) {
    result.status = status;
    result.milliseconds = std::chrono::duration<double, std::milli>(Clock::now() - started).count();
    return result;
  };
  const Vector3 start = problem.boundary.p_initial, goal = problem.boundary.p_final;
  if (!start.allFinite() || !goal.allFinite() || !options.validate().empty() || problem.N < 2 ||
      !(problem.h_min > 0.0 && problem.h_min <= problem.h_max))
    return finish(GuideStatus::invalid_input);

  const Clearance clearance(problem);
  const double needed = options.margin;
  const double resolution =
      problem.terrain.enabled() ? problem.terrain.field->grid().resolution : 0.2;
  const double min_step = 0.25 * resolution;

  // Start and goal, lifted clear when they sit within the margin (a take-off, a landing);
  // a goal within a metre of the start (a hold) is its own route.
  Vector3 route_start = start, route_goal = goal;
  const bool hold = (goal - start).norm() < 1.0;
  if (!hold &&
      !lift_clear(clearance, start, needed, 0.5 * resolution, options.lift_max, route_start))
    return finish(GuideStatus::start_blocked);
  if (!hold && !lift_clear(clearance, goal, needed, 0.5 * resolution, options.lift_max, route_goal))
    return finish(GuideStatus::goal_blocked);
  result.lift = (route_start - start).norm() + (route_goal - goal).norm();

  std::vector<Vector3> route;
  if (hold || segment_clear(clearance, route_start, route_goal, needed, min_step)) {
    route = {route_start, route_goal};
    result.status = GuideStatus::direct;
  } else {
    Vector3 world_low, world_high;
    const SamplingBox box =
        sampling_box(problem, options, route_start, route_goal, world_low, world_high);
    int samples = 0;
    const bool found = search_route(clearance, box, world_low, world_high, route_start, route_goal,
                                    options, needed, min_step, started, route, samples);
    result.samples = samples;
    if (!found) return finish(GuideStatus::no_route);
    result.status = GuideStatus::routed;
  }
  // The guess's polyline: start -> [lifted start] -> route -> [lifted goal] -> goal.
  std::vector<Vector3> polyline{start};
  if (route_start != start) polyline.push_back(route_start);
  const std::size_t lifts = (route_start != start) + (route_goal != goal);
  const std::size_t budget = kMaxGuessWaypoints + 2 - lifts;
  route = cut_corners(clearance, route, needed, min_step, budget);
  if (route.size() > budget) return finish(GuideStatus::no_route);
  polyline.insert(polyline.end(), route.begin() + 1, route.end() - 1);
  if (route_goal != goal) polyline.push_back(route_goal);
  polyline.push_back(goal);

  result.clearance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < route.size(); ++i)
    segment_clear(clearance, route[i - 1], route[i], 0.0, min_step, &result.clearance);
  result.length = polyline_length(polyline);
  double acceleration = 0.0;
  result.duration = route_duration(problem, options, result.length, acceleration);

  InitialGuess& guess = problem.guess;
  guess.waypoint_count = static_cast<int>(polyline.size()) - 2;
  for (int i = 0; i < guess.waypoint_count; ++i)
    guess.waypoints[i] = polyline[i + 1];
  guess.duration = result.duration;
  guess.acceleration = acceleration;
  result.waypoints = guess.waypoint_count;
  return finish(result.status);
}

}  // namespace dmoc::planner
