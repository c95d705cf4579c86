// dmoc-fleet-relay: the impaired LAN of a real-time fleet. In the hub's network namespace
// each vehicle's namespace hangs on a veth pair of its own (no bridge between them); the
// relay receives every datagram of the bus's multicast group on each vehicle's link and
// sends it on to every other vehicle's link through fleet::Impairment (delay and jitter,
// loss in bursts, duplicates, cut links; per directed link, seeded), and what the hub's
// own processes send (on lo) to every vehicle at once. The hub's processes (the logger,
// the missions) hear each vehicle directly: the log holds what was sent, when.
//
// The impairment's clock starts at SIGUSR1 (the flight's start: outages count from it);
// before, datagrams pass unimpaired and uncounted. SIGINT or SIGTERM ends it, writing
// --report (JSON): the model's counts and delays, and the delays measured on the way
// through (the relay's own latency included).
#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "dmoc/fleet/impairment.hpp"
#include "dmoc/process/json.hpp"
#include "dmoc/process/process.hpp"

namespace {

using namespace dmoc;

volatile std::sig_atomic_t flight_started = 0;
void start_flight(int) {
  flight_started = 1;
}

struct Link {
  std::string interface;
  int vehicle = 0, index = 0, socket = -1;
};

struct Pending {
  double due = 0.0, received = 0.0;
  long sequence = 0;
  int link = 0, buffer = 0;
  bool operator>(const Pending& other) const {
    return due != other.due ? due > other.due : sequence > other.sequence;
  }
};

bool parse_url(const std::string& url, in_addr& group, int& port) {
  char host[64] = {};
  if (std::sscanf(url.c_str(), "udpm://%63[0-9.]:%d", host, &port) != 2 || port < 1 || port > 65535)
    return false;
  return inet_pton(AF_INET, host, &group) == 1 && IN_MULTICAST(ntohl(group.s_addr));
}

bool join(int socket, in_addr group, int index) {
  ip_mreqn request{};
  request.imr_multiaddr = group;
  request.imr_ifindex = index;
  return setsockopt(socket, IPPROTO_IP, IP_ADD_MEMBERSHIP, &request, sizeof request) == 0;
}

class Relay {
 public:
  Relay(const fleet::ImpairmentOptions& options, std::vector<Link> links, in_addr group, int port)
      : links_(std::move(links)), network_(options, max_vehicle()) {
    destination_.sin_family = AF_INET;
    destination_.sin_addr = group;
    destination_.sin_port = htons(static_cast<std::uint16_t>(port));
  }

  // Sends what is due; receives what came. Returns false on a socket error.
  bool run(int receiver) {
    std::vector<std::uint8_t> datagram(65536);
    alignas(cmsghdr) char control[256];
    const auto now = process::monotonic_seconds;
    double start = 0.0;
    // s of the flight, from SIGUSR1; -1 before it.
    auto flight_time = [&] { return start > 0.0 ? now() - start : -1.0; };
    while (!process::stop_requested()) {
      if (flight_started == 1 && start == 0.0) start = now();
      while (!queue_.empty() && queue_.top().due <= now())
        send(queue_.top(), now()), queue_.pop();
      int wait_ms = 50;
      if (!queue_.empty())
        wait_ms = std::clamp(static_cast<int>((queue_.top().due - now()) * 1e3), 0, 50);
      pollfd ready{receiver, POLLIN, 0};
      if (poll(&ready, 1, wait_ms) < 0 && errno != EINTR) return false;
      for (;;) {
        iovec data{datagram.data(), datagram.size()};
        msghdr message{};
        message.msg_iov = &data;
        message.msg_iovlen = 1;
        message.msg_control = control;
        message.msg_controllen = sizeof control;
        const ssize_t size = recvmsg(receiver, &message, MSG_DONTWAIT);
        if (size < 0) break;
        relay(datagram.data(), static_cast<std::size_t>(size), arrival_index(message),
              flight_time(), now());
      }
    }
    return true;
  }

