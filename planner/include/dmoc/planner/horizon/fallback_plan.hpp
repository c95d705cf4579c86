// The plan flown before the current one, kept so that a new plan the caller refuses (the
// exact check) is replaced by it, shifted in time, while it lasts. Sized once; keeping and
// restoring allocate nothing.
#pragma once

#include "dmoc/planner/problem/problem.hpp"

namespace dmoc::planner {

/// Where a plan came from: a full plan to a goal, a window, or a hover.
enum class PlanOrigin { full, window, hover };

class FallbackPlan {
 public:
  explicit FallbackPlan(int capacity) : plan_(capacity) {}

  /// Keeps a copy of the plan flown until now (started at `start`, solved with `force`).
  void keep(const Trajectory& plan, const Vector3& force, double start, PlanOrigin origin) {
    plan_.assign(plan);
    force_ = force;
    start_ = start;
    origin_ = origin;
    kept_ = true;
  }
  void forget() { kept_ = false; }
  /// A plan is kept and still runs at time t.
  bool covers(double t) const { return kept_ && t - start_ < plan_.duration(); }

  const Trajectory& plan() const { return plan_; }
  const Vector3& force() const { return force_; }
  double start() const { return start_; }
  PlanOrigin origin() const { return origin_; }

 private:
  Trajectory plan_;
  Vector3 force_ = Vector3::Zero();
  double start_ = 0.0;
  PlanOrigin origin_ = PlanOrigin::hover;
  bool kept_ = false;
};

}  // namespace dmoc::planner
