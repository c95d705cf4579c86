// A seeded model of an impaired network between vehicles: each datagram on each directed
// link (sender to receiver: multicast reaches each receiver or not on its own) is delayed
// (fixed plus uniform jitter; a jitter wider than the send interval reorders), lost (in
// bursts: a two-state Gilbert-Elliott chain per link), duplicated, or cut with one
// vehicle's link for an interval. Counted in the caller's clock: in lockstep, simulated
// time. It reports what it did, so that a run states the delay and loss it had.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace dmoc::fleet {

/// One vehicle's link cut, both ways, over [from, to) s.
struct Outage {
  int vehicle = 0;  ///< the vehicle's id
  double from = 0.0, to = 0.0;
};

struct ImpairmentOptions {
  double delay = 0.0;      ///< s added to every datagram
  double jitter = 0.0;     ///< s: a further delay uniform in [0, jitter]
  double loss = 0.0;       ///< long-run fraction of datagrams lost, in [0, 1)
  double burst = 1.0;      ///< mean length of a run of losses (datagrams); 1: independent
  double duplicate = 0.0;  ///< fraction of the datagrams delivered that come twice
  std::vector<Outage> outages;
  std::uint64_t seed = 1;
  /// Any impairment at all (otherwise the network delivers at once, as without one).
  bool any() const {
    return delay > 0.0 || jitter > 0.0 || loss > 0.0 || duplicate > 0.0 || !outages.empty();
  }
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// "ID:FROM-TO" (s), e.g. "2:10-11"; false (and `outage` untouched) for anything else.
bool parse_outage(const std::string& text, Outage& outage);

/// What the network did, over every directed link.
struct ImpairmentReport {
  long sent = 0;        ///< datagrams offered (one per receiver)
  long lost = 0;        ///< by the loss model
  long cut = 0;         ///< by an outage
  long duplicated = 0;  ///< delivered a second time
  long longest_burst = 0;
  double delay_p50 = 0.0, delay_p99 = 0.0, delay_max = 0.0;  ///< s, of those delivered
  double lost_fraction() const { return sent > 0 ? static_cast<double>(lost + cut) / sent : 0.0; }
};

/// Percentiles of delays in fixed memory (a run of an hour stays flat): 0.1 ms bins below
/// 1 s, 10 ms bins to 60 s; a percentile is its bin's centre (the extremes exact).
class DelayHistogram {
 public:
  DelayHistogram();
  void add(double delay);
  long count() const { return count_; }
  /// The q-quantile (q in [0, 1]) in s; 0 when empty.
  double quantile(double q) const;
  double max() const { return count_ > 0 ? max_ : 0.0; }

 private:
  std::vector<long> bins_;
  long count_ = 0;
  double min_ = 0.0, max_ = 0.0;
};

class Impairment {
 public:
  /// Links between vehicles with ids 1..vehicles (an id outside has no link state and is
  /// delivered unimpaired).
  Impairment(const ImpairmentOptions& options, int vehicles);
  /// A datagram from vehicle `from` to vehicle `to` sent at t: the times it arrives, in
  /// `arrivals` (0, 1 or 2 of them). Returns how many.
  int schedule(int from, int to, double t, double arrivals[2]);
  /// Percentiles of the delays so far, with the counts.
  ImpairmentReport report() const;
  const ImpairmentOptions& options() const { return options_; }

 private:
  bool cut(int vehicle, double t) const;
  ImpairmentOptions options_;
  int vehicles_;
  std::mt19937_64 random_;
  std::vector<char> bad_;   // per directed link: the loss chain is in its lossy state
  std::vector<long> run_;   // per directed link: the current run of losses
  double enter_bad_ = 0.0;  // P(good -> lossy) per datagram
  double leave_bad_ = 1.0;  // P(lossy -> good)
  ImpairmentReport counts_;
  DelayHistogram delays_;
};

}  // namespace dmoc::fleet