  nlohmann::json report() const {
    const fleet::ImpairmentReport r = network_.report();
    const fleet::ImpairmentOptions& o = network_.options();
    nlohmann::json outages = nlohmann::json::array();
    for (const fleet::Outage& outage : o.outages)
      outages.push_back(
          {{"vehicle", outage.vehicle}, {"from_s", outage.from}, {"to_s", outage.to}});
    return {{"options",
             {{"delay_ms", 1e3 * o.delay},
              {"jitter_ms", 1e3 * o.jitter},
              {"loss_percent", 100.0 * o.loss},
              {"burst", o.burst},
              {"duplicate_percent", 100.0 * o.duplicate},
              {"outages", outages},
              {"seed", o.seed}}},
            {"links", links_.size()},
            {"offered", r.sent},
            {"lost", r.lost},
            {"cut", r.cut},
            {"duplicated", r.duplicated},
            {"longest_burst", r.longest_burst},
            {"lost_percent", 100.0 * r.lost_fraction()},
            {"delay_ms",
             {{"p50", 1e3 * r.delay_p50}, {"p99", 1e3 * r.delay_p99}, {"max", 1e3 * r.delay_max}}},
            {"measured_delay_ms",
             {{"p50", 1e3 * measured_.quantile(0.5)},
              {"p99", 1e3 * measured_.quantile(0.99)},
              {"max", 1e3 * measured_.max()},
              {"datagrams", measured_.count()}}},
            {"unimpaired", unimpaired_},
            {"in_flight_at_end", queue_.size()},
            {"overflowed", overflowed_},
            {"send_errors", send_errors_}};
  }

 private:
  static constexpr std::size_t kMaxPending = 100000;

  int max_vehicle() const {
    int most = 0;
    for (const Link& l : links_)
      most = std::max(most, l.vehicle);
    return most;
  }

  static int arrival_index(msghdr& message) {
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c))
      if (c->cmsg_level == IPPROTO_IP && c->cmsg_type == IP_PKTINFO) {
        in_pktinfo info{};
        std::memcpy(&info, CMSG_DATA(c), sizeof info);
        return info.ipi_ifindex;
      }
    return -1;
  }

  // One datagram that arrived on interface `index` at t (s of the flight; < 0 before it).
  void relay(const std::uint8_t* data, std::size_t size, int index, double t, double clock) {
    const auto from =
        std::find_if(links_.begin(), links_.end(), [&](const Link& l) { return l.index == index; });
    for (std::size_t j = 0; j < links_.size(); ++j) {
      if (from != links_.end() && &links_[j] == &*from) continue;
      double arrivals[2] = {0.0, 0.0};
      int n = 1;
      if (from != links_.end() && t >= 0.0)
        n = network_.schedule(from->vehicle, links_[j].vehicle, t, arrivals);
      else
        ++unimpaired_, arrivals[0] = t;
      for (int k = 0; k < n; ++k)
        enqueue(data, size, static_cast<int>(j), clock + arrivals[k] - t, clock);
    }
  }

  void enqueue(const std::uint8_t* data, std::size_t size, int link, double due, double received) {
    if (queue_.size() >= kMaxPending) {
      ++overflowed_;
      return;
    }
    int buffer = 0;
    if (free_.empty()) {
      buffers_.emplace_back();
      buffer = static_cast<int>(buffers_.size()) - 1;
    } else {
      buffer = free_.back();
      free_.pop_back();
    }
    buffers_[static_cast<std::size_t>(buffer)].assign(data, data + size);
    queue_.push({due, received, sequence_++, link, buffer});
  }

  void send(const Pending& p, double clock) {
    std::vector<std::uint8_t>& data = buffers_[static_cast<std::size_t>(p.buffer)];
    const Link& link = links_[static_cast<std::size_t>(p.link)];
    if (sendto(link.socket, data.data(), data.size(), 0,
               reinterpret_cast<const sockaddr*>(&destination_), sizeof destination_) < 0)
      ++send_errors_;
    else
      measured_.add(clock - p.received);
    free_.push_back(p.buffer);
  }

  std::vector<Link> links_;
  fleet::Impairment network_;
  sockaddr_in destination_{};
  std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> queue_;
  std::vector<std::vector<std::uint8_t>> buffers_;
  std::vector<int> free_;
  long sequence_ = 0, unimpaired_ = 0, overflowed_ = 0, send_errors_ = 0;
  fleet::DelayHistogram measured_;
};

// The receiving socket: the group joined on every link and on lo, arrival interfaces told.
int open_receiver(const std::vector<Link>& links, in_addr group, int port, std::string& why) {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  const int on = 1, buffer = 4 << 20;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_ANY);
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (s < 0 || setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) != 0 ||
      setsockopt(s, IPPROTO_IP, IP_PKTINFO, &on, sizeof on) != 0 ||
      bind(s, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    why = std::strerror(errno);
    return -1;
  }
  setsockopt(s, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
  for (const Link& l : links)
    if (!join(s, group, l.index)) {
      why = "joining the group on " + l.interface + ": " + std::strerror(errno);
      return -1;
    }
  if (!join(s, group, static_cast<int>(if_nametoindex("lo")))) {
    why = std::string("joining the group on lo: ") + std::strerror(errno);
    return -1;
  }
  return s;
}

