// dmoc's in-repo fuzzer: a seeded mutation loop (Debian 12 has no packaged libFuzzer
// runtime for its default compiler) over every decoder and message check, LCM's UDP
// framing as dmoc's receive path parses and reassembles it, and the planner service's
// handlers. Deterministic for a seed, so a finding is replayed by its seed and iteration.
// Each target checks invariants beyond "did not crash"; a violation is a finding.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/messages/safe_bus.hpp"
#include "dmoc/sim/simulator.hpp"

namespace dmoc::fuzz {

using Bytes = std::vector<std::uint8_t>;

/// Byte-level mutations of LCM-encoded messages (big-endian fields): bit flips, random
/// bytes, hostile doubles (DBL_MAX, 1e300, inf, NaN, -0, denormals) and integers
/// (INT32/INT64 extremes, 0xffffff9c) written at random offsets, truncation, growth,
/// chunk duplication.
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : random_(seed) {}
  Bytes mutate(const Bytes& input);
  std::mt19937_64& random() { return random_; }

 private:
  std::mt19937_64 random_;
};

/// Hostile but well-formed messages (the cases the fail-safe issue lists): each encoded,
/// with a name.
struct Seed {
  std::string name;
  std::string channel;  ///< DMOC_STATE, DMOC_GOAL, DMOC_PLAN, DMOC_MAP or DMOC_TRAFFIC
  Bytes bytes;
};
/// Valid messages of every type, then the hostile ones: DBL_MAX velocities, positions
/// 20 km and 1e300 m away, utimes an hour ahead and at INT64_MAX, NaN quaternions,
/// out-of-range counts, deep and garbage OctoMap blobs.
std::vector<Seed> message_seeds(std::int64_t utime);

struct Findings {
  long executions = 0;
  long accepted = 0;    ///< inputs a decoder and its checks accepted (service: good states)
  long rejected = 0;    ///< the others (service: hostile or mutated messages sent)
  long violations = 0;  ///< invariant failures (each also described in `first`)
  std::string first;
};

/// Decodes bytes as every message type, checks what decodes, and for accepted messages
/// asserts what the checks promise (finite fields, counts within their maxima, unit
/// quaternions). Map blobs go through check_octomap_binary.
void fuzz_decoders(const Bytes& bytes, Findings& findings);

/// Datagrams for dmoc's UDP receive path: valid short messages and fragment runs, and
/// the crafted framings (offsets that wrap, sizes past the message, counts of 0 or 65535).
std::vector<Bytes> datagram_seeds(std::uint32_t sequence);

/// Parses a datagram and feeds fragments to the reassembler; asserts that what is
/// reported lies inside the datagram and that a reassembled message has the size its
/// fragments announced.
void fuzz_datagram(const Bytes& datagram, messages::Reassembler& reassembler, Findings& findings);

/// The planner service under a stream of good and hostile messages, flying the simulated
/// vehicle (its states are the good ones, the plans it flies those published): every
/// published plan passes the message checks, and a new plan holds the discrete dynamics
/// to 1e-6 and is finite in every field (disturbance estimate included).
class ServiceHarness {
 public:
  ServiceHarness(config::Scenario& scenario, std::uint64_t seed);
  /// One step: the vehicle flies 10 ms and its state is sent, or a hostile or mutated
  /// message on a random channel; a cycle every fifth good state.
  void step(Findings& findings);
  long plans() const { return plans_; }
  long new_plans() const { return new_plans_; }
  /// After the storm: good states only, `cycles` cycles; true if the last made a new plan.
  bool recovers(int cycles);
  /// The last status text (why it did not recover, if it did not).
  const std::string& last_status() const { return last_status_; }
  /// The step (execution) that published the last new plan.
  long last_new_plan_step() const { return last_new_step_; }
  Vector3 vehicle_position() const { return simulator_->state().p; }

 private:
  void check(const plan_t& plan);
  void fly();
  config::Scenario& scenario_;
  Mutator mutator_;
  std::unique_ptr<daemon::PlannerService> service_;
  std::vector<Seed> seeds_;
  planner::Trajectory decoded_;
  std::unique_ptr<sim::Simulator> simulator_;
  std::int64_t utime_ = 1000000;
  long good_states_ = 0, plans_ = 0, new_plans_ = 0, last_new_step_ = 0;
  bool last_new_ = false;
  std::string last_status_;
  Findings* findings_ = nullptr;
};

}  // namespace dmoc::fuzz
