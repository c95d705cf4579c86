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

namespace {
constexpr double kFine = 1e-4, kCoarse = 1e-2, kFineEnd = 1.0, kEnd = 60.0;
constexpr int kFineBins = 10000;
constexpr int kBins = kFineBins + 5900 + 1;  // the last: beyond 60 s
}  // namespace

DelayHistogram::DelayHistogram() : bins_(kBins, 0) {}

void DelayHistogram::add(double delay) {
  if (!std::isfinite(delay)) return;
  delay = std::max(delay, 0.0);
  int bin = kBins - 1;
  if (delay < kFineEnd)
    bin = std::min(static_cast<int>(delay / kFine), kFineBins - 1);
  else if (delay < kEnd)
    bin = std::min(kFineBins + static_cast<int>((delay - kFineEnd) / kCoarse), kBins - 2);
  ++bins_[static_cast<std::size_t>(bin)];
  min_ = count_ == 0 ? delay : std::min(min_, delay);
  max_ = count_ == 0 ? delay : std::max(max_, delay);
  ++count_;
}

double DelayHistogram::quantile(double q) const {
  if (count_ == 0) return 0.0;
  // The same rank as sorting the delays and taking element round(q (n - 1)).
  const long rank = std::lround(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_ - 1));
  if (rank == 0) return min_;
  if (rank == count_ - 1) return max_;
  long seen = 0;
  int bin = 0;
  for (; bin < kBins; ++bin) {
    seen += bins_[static_cast<std::size_t>(bin)];
    if (seen > rank) break;
  }
  const double centre = bin < kFineBins   ? (bin + 0.5) * kFine
                        : bin < kBins - 1 ? kFineEnd + (bin - kFineBins + 0.5) * kCoarse
                                          : max_;
  return std::clamp(centre, min_, max_);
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
    delays_.add(delay);
    arrivals[n++] = t + delay;
  }
  if (copies == 2) ++counts_.duplicated;
  return n;
}

ImpairmentReport Impairment::report() const {
  ImpairmentReport r = counts_;
  r.delay_p50 = delays_.quantile(0.5);
  r.delay_p99 = delays_.quantile(0.99);
  r.delay_max = delays_.max();
  return r;
}

}  // namespace dmoc::fleet
