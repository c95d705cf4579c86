// The fuzzer's deterministic corpus (tools/fuzz): every decoder and message check, dmoc's
// UDP framing and reassembly, and the planner service under a storm of hostile and
// mutated messages. Sanitized builds (Debug: ASan + UBSan) catch any read or write out of
// bounds; every target also checks its own invariants. `dmoc-fuzz` runs the same for long.
#include <gtest/gtest.h>

#include "dmoc/config/scenario_config.hpp"
#include "dmoc/fuzz/fuzz_targets.hpp"

namespace {

using namespace dmoc;

TEST(Fuzz, DecodersAndChecksHoldTheirPromisesOnMutatedMessages) {
  fuzz::Mutator mutator(1);
  fuzz::Findings findings;
  const std::vector<fuzz::Seed> seeds = fuzz::message_seeds(1000000);
  for (const fuzz::Seed& seed : seeds)
    fuzz::fuzz_decoders(seed.bytes, findings);
  // The good seeds pass; the hostile ones (DBL_MAX, 20 km, 1e300, an hour ahead, NaN,
  // deep or lying map blobs) are either rejected or hold the promises.
  EXPECT_GE(findings.accepted, 4);
  for (int i = 0; i < 20000; ++i)
    fuzz::fuzz_decoders(mutator.mutate(seeds[i % seeds.size()].bytes), findings);
  RecordProperty("accepted", static_cast<int>(findings.accepted));
  RecordProperty("rejected", static_cast<int>(findings.rejected));
  EXPECT_EQ(findings.violations, 0) << findings.first;
  EXPECT_GT(findings.accepted, 1000);  // mutations that still decode reach the checks
  EXPECT_GT(findings.rejected, 1000);
}

TEST(Fuzz, DatagramFramingRefusesWhatLiesAndReassemblesWhatIsTrue) {
  fuzz::Mutator mutator(2);
  fuzz::Findings findings;
  messages::Reassembler reassembler(1u << 20);
  std::vector<fuzz::Bytes> seeds = fuzz::datagram_seeds(10);
  for (const fuzz::Bytes& d : seeds)
    fuzz::fuzz_datagram(d, reassembler, findings);
  // Passed: the short message, the two good fragments, and the well-framed first
  // fragments of #628's message and of a 65535-fragment one. Refused: lcm-proj/lcm#628's
  // offset, a 4 GB message, a fragment past its message's end, a fragment number past its
  // count, zero fragments, a header without a channel.
  EXPECT_EQ(findings.accepted, 5);
  EXPECT_EQ(findings.rejected, 6);
  for (int i = 0; i < 20000; ++i)
    fuzz::fuzz_datagram(mutator.mutate(seeds[i % seeds.size()]), reassembler, findings);
  EXPECT_EQ(findings.violations, 0) << findings.first;
  EXPECT_GT(findings.accepted, 100);
}

TEST(Fuzz, TheServiceOutlivesAStormAndStillPlans) {
  config::Scenario scenario;
  const config::LoadResult loaded =
      config::load_scenario(std::string(DMOC_SOURCE_DIR) + "/config/scenarios/canyon.yaml",
                            scenario, config::LoadOptions{DMOC_TEST_MAP_CACHE});
  ASSERT_TRUE(loaded.ok) << loaded.error;
  fuzz::ServiceHarness harness(scenario, 3);
  fuzz::Findings findings;
  // The sanitized build solves ~10x slower: a shorter storm there (the same seed, so the
  // first 1,000 steps are the Release storm's).
#ifdef NDEBUG
  const int steps = 3000;
#else
  const int steps = 1000;
#endif
  for (int i = 0; i < steps; ++i)
    harness.step(findings);
  RecordProperty("plans", static_cast<int>(harness.plans()));
  RecordProperty("new_plans", static_cast<int>(harness.new_plans()));
  EXPECT_EQ(findings.violations, 0) << findings.first;
  EXPECT_GT(harness.new_plans(), 50);  // it kept planning through the storm
  // No message left lasting damage: with good states only, it makes new plans again.
  EXPECT_TRUE(harness.recovers(10)) << harness.last_status();
}

}  // namespace
