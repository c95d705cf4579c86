#include "dmoc/fuzz/fuzz_targets.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "dmoc/messages/messages.hpp"
#include "dmoc/process/process.hpp"

namespace dmoc::fuzz {
namespace {

constexpr std::uint32_t kShortMagic = 0x4C433032, kLongMagic = 0x4C433033;

template <class Message>
Bytes encode(const Message& m) {
  Bytes bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

void put_be(Bytes& bytes, std::size_t at, std::uint64_t value, int width) {
  for (int i = 0; i < width && at + i < bytes.size(); ++i)
    bytes[at + i] = static_cast<std::uint8_t>(value >> (8 * (width - 1 - i)));
}

std::uint64_t bits_of(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

constexpr double kHostileDoubles[] = {std::numeric_limits<double>::max(),
                                      -std::numeric_limits<double>::max(),
                                      1e300,
                                      -1e300,
                                      2e4,
                                      std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::quiet_NaN(),
                                      -0.0,
                                      std::numeric_limits<double>::denorm_min(),
                                      1e-300};
constexpr std::uint64_t kHostileIntegers[] = {0,
                                              1,
                                              0x7fffffff,
                                              0x80000000,
                                              0xffffffff,
                                              0xffffff9c,
                                              0x7fffffffffffffffull,
                                              0x8000000000000000ull,
                                              0xffffffffffffffffull,
                                              129,
                                              65535};

vehicle_state_t good_state(std::int64_t utime, const Vector3& p) {
  ContinuousState s;
  s.p = p;
  ControlInput hover;
  hover.u = Vector2(9.8, 0.0);
  vehicle_state_t m;
  messages::from_state(s, hover, utime, m);
  return m;
}

goal_t good_goal(std::int64_t utime, const Vector3& p) {
  goal_t g{};
  g.utime = utime;
  g.goal_id = 7;
  for (int i = 0; i < 3; ++i)
    g.p[i] = p[i];
  return g;
}

// Four segments of hover at 3 m.
planner::Trajectory hover_trajectory() {
  planner::Trajectory x(4);
  x.N = 4;
  x.h = 0.1;
  for (int k = 0; k <= 4; ++k) {
    x.knots[k].p = Vector3(0.0, 0.0, 3.0);
    x.knots[k].u = Vector2(9.8, 0.0);
  }
  return x;
}

plan_t good_plan(std::int64_t utime) {
  const planner::Trajectory x = hover_trajectory();
  plan_t plan;
  messages::to_plan(x, utime, 1, utime, plan_t::STATUS_OK, plan);
  return plan;
}

// A hovering vehicle's plan as traffic: a box hull, 5 samples.
traffic_t good_traffic(std::int64_t utime) {
  HelicopterParameters vehicle;
  vehicle.body.hull_vertex_count = 8;
  for (int i = 0; i < 8; ++i)
    vehicle.body.hull_vertices[i] =
        Vector3(i & 1 ? 0.4 : -0.6, i & 2 ? 0.2 : -0.2, i & 4 ? 0.15 : -0.15);
  const planner::Trajectory x = hover_trajectory();
  traffic_t m;
  messages::to_traffic(vehicle, x, 2, 1, 1, utime, utime, traffic_t::STATE_FLYING, m);
  return m;
}

// A small valid binary OcTree, built once (the service harness asks for fresh seeds every
// 50 steps).
const Bytes& octomap_blob() {
  static const Bytes blob = [] {
    octomap::OcTree tree(0.5);
    for (int i = 0; i < 20; ++i)
      tree.updateNode(octomap::point3d(0.5f * i, 0.0f, 0.0f), true);
    std::ostringstream out;
    tree.writeBinary(out);
    const std::string text = out.str();
    return Bytes(text.begin(), text.end());
  }();
  return blob;
}

map_update_t map_message(std::int64_t utime, Bytes data) {
  map_update_t m{};
  m.utime = utime;
  m.map_id = 3;
  m.size = static_cast<std::int32_t>(data.size());
  m.data = std::move(data);
  return m;
}

bool finite_all(const double* values, int count) {
  for (int i = 0; i < count; ++i)
    if (!std::isfinite(values[i])) return false;
  return true;
}

// A NUL-terminated channel name, as LCM frames it (nothing for nullptr).
void append_channel(Bytes& bytes, const char* channel) {
  if (!channel) return;
  for (const char* c = channel; *c; ++c)
    bytes.push_back(static_cast<std::uint8_t>(*c));
  bytes.push_back(0);
}

void violation(Findings& findings, const std::string& what) {
  if (findings.violations++ == 0) findings.first = what;
}

}  // namespace

Bytes Mutator::mutate(const Bytes& input) {
  Bytes out = input;
  auto below = [&](std::size_t n) {
    return n == 0 ? std::size_t{0} : static_cast<std::size_t>(random_() % n);
  };
  const int operations = 1 + static_cast<int>(random_() % 4);
  for (int op = 0; op < operations; ++op) {
    if (out.empty()) out.push_back(static_cast<std::uint8_t>(random_()));
    const std::size_t at = below(out.size());
    switch (random_() % 8) {
      case 0:
        out[at] ^= static_cast<std::uint8_t>(1u << (random_() % 8));
        break;
      case 1:
        out[at] = static_cast<std::uint8_t>(random_());
        break;
      case 2:
        put_be(out, at, bits_of(kHostileDoubles[below(std::size(kHostileDoubles))]), 8);
        break;
      case 3:
        put_be(out, at, kHostileIntegers[below(std::size(kHostileIntegers))], 4);
        break;
      case 4:
        put_be(out, at, kHostileIntegers[below(std::size(kHostileIntegers))], 8);
        break;
      case 5:
        out.resize(below(out.size() + 1));
        break;
      case 6:
        for (std::size_t i = 0, n = below(64) + 1; i < n; ++i)
          out.push_back(static_cast<std::uint8_t>(random_()));
        break;
      default: {
        const std::size_t length = std::min<std::size_t>(below(out.size()) + 1, 4096);
        const std::size_t from = below(out.size() - std::min(length, out.size()) + 1);
        const Bytes chunk(out.begin() + static_cast<long>(from),
                          out.begin() + static_cast<long>(std::min(from + length, out.size())));
        out.insert(out.begin() + static_cast<long>(below(out.size() + 1)), chunk.begin(),
                   chunk.end());
      }
    }
  }
  return out;
}

std::vector<Seed> message_seeds(std::int64_t utime) {
  std::vector<Seed> seeds;
  const Vector3 home(0.0, 0.0, 3.0);
  auto state = [&](const std::string& name, vehicle_state_t m) {
    seeds.push_back({name, process::channel::state, encode(m)});
  };
  auto goal = [&](const std::string& name, goal_t m) {
    seeds.push_back({name, process::channel::goal, encode(m)});
  };
  state("good state", good_state(utime, home));
  goal("good goal", good_goal(utime, Vector3(60.0, 0.0, 3.0)));
  seeds.push_back({"good plan", process::channel::plan, encode(good_plan(utime))});
  seeds.push_back({"good map", process::channel::map, encode(map_message(utime, octomap_blob()))});
  seeds.push_back({"good traffic", process::channel::traffic, encode(good_traffic(utime))});
  traffic_t t = good_traffic(utime);
  t.samples[1].v[0] = 1e30f;
  seeds.push_back({"traffic at 1e30 m/s", process::channel::traffic, encode(t)});
  t = good_traffic(utime);
  t.samples[2].p[2] = std::numeric_limits<float>::max();
  seeds.push_back({"traffic at FLT_MAX m", process::channel::traffic, encode(t)});
  t = good_traffic(utime);
  t.vehicle_id = std::numeric_limits<std::int32_t>::min();
  seeds.push_back({"traffic from vehicle INT32_MIN", process::channel::traffic, encode(t)});
  vehicle_state_t m = good_state(utime, home);
  m.velocity[0] = std::numeric_limits<double>::max();
  state("velocity DBL_MAX", m);
  state("20 km away", good_state(utime, Vector3(2e4, 0.0, 3.0)));
  state("1e300 m away", good_state(utime, Vector3(1e300, -1e300, 1e300)));
  state("an hour ahead", good_state(utime + 3600000000ll, home));
  state("utime INT64_MAX", good_state(std::numeric_limits<std::int64_t>::max(), home));
  m = good_state(utime, home);
  m.q[0] = std::numeric_limits<double>::quiet_NaN();
  state("NaN quaternion", m);
  m = good_state(utime, home);
  m.Omega[2] = 1e6;
  state("body rate 1e6", m);
  m = good_state(utime, home);
  m.u_c = 1e300;
  state("collective 1e300", m);
  goal("goal 20 km away", good_goal(utime, Vector3(2e4, 0.0, 3.0)));
  goal("goal 1e300 away", good_goal(utime, Vector3(1e300, 0.0, 3.0)));
  goal("goal inside the terrain", good_goal(utime, Vector3(60.0, 0.0, -2.0)));
  goal_t g = good_goal(utime, home);
  g.has_arrival_time = true;
  g.arrival_time = 1e300;
  goal("arrival 1e300 s", g);
  plan_t p = good_plan(utime);
  p.knots[2].t = -1.0;
  seeds.push_back({"plan time going back", process::channel::plan, encode(p)});
  // Map blobs: a valid header and 256 KB of 0xFF (a tree as deep as it says), garbage,
  // and a size field that lies.
  Bytes deep = octomap_blob();
  const std::string marker = "data\n";
  const auto found = std::search(deep.begin(), deep.end(), marker.begin(), marker.end());
  deep.erase(found + static_cast<long>(marker.size()), deep.end());
  deep.insert(deep.end(), 256 * 1024, 0xFF);
  seeds.push_back({"deep octomap blob", process::channel::map, encode(map_message(utime, deep))});
  seeds.push_back(
      {"garbage map", process::channel::map, encode(map_message(utime, Bytes(4096, 0x5A)))});
  Bytes lying = encode(map_message(utime, octomap_blob()));
  put_be(lying, 8 + 8 + 8, 0x7fffffff, 4);  // fingerprint, utime, map_id, then size
  seeds.push_back({"map size that lies", process::channel::map, lying});
  return seeds;
}

void fuzz_decoders(const Bytes& bytes, Findings& findings) {
  ++findings.executions;
  const int size = static_cast<int>(bytes.size());
  const void* data = bytes.data();
  messages::Check reason;
  bool accepted = false;
  vehicle_state_t state;
  if (messages::decode(data, size, state, reason) && messages::check(state).empty()) {
    accepted = true;
    const double q_norm = std::sqrt(state.q[0] * state.q[0] + state.q[1] * state.q[1] +
                                    state.q[2] * state.q[2] + state.q[3] * state.q[3]);
    if (!finite_all(state.p, 3) || !finite_all(state.velocity, 3) || !finite_all(state.Omega, 3) ||
        !(std::abs(q_norm - 1.0) < 1e-3) || state.utime <= 0)
      violation(findings, "an accepted state has a non-finite field or a non-unit quaternion");
  }
  goal_t goal;
  if (messages::decode(data, size, goal, reason) && messages::check(goal).empty()) {
    accepted = true;
    if (!finite_all(goal.p, 3) || !std::isfinite(goal.yaw))
      violation(findings, "an accepted goal is not finite");
  }
  plan_t plan;
  if (messages::decode(data, size, plan, reason) && messages::check(plan).empty()) {
    accepted = true;
    if (plan.n < 2 || plan.n > plan_t::MAX_KNOTS || static_cast<int>(plan.knots.size()) != plan.n)
      violation(findings, "an accepted plan's knot count is out of range");
    for (const plan_knot_t& k : plan.knots)
      if (!std::isfinite(k.t) || !finite_all(k.p, 3) || !finite_all(k.Omega, 3))
        violation(findings, "an accepted plan has a non-finite knot");
  }
  traffic_t traffic;
  if (messages::decode(data, size, traffic, reason) && messages::check(traffic).empty()) {
    accepted = true;
    if (traffic.n < 2 || traffic.n > traffic_t::MAX_SAMPLES || traffic.hull_count < 1 ||
        traffic.hull_count > traffic_t::MAX_HULL)
      violation(findings, "accepted traffic's counts are out of range");
    planner::NeighbourPlan neighbour;
    messages::to_neighbour(traffic, traffic.utime, neighbour);
    const Vector3 middle =
        neighbour.position(neighbour.start + 0.5 * (neighbour.n - 1) * neighbour.dt);
    if (!middle.allFinite() || !neighbour.attitude(neighbour.start).allFinite() ||
        !std::isfinite(neighbour.radius()))
      violation(findings, "accepted traffic interpolates to a non-finite pose");
  }
  map_update_t map;
  if (messages::decode(data, size, map, reason)) {
    if (static_cast<int>(map.data.size()) != map.size)
      violation(findings, "a decoded map's data does not have its size");
    if (messages::check_octomap_binary(map.data).empty()) {
      accepted = true;
      // What the check passes, octomap's reader must read without harm.
      std::istringstream blob(std::string(map.data.begin(), map.data.end()));
      octomap::OcTree tree(0.1);
      tree.readBinary(blob);
    }
  }
  ++(accepted ? findings.accepted : findings.rejected);
}

std::vector<Bytes> datagram_seeds(std::uint32_t sequence) {
  auto header = [](std::uint32_t magic, std::uint32_t seq) {
    Bytes b(8);
    put_be(b, 0, magic, 4);
    put_be(b, 4, seq, 4);
    return b;
  };
  auto fragment = [](std::uint32_t seq, std::uint32_t size, std::uint32_t offset,
                     std::uint16_t number, std::uint16_t count, const Bytes& payload,
                     const char* channel) {
    Bytes b(20);
    put_be(b, 0, kLongMagic, 4);
    put_be(b, 4, seq, 4);
    put_be(b, 8, size, 4);
    put_be(b, 12, offset, 4);
    put_be(b, 16, number, 2);
    put_be(b, 18, count, 2);
    append_channel(b, channel);
    for (const std::uint8_t byte : payload)
      b.push_back(byte);
    return b;
  };
  const Bytes state = encode(good_state(1000000, Vector3(0, 0, 3)));
  std::vector<Bytes> seeds;
  Bytes short_message = header(kShortMagic, sequence);
  const char* channel = process::channel::state;
  append_channel(short_message, channel);
  for (const std::uint8_t byte : state)
    short_message.push_back(byte);
  seeds.push_back(short_message);
  // A valid two-fragment message, then lcm-proj/lcm#628 and the other broken framings.
  const std::uint32_t total = static_cast<std::uint32_t>(state.size());
  const std::uint32_t half = total / 2;
  seeds.push_back(
      fragment(sequence + 1, total, 0, 0, 2, Bytes(state.begin(), state.begin() + half), channel));
  seeds.push_back(
      fragment(sequence + 1, total, half, 1, 2, Bytes(state.begin() + half, state.end()), nullptr));
  seeds.push_back(fragment(sequence + 2, 2000, 0, 0, 2, Bytes(100, 'A'), channel));
  seeds.push_back(fragment(sequence + 2, 2000, 0xFFFFFF9C, 1, 2, Bytes(200, 'B'), nullptr));
  seeds.push_back(fragment(sequence + 3, 0xFFFFFFFF, 0, 0, 2, Bytes(50, 'C'), channel));
  seeds.push_back(fragment(sequence + 4, 100, 50, 1, 2, Bytes(80, 'D'), nullptr));
  seeds.push_back(fragment(sequence + 5, 100, 0, 5, 2, Bytes(10, 'E'), nullptr));
  seeds.push_back(fragment(sequence + 6, 100, 0, 0, 0, Bytes(10, 'F'), channel));
  seeds.push_back(fragment(sequence + 7, 100, 0, 0, 65535, Bytes(10, 'G'), channel));
  seeds.push_back(header(kShortMagic, sequence));  // no channel at all
  return seeds;
}

void fuzz_datagram(const Bytes& datagram, messages::Reassembler& reassembler, Findings& findings) {
  ++findings.executions;
  constexpr std::uint32_t max_message = 1u << 20;
  const messages::Datagram d =
      messages::parse_datagram(datagram.data(), datagram.size(), max_message);
  if (d.kind == messages::Datagram::Kind::refused) {
    ++findings.rejected;
    return;
  }
  ++findings.accepted;
  const std::uint8_t* end = datagram.data() + datagram.size();
  if (d.payload < datagram.data() || d.payload + d.payload_size > end)
    violation(findings, "a payload reported outside its datagram");
  if (d.kind != messages::Datagram::Kind::fragment) return;
  if (std::uint64_t{d.fragment_offset} + d.payload_size > d.message_size ||
      d.message_size > max_message)
    violation(findings, "a fragment accepted outside its message");
  if (reassembler.add(d, 1) && reassembler.message().size() != d.message_size)
    violation(findings, "a reassembled message of another size than announced");
}

ServiceHarness::ServiceHarness(config::Scenario& scenario, std::uint64_t seed)
    : scenario_(scenario), mutator_(seed), decoded_(plan_t::MAX_KNOTS) {
  daemon::ServiceOutput output;
  output.plan = [this](const plan_t& plan) {
    check(plan);
    if (messages::check(plan).empty()) simulator_->set_plan(plan);
  };
  output.status = [this](const planner_status_t& status) {
    last_status_ = reinterpret_cast<const char*>(status.text);
  };
  daemon::ServiceOptions options = daemon::lockstep_options(daemon::ServiceOptions{});
  // Full plans made ahead (as in real time), so that messages also meet the cycles that
  // publish such a plan again before it starts.
  options.full_lead_min = options.full_lead_max = 0.2;
  service_ = std::make_unique<daemon::PlannerService>(options, scenario_, output);
  ContinuousState initial;
  initial.p = scenario.problem.boundary.p_initial;
  simulator_ = std::make_unique<sim::Simulator>(scenario.problem.vehicle, sim::default_weather(),
                                                initial, utime_);
  seeds_ = message_seeds(utime_);
}

void ServiceHarness::check(const plan_t& plan) {
  ++plans_;
  last_new_ = plan.status == plan_t::STATUS_OK;
  if (!findings_) return;
  if (const messages::Check c = messages::check(plan); !c.empty()) {
    violation(*findings_, "published plan fails its check: " + c);
    return;
  }
  if (!finite_all(plan.external_force, 3))
    violation(*findings_, "a published plan's disturbance estimate is not finite");
  if (plan.status != plan_t::STATUS_OK) return;
  ++new_plans_;
  last_new_step_ = findings_->executions;
  const double residual =
      messages::plan_dynamics_residual(scenario_.problem.vehicle, plan, decoded_);
  if (!(residual <= 1e-6))
    violation(*findings_, "a new plan misses the discrete dynamics: " + std::to_string(residual));
}

void ServiceHarness::step(Findings& findings) {
  findings_ = &findings;
  ++findings.executions;
  auto feed = [&](const std::string& channel, const Bytes& bytes) {
    const int size = static_cast<int>(bytes.size());
    if (channel == process::channel::state) service_->on_state(bytes.data(), size);
    if (channel == process::channel::goal) service_->on_goal(bytes.data(), size);
    if (channel == process::channel::map) service_->on_map(bytes.data(), size);
  };
  const std::uint64_t choice = mutator_.random()() % 10;
  if (choice < 5) {  // the vehicle flies on; its state is the good message
    ++findings.accepted;
    fly();
    if (++good_states_ % 5 == 0) service_->cycle(utime_);
    return;
  }
  // A hostile seed as it is, or mutated; the good map seed is left out (a new map
  // rebuilds the distance field: slow, and not what this harness is for).
  if (findings.executions % 50 == 0) seeds_ = message_seeds(utime_ + 10000);  // fresh utimes
  const Seed* seed = nullptr;
  while (!seed || seed->name == "good map")
    seed = &seeds_[mutator_.random()() % seeds_.size()];
  ++findings.rejected;  // counted as hostile (some mutations stay well-formed)
  feed(seed->channel, choice < 8 ? seed->bytes : mutator_.mutate(seed->bytes));
}

void ServiceHarness::fly() {
  for (int i = 0; i < 10; ++i)
    simulator_->step();
  utime_ = simulator_->utime();
  vehicle_state_t message;
  simulator_->state_message(message);
  const Bytes bytes = encode(message);
  service_->on_state(bytes.data(), static_cast<int>(bytes.size()));
}

bool ServiceHarness::recovers(int cycles) {
  last_new_ = false;
  for (int i = 0; i < cycles * 5; ++i) {
    fly();
    if (i % 5 == 4) service_->cycle(utime_);
  }
  return last_new_;
}

}  // namespace dmoc::fuzz
