#include "dmoc/fleet/separation_monitor.hpp"

#include <algorithm>

#include "dmoc/core/so3.hpp"
#include "dmoc/planner/verify/separation_check.hpp"

namespace dmoc::fleet {

namespace {

// Vehicle b's state at utime: positions linear between the states around it, the nearer
// one's attitude; false outside b's states or across a gap of max_gap or more.
bool state_at(const std::vector<TimedState>& b, std::int64_t utime, double max_gap,
              TimedState& out) {
  const auto after = std::lower_bound(
      b.begin(), b.end(), utime, [](const TimedState& s, std::int64_t t) { return s.utime < t; });
  if (after == b.end()) return false;
  if (after->utime == utime) {
    out = *after;
    return true;
  }
  if (after == b.begin()) return false;
  const TimedState& before = *(after - 1);
  const double gap = 1e-6 * static_cast<double>(after->utime - before.utime);
  if (gap >= max_gap) return false;
  const double s = 1e-6 * static_cast<double>(utime - before.utime) / gap;
  out.utime = utime;
  out.p = (1.0 - s) * before.p + s * after->p;
  out.R = s < 0.5 ? before.R : after->R;
  return true;
}

void compare(const std::vector<TimedState>& a, const std::vector<TimedState>& b, bool a_first,
             const BodyGeometry& body, const MonitorOptions& options, PairSeparation& pair,
             int& violations) {
  TimedState other;
  for (const TimedState& s : a) {
    if (!state_at(b, s.utime, options.max_gap, other)) continue;
    ++pair.samples;
    const double d = a_first ? planner::hull_separation(body, s.R, s.p, body, other.R, other.p,
                                                        options.vertical_scale, options.cap)
                             : planner::hull_separation(body, other.R, other.p, body, s.R, s.p,
                                                        options.vertical_scale, options.cap);
    if (d < options.d_v) ++violations;
    if (d < pair.min_separation) {
      pair.min_separation = d;
      pair.utime = s.utime;
    }
  }
}

}  // namespace

SeparationReport monitor_separation(const std::vector<int>& ids,
                                    const std::vector<std::vector<TimedState>>& flown,
                                    const BodyGeometry& body, const MonitorOptions& options) {
  SeparationReport report;
  for (std::size_t i = 0; i < flown.size(); ++i)
    for (std::size_t j = i + 1; j < flown.size(); ++j) {
      PairSeparation pair;
      pair.vehicle_a = ids[i];
      pair.vehicle_b = ids[j];
      // At either vehicle's instants: states of unsynchronized simulators interleave.
      compare(flown[i], flown[j], true, body, options, pair, report.violations);
      compare(flown[j], flown[i], false, body, options, pair, report.violations);
      report.pairs.push_back(pair);
      if (pair.min_separation < report.closest.min_separation) report.closest = pair;
    }
  return report;
}

}  // namespace dmoc::fleet