// One sending socket per link: multicast out of that interface alone, not looped back.
bool open_sender(Link& link, std::string& why) {
  link.socket = socket(AF_INET, SOCK_DGRAM, 0);
  const unsigned char off = 0, ttl = 1;
  ip_mreqn out{};
  out.imr_ifindex = link.index;
  if (link.socket < 0 ||
      setsockopt(link.socket, IPPROTO_IP, IP_MULTICAST_LOOP, &off, sizeof off) != 0 ||
      setsockopt(link.socket, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) != 0 ||
      setsockopt(link.socket, IPPROTO_IP, IP_MULTICAST_IF, &out, sizeof out) != 0) {
    why = link.interface + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

// --link INTERFACE:VEHICLE, each an interface of this namespace; false (told) otherwise.
bool parse_links(const std::vector<std::string>& texts, std::vector<Link>& links) {
  for (const std::string& text : texts) {
    const std::size_t colon = text.rfind(':');
    Link l;
    l.interface = text.substr(0, colon == std::string::npos ? 0 : colon);
    l.vehicle = colon == std::string::npos ? 0 : std::atoi(text.c_str() + colon + 1);
    l.index = static_cast<int>(if_nametoindex(l.interface.c_str()));
    if (l.vehicle < 1 || l.index == 0) {
      std::fprintf(stderr,
                   "dmoc-fleet-relay: --link '%s' is not INTERFACE:VEHICLE of an interface here\n",
                   text.c_str());
      return false;
    }
    links.push_back(l);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  process::CommandLine command_line("dmoc-fleet-relay",
                                    "The impaired LAN between a real-time fleet's vehicles.");
  std::string url = "udpm://239.255.76.67:7667?ttl=1", report_path;
  std::vector<std::string> link_texts, outage_texts;
  double delay_ms = 0.0, jitter_ms = 0.0, loss_percent = 0.0, duplicate_percent = 0.0;
  fleet::ImpairmentOptions options;
  command_line.bus(url);
  command_line.repeated("--link", link_texts, "INTERFACE:VEHICLE, one per vehicle (veth3:3)");
  command_line.option("--delay", delay_ms, "ms added to every datagram between vehicles", 0, 60000);
  command_line.option("--jitter", jitter_ms, "ms: a further delay uniform in [0, jitter]", 0,
                      60000);
  command_line.option("--loss", loss_percent, "% of datagrams lost (long-run)", 0, 99);
  command_line.option("--burst", options.burst, "mean run of losses, datagrams (1: independent)", 1,
                      1e6);
  command_line.option("--duplicate", duplicate_percent, "% of delivered datagrams sent twice", 0,
                      100);
  command_line.repeated("--outage", outage_texts,
                        "ID:FROM-TO: vehicle ID cut off over [FROM, TO) s");
  command_line.option("--seed", options.seed, "the impairment's seed");
  command_line.option("--report", report_path, "where the JSON report goes at the end");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  options.delay = 1e-3 * delay_ms;
  options.jitter = 1e-3 * jitter_ms;
  options.loss = 1e-2 * loss_percent;
  options.duplicate = 1e-2 * duplicate_percent;
  for (const std::string& text : outage_texts) {
    fleet::Outage outage;
    if (!fleet::parse_outage(text, outage)) {
      std::fprintf(stderr, "dmoc-fleet-relay: --outage '%s' is not ID:FROM-TO\n", text.c_str());
      return 2;
    }
    options.outages.push_back(outage);
  }
  if (const std::string why = options.validate(); !why.empty()) {
    std::fprintf(stderr, "dmoc-fleet-relay: %s\n", why.c_str());
    return 2;
  }
  in_addr group{};
  int port = 0;
  if (!parse_url(url, group, port)) {
    std::fprintf(stderr, "dmoc-fleet-relay: '%s' is not udpm://GROUP:PORT\n", url.c_str());
    return 2;
  }
  std::vector<Link> links;
  if (!parse_links(link_texts, links)) return 2;
  std::string why;
  for (Link& l : links)
    if (!open_sender(l, why)) {
      std::fprintf(stderr, "dmoc-fleet-relay: %s\n", why.c_str());
      return 1;
    }
  const int receiver = open_receiver(links, group, port, why);
  if (receiver < 0) {
    std::fprintf(stderr, "dmoc-fleet-relay: %s\n", why.c_str());
    return 1;
  }
  process::install_stop_handler();
  std::signal(SIGUSR1, start_flight);
  Relay relay(options, links, group, port);
  std::fprintf(stderr, "dmoc-fleet-relay: relaying %zu links\n", links.size());
  const bool ok = relay.run(receiver);
  if (!report_path.empty() && !process::write_json_file(report_path, relay.report())) {
    std::fprintf(stderr, "dmoc-fleet-relay: cannot write %s\n", report_path.c_str());
    return 1;
  }
  return ok ? 0 : 1;
}
