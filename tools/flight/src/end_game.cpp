#include "dmoc/flight/end_game.hpp"

#include <algorithm>
#include <cmath>

namespace dmoc::flight {

namespace {

double wrapped(double angle) {
  return std::remainder(angle, 2.0 * M_PI);
}

// Distance from p to the segment a-b.
double segment_distance(const Vector3& p, const Vector3& a, const Vector3& b) {
  const Vector3 d = b - a;
  const double length2 = d.squaredNorm();
  const double s = length2 > 0.0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + s * d)).norm();
}

double path_distance(const std::vector<TimedPose>& plan, const Vector3& p) {
  double best = (p - plan.front().p).norm();
  for (std::size_t k = 0; k + 1 < plan.size(); ++k)
    best = std::min(best, segment_distance(p, plan[k].p, plan[k + 1].p));
  return best;
}

}  // namespace

TimedPose plan_pose(const std::vector<TimedPose>& plan, double t) {
  if (t <= plan.front().t) return plan.front();
  if (t >= plan.back().t) return plan.back();
  const auto next =
      std::upper_bound(plan.begin(), plan.end(), t,
                       [](double time, const TimedPose& pose) { return time < pose.t; });
  const TimedPose& a = *(next - 1);
  const TimedPose& b = *next;
  const double s = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  return {t, (1.0 - s) * a.p + s * b.p, wrapped(a.yaw + s * wrapped(b.yaw - a.yaw))};
}

EndGame end_game(const std::vector<TimedPose>& plan, const std::vector<TimedPose>& flown,
                 const Vector3& goal, const EndGameOptions& options) {
  EndGame e;
  if (plan.empty() || flown.empty()) return e;
  e.planned_arrival = plan.back().t;
  double first_inside = 0.0, stays_from = 0.0;
  bool inside_to_end = false;
  for (const TimedPose& pose : flown) {
    const TimedPose planned = plan_pose(plan, pose.t);
    e.max_distance_at_equal_times =
        std::max(e.max_distance_at_equal_times, (pose.p - planned.p).norm());
    e.max_distance_in_space = std::max(e.max_distance_in_space, path_distance(plan, pose.p));
    e.max_heading_deviation =
        std::max(e.max_heading_deviation, std::abs(wrapped(pose.yaw - planned.yaw)));
    const double to_goal = (pose.p - goal).norm();
    if (to_goal <= options.near_goal) e.max_sink = std::max(e.max_sink, goal.z() - pose.p.z());
    const bool inside = to_goal <= options.settle_radius;
    if (inside && !e.arrived) {
      e.arrived = true;
      first_inside = pose.t;
    }
    if (inside && !inside_to_end) stays_from = pose.t;
    inside_to_end = inside;
  }
  e.settled = inside_to_end;
  e.arrival_delay = e.arrived ? first_inside - e.planned_arrival : 0.0;
  e.settle_delay = e.settled ? stays_from - e.planned_arrival : 0.0;
  return e;
}

}  // namespace dmoc::flight
