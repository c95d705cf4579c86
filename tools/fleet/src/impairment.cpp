#include "dmoc/fleet/impairment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dmoc::fleet {

std::string ImpairmentOptions::validate() const {
  auto bad = [](double x, double lo, double hi) {
    return !(std::isfinite(x) && x >= lo && x <= hi);
  };
  if (bad(delay, 0.0, 60.0)) return "delay must be within [0, 60] s";
  if (bad(jitter, 0.0, 60.0)) return "jitter must be within [0, 60] s";
  if (bad(loss, 0.0, 0.99)) return "loss must be within [0, 0.99]";
  if (bad(burst, 1.0, 1e6)) return "burst must be at least 1 datagram";
  if (bad(duplicate, 0.0, 1.0)) return "duplicate must be within [0, 1]";
  for (const Outage& o : outages)
    if (o.vehicle < 1 || !std::isfinite(o.from) || !std::isfinite(o.to) || !(o.to > o.from))
      return "an outage needs a vehicle id >= 1 and an interval from < to";
  return {};
}

bool parse_outage(const std::string& text, Outage& outage) {
  int vehicle = 0, used = 0;
  double from = 0.0, to = 0.0;
  if (std::sscanf(text.c_str(), "%d:%lf-%lf%n", &vehicle, &from, &to, &used) != 3 ||
      used != static_cast<int>(text.size()) || vehicle < 1 || !std::isfinite(from) ||
      !std::isfinite(to) || !(to > from))
    return false;
  outage = {vehicle, from, to};
  return true;
}

Impairment::Impairment(const ImpairmentOptions& options, int vehicles)
    : options_(options),
      vehicles_(std::max(vehicles, 0)),
      random_(options.seed),
      bad_(static_cast<std::size_t>(vehicles_ * vehicles_), 0),
      run_(bad_.size(), 0) {
  // The chain's stationary lossy fraction is enter / (enter + leave) = loss, its mean run
  // of losses 1 / leave = burst.
  if (options_.burst > 1.0 && options_.loss > 0.0) {
    leave_bad_ = 1.0 / options_.burst;
    enter_bad_ = std::min(1.0, options_.loss * leave_bad_ / (1.0 - options_.loss));
  }
}

bool Impairment::cut(int vehicle, double t) const {
  return std::any_of(options_.outages.begin(), options_.outages.end(), [&](const Outage& o) {
    return o.vehicle == vehicle && t >= o.from && t < o.to;
  });
}

int Impairment::schedule(int from, int to, double t, double arrivals[2]) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ++counts_.sent;
  const bool linked = from >= 1 && from <= vehicles_ && to >= 1 && to <= vehicles_;
  if (!linked) {
    arrivals[0] = t;
    return 1;
  }
  if (cut(from, t) || cut(to, t)) {
    ++counts_.cut;
    return 0;
  }
  const auto link = static_cast<std::size_t>((from - 1) * vehicles_ + (to - 1));
  bool lost = false;
  if (options_.burst > 1.0) {
    bad_[link] = bad_[link] ? unit(random_) >= leave_bad_ : unit(random_) < enter_bad_;
    lost = bad_[link] != 0;
  } else {
    lost = unit(random_) < options_.loss;
  }
  run_[link] = lost ? run_[link] + 1 : 0;
  counts_.longest_burst = std::max(counts_.longest_burst, run_[link]);
  if (lost) {
    ++counts_.lost;
    return 0;
  }
  int n = 0;
  const int copies = unit(random_) < options_.duplicate ? 2 : 1;
  for (int c = 0; c < copies; ++c) {
    const double delay = options_.delay + options_.jitter * unit(random_);
    delays_.push_back(delay);
    arrivals[n++] = t + delay;
  }
  if (copies == 2) ++counts_.duplicated;
  return n;
}

ImpairmentReport Impairment::report() const {
  ImpairmentReport r = counts_;
  if (delays_.empty()) return r;
  std::vector<double> sorted = delays_;
  std::sort(sorted.begin(), sorted.end());
  auto at = [&](double q) {
    return sorted[static_cast<std::size_t>(
        std::lround(q * static_cast<double>(sorted.size() - 1)))];
  };
  r.delay_p50 = at(0.5);
  r.delay_p99 = at(0.99);
  r.delay_max = sorted.back();
  return r;
}

}  // namespace dmoc::fleet
