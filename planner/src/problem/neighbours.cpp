#include "dmoc/planner/problem/neighbours.hpp"

#include <algorithm>
#include <cmath>

#include "dmoc/core/so3.hpp"

namespace dmoc::planner {

namespace {

// Sample index and fraction of time t, clamped to the plan's span.
std::pair<int, double> locate(const NeighbourPlan& plan, double t) {
  if (plan.n < 2) return {0, 0.0};
  const double position =
      std::clamp((t - plan.start) / plan.dt, 0.0, static_cast<double>(plan.n - 1));
  const int k = std::min(static_cast<int>(std::floor(position)), plan.n - 2);
  return {k, position - k};
}

}  // namespace

const char* to_string(NeighbourState state) {
  switch (state) {
    case NeighbourState::flying:
      return "flying";
    case NeighbourState::holding:
      return "holding";
    case NeighbourState::lost:
      return "lost";
  }
  return "unknown";
}

Vector3 NeighbourPlan::position(double t) const {
  if (n < 2) return n == 1 ? p[0] : Vector3::Zero();
  if (t < start) return p[0] + (t - start) * v[0];
  if (t > end()) return p[n - 1] + (t - end()) * v[n - 1];
  const auto [k, s] = locate(*this, t);
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p[k] + (s3 - 2 * s2 + s) * dt * v[k] +
         (-2 * s3 + 3 * s2) * p[k + 1] + (s3 - s2) * dt * v[k + 1];
}

Vector3 NeighbourPlan::velocity(double t) const {
  if (n < 2) return Vector3::Zero();
  if (t <= start) return v[0];
  if (t >= end()) return v[n - 1];
  const auto [k, s] = locate(*this, t);
  const double s2 = s * s;
  return ((6 * s2 - 6 * s) * p[k] + (6 * s - 6 * s2) * p[k + 1]) / dt +
         (3 * s2 - 4 * s + 1) * v[k] + (3 * s2 - 2 * s) * v[k + 1];
}

Vector3 NeighbourPlan::acceleration(double t) const {
  if (n < 2 || t <= start || t >= end()) return Vector3::Zero();
  const auto [k, s] = locate(*this, t);
  return ((12 * s - 6) * p[k] + (6 - 12 * s) * p[k + 1]) / (dt * dt) +
         ((6 * s - 4) * v[k] + (6 * s - 2) * v[k + 1]) / dt;
}

Vector3 NeighbourPlan::jerk(double t) const {
  if (n < 2 || t <= start || t >= end()) return Vector3::Zero();
  const auto [k, s] = locate(*this, t);
  return 12.0 * (p[k] - p[k + 1]) / (dt * dt * dt) + 6.0 * (v[k] + v[k + 1]) / (dt * dt);
}

double NeighbourPlan::allowance(double t, double now, const NeighbourAllowance& policy,
                                double* rate, double* curvature) const {
  const double past_end = std::max(t - end(), 0.0);
  // A vehicle that stays at its plan's end does so until it sends another plan.
  const double a = stays_at_end(policy) ? 0.0 : policy.end_acceleration;
  if (rate) *rate = a * past_end;
  if (curvature) *curvature = past_end > 0.0 ? a : 0.0;
  const double silent = std::clamp(now - sent - policy.stale_after, 0.0,
                                   std::max(policy.lost_after - policy.stale_after, 0.0));
  // What it may have changed since it sent this (not heard yet): 1/2 a age^2, to stale_after.
  const double age = std::clamp(now - sent, 0.0, policy.stale_after);
  return 0.5 * a * past_end * past_end + policy.stale_speed * silent +
         0.5 * policy.end_acceleration * age * age + policy.clock_skew * speed_bound;
}

bool NeighbourPlan::stays_at_end(const NeighbourAllowance& policy) const {
  return state == NeighbourState::holding || (n > 0 && v[n - 1].norm() <= policy.rest_speed);
}

Matrix3 NeighbourPlan::attitude(double t) const {
  if (n < 2) return n == 1 ? R[0] : Matrix3::Identity();
  const auto [k, s] = locate(*this, t);
  return so3::interpolate(R[k], R[k + 1], s);
}

double NeighbourPlan::radius() const {
  double r = 0.0;
  for (int i = 0; i < hull_count; ++i)
    r = std::max(r, hull[i].norm());
  return r;
}

bool Neighbours::update(const NeighbourPlan& plan) {
  int slot = 0;
  while (slot < count_ && plans_[slot].vehicle_id != plan.vehicle_id)
    ++slot;
  if (slot < count_) {
    const NeighbourPlan& held = plans_[slot];
    if (plan.sent < held.sent || (plan.sent == held.sent && plan.sequence <= held.sequence))
      return false;
  } else if (count_ == kMaxNeighbours) {
    return false;
  } else {
    ++count_;
  }
  NeighbourPlan& kept = plans_[slot];
  kept = plan;
  kept.speed_bound = 0.0;
  for (int k = 0; k < kept.n; ++k)
    kept.speed_bound = std::max(kept.speed_bound, kept.v[k].norm());
  return true;
}

bool Neighbours::forget(int vehicle_id) {
  for (int i = 0; i < count_; ++i) {
    if (plans_[i].vehicle_id != vehicle_id) continue;
    plans_[i] = plans_[--count_];
    return true;
  }
  return false;
}

const NeighbourPlan* Neighbours::find(int vehicle_id) const {
  for (int i = 0; i < count_; ++i)
    if (plans_[i].vehicle_id == vehicle_id) return &plans_[i];
  return nullptr;
}

}  // namespace dmoc::planner
