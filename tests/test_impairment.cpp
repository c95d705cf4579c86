// The impaired network between vehicles (fleet/impairment.hpp): what it does to datagrams
// is what its options say, over many of them, and a seed gives one schedule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dmoc/fleet/impairment.hpp"

namespace {

using dmoc::fleet::Impairment;
using dmoc::fleet::ImpairmentOptions;
using dmoc::fleet::Outage;

// Sends n datagrams from 1 to 2 at 20 Hz; the arrivals of each (empty: lost).
std::vector<std::vector<double>> send(Impairment& network, int n, int from = 1, int to = 2) {
  std::vector<std::vector<double>> out;
  for (int i = 0; i < n; ++i) {
    double arrivals[2];
    const int k = network.schedule(from, to, 0.05 * i, arrivals);
    out.emplace_back(arrivals, arrivals + k);
  }
  return out;
}

TEST(Impairment, DelaysEveryDatagramByTheDelayPlusAJitterWithinItsBound) {
  ImpairmentOptions options;
  options.delay = 0.1;
  options.jitter = 0.08;
  Impairment network(options, 4);
  const auto sent = send(network, 4000);
  int reordered = 0;
  double last = 0.0;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    ASSERT_EQ(sent[i].size(), 1u) << i;
    const double delay = sent[i][0] - 0.05 * static_cast<double>(i);
    EXPECT_GE(delay, 0.1 - 1e-12);
    EXPECT_LE(delay, 0.18 + 1e-12);
    reordered += sent[i][0] < last;  // a jitter wider than the 50 ms interval reorders
    last = std::max(last, sent[i][0]);
  }
  EXPECT_GT(reordered, 100);
  const auto report = network.report();
  EXPECT_EQ(report.sent, 4000);
  EXPECT_EQ(report.lost + report.cut, 0);
  EXPECT_NEAR(report.delay_p50, 0.14, 0.005);  // uniform on [0.10, 0.18]
  EXPECT_NEAR(report.delay_p99, 0.1792, 0.003);
}

TEST(DelayHistogram, QuantilesAreTheSortedDelaysToItsResolution) {
  dmoc::fleet::DelayHistogram histogram;
  EXPECT_EQ(histogram.quantile(0.5), 0.0);
  std::vector<double> delays;
  std::mt19937_64 random(3);
  std::exponential_distribution<double> spread(1.0 / 0.3);  // a tail past 1 s
  for (int i = 0; i < 20000; ++i) {
    delays.push_back(0.02 + spread(random));
    histogram.add(delays.back());
  }
  std::sort(delays.begin(), delays.end());
  for (const double q : {0.0, 0.1, 0.5, 0.9, 0.99, 1.0}) {
    SCOPED_TRACE(q);
    const double exact = delays[static_cast<std::size_t>(std::lround(q * (delays.size() - 1)))];
    EXPECT_NEAR(histogram.quantile(q), exact, exact < 1.0 ? 0.5e-4 + 1e-12 : 0.5e-2 + 1e-12);
  }
  EXPECT_EQ(histogram.quantile(0.0), delays.front());
  EXPECT_EQ(histogram.max(), delays.back());
  EXPECT_EQ(histogram.count(), 20000);
  dmoc::fleet::DelayHistogram fixed;
  for (int i = 0; i < 10; ++i)
    fixed.add(0.3);
  EXPECT_EQ(fixed.quantile(0.99), 0.3);  // one delay: exact
}

TEST(Impairment, LosesItsFractionIndependentlyOrInBurstsOfTheirMeanLength) {
  for (const double burst : {1.0, 5.0}) {
    SCOPED_TRACE(burst);
    ImpairmentOptions options;
    options.loss = 0.1;
    options.burst = burst;
    options.seed = 7;
    Impairment network(options, 4);
    const auto sent = send(network, 50000);
    long lost = 0, runs = 0;
    for (std::size_t i = 0; i < sent.size(); ++i) {
      const bool gone = sent[i].empty();
      lost += gone;
      runs += gone && (i == 0 || !sent[i - 1].empty());
    }
    EXPECT_NEAR(static_cast<double>(lost) / 50000.0, 0.1, 0.01);
    // Independent losses come in runs of 1 / (1 - p) on average; bursts of `burst`.
    const double mean_run = static_cast<double>(lost) / static_cast<double>(runs);
    EXPECT_NEAR(mean_run, burst > 1.0 ? burst : 1.0 / 0.9, burst > 1.0 ? 0.4 : 0.03);
    EXPECT_EQ(network.report().lost, lost);
    EXPECT_NEAR(network.report().lost_fraction(), 0.1, 0.01);
    if (burst > 1.0) {
      EXPECT_GT(network.report().longest_burst, 15);
    }
  }
}

TEST(Impairment, DuplicatesItsFractionAndCutsALinkBothWaysOverItsOutage) {
  ImpairmentOptions options;
  options.duplicate = 0.2;
  options.outages = {Outage{2, 10.0, 11.0}};
  Impairment network(options, 3);
  const auto to_2 = send(network, 400, 1, 2);  // 0 to 20 s
  const auto from_2 = send(network, 400, 2, 3);
  const auto others = send(network, 400, 1, 3);
  long twice = 0;
  for (int i = 0; i < 400; ++i) {
    const double t = 0.05 * i;
    const bool cut = t >= 10.0 && t < 11.0;
    EXPECT_EQ(to_2[static_cast<std::size_t>(i)].empty(), cut) << t;
    EXPECT_EQ(from_2[static_cast<std::size_t>(i)].empty(), cut) << t;
    EXPECT_FALSE(others[static_cast<std::size_t>(i)].empty()) << t;
    twice += others[static_cast<std::size_t>(i)].size() == 2;
  }
  EXPECT_NEAR(static_cast<double>(twice) / 400.0, 0.2, 0.06);
  EXPECT_EQ(network.report().cut, 2 * 20);
}

TEST(Impairment, OneSeedGivesOneScheduleAndBadOptionsAreNamed) {
  ImpairmentOptions options;
  options.delay = 0.05;
  options.jitter = 0.1;
  options.loss = 0.3;
  options.burst = 3.0;
  options.duplicate = 0.1;
  options.seed = 42;
  Impairment a(options, 2), b(options, 2);
  EXPECT_EQ(send(a, 500), send(b, 500));
  options.seed = 43;
  Impairment c(options, 2);
  EXPECT_NE(send(c, 500), send(b, 500));
  EXPECT_TRUE(options.validate().empty());
  for (auto change : std::vector<void (*)(ImpairmentOptions&)>{
           [](ImpairmentOptions& o) { o.delay = -1.0; }, [](ImpairmentOptions& o) { o.loss = 1.0; },
           [](ImpairmentOptions& o) { o.burst = 0.5; },
           [](ImpairmentOptions& o) { o.jitter = 1e300; },
           [](ImpairmentOptions& o) {
             o.outages = {Outage{2, 5.0, 5.0}};
           }}) {
    ImpairmentOptions bad = options;
    change(bad);
    EXPECT_FALSE(bad.validate().empty());
  }
  Outage outage;
  EXPECT_TRUE(dmoc::fleet::parse_outage("2:10-11.5", outage));
  EXPECT_EQ(outage.vehicle, 2);
  EXPECT_DOUBLE_EQ(outage.to, 11.5);
  for (const char* text : {"2:10", "0:1-2", "2:3-1", "2:1-2x", "x:1-2", ""})
    EXPECT_FALSE(dmoc::fleet::parse_outage(text, outage)) << text;
}

}  // namespace
