#include "dmoc/messages/safe_bus.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace dmoc::messages {

namespace {

constexpr std::uint32_t kShortMagic = 0x4c433032;  // "LC02"
constexpr std::uint32_t kLongMagic = 0x4c433033;   // "LC03"
constexpr std::size_t kMaxChannel = 63;            // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr std::size_t kLongHeader = 20;

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}
std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

// A NUL-terminated channel starting at `from`, within the datagram and LCM's length limit.
bool read_channel(const std::uint8_t* data, std::size_t size, std::size_t from,
                  std::string& channel, std::size_t& end) {
  const std::size_t limit = std::min(size, from + kMaxChannel + 1);
  for (std::size_t i = from; i < limit; ++i) {
    if (data[i] == 0) {
      channel.assign(reinterpret_cast<const char*>(data + from), i - from);
      end = i + 1;
      return i > from;
    }
  }
  return false;
}

}  // namespace

Datagram parse_datagram(const std::uint8_t* data, std::size_t size, std::uint32_t max_message) {
  Datagram d;
  if (data == nullptr || size < 8) {
    d.reason = "shorter than an LCM header";
    return d;
  }
  const std::uint32_t magic = be32(data);
  d.sequence = be32(data + 4);
  std::size_t end = 0;
  if (magic == kShortMagic) {
    if (!read_channel(data, size, 8, d.channel, end)) {
      d.reason = "channel name missing, unterminated or too long";
      return d;
    }
    d.payload = data + end;
    d.payload_size = size - end;
    d.kind = Datagram::Kind::short_message;
    return d;
  }
  if (magic != kLongMagic) {
    d.reason = "not an LCM datagram";
    return d;
  }
  if (size < kLongHeader) {
    d.reason = "fragment shorter than its header";
    return d;
  }
  d.message_size = be32(data + 8);
  d.fragment_offset = be32(data + 12);
  d.fragment = be16(data + 16);
  d.fragments = be16(data + 18);
  if (d.message_size > max_message) {
    d.reason = "fragmented message larger than accepted";
    return d;
  }
  if (d.fragments == 0 || d.fragment >= d.fragments) {
    d.reason = "fragment number outside its message";
    return d;
  }
  end = kLongHeader;
  if (d.fragment == 0) {
    if (d.fragment_offset != 0 || !read_channel(data, size, kLongHeader, d.channel, end)) {
      d.reason = "first fragment without offset 0 and a channel";
      return d;
    }
  }
  d.payload = data + end;
  d.payload_size = size - end;
  // In 64 bits: offset + size cannot wrap (lcm-proj/lcm#628 is this sum in uint32).
  if (std::uint64_t{d.fragment_offset} + d.payload_size > d.message_size) {
    d.reason = "fragment outside its message";
    return d;
  }
  d.kind = Datagram::Kind::fragment;
  return d;
}

bool Reassembler::add(const Datagram& f, std::uint64_t sender) {
  if (!active_ || sender != sender_ || f.sequence != sequence_) {
    active_ = true;
    sender_ = sender;
    sequence_ = f.sequence;
    fragments_ = f.fragments;
    received_ = 0;
    received_bytes_ = 0;
    data_.resize(f.message_size);  // grows only for a larger message, within max_message_
    seen_.assign(f.fragments, false);
    channel_.clear();
  }
  if (f.fragments != fragments_ || f.message_size != data_.size() ||
      f.message_size > max_message_) {
    active_ = false;  // inconsistent with the fragments before it: dropped
    return false;
  }
  if (seen_[f.fragment]) return false;  // a duplicate
  if (f.payload_size > 0) std::memcpy(data_.data() + f.fragment_offset, f.payload, f.payload_size);
  seen_[f.fragment] = true;
  ++received_;
  received_bytes_ += static_cast<std::uint32_t>(f.payload_size);
  if (f.fragment == 0) channel_ = f.channel;
  if (received_ < fragments_) return false;
  active_ = false;
  return received_bytes_ == data_.size() && !channel_.empty();
}

class SafeBus::LcmForward {
 public:
  explicit LcmForward(Handler handler) : handler_(std::move(handler)) {}
  void forward(const ::lcm::ReceiveBuffer* buffer, const std::string&) {
    handler_(static_cast<const std::uint8_t*>(buffer->data), static_cast<int>(buffer->data_size));
  }

 private:
  Handler handler_;
};

SafeBus::SafeBus(const std::string& url, std::uint32_t max_message)
    : lcm_(url), max_message_(max_message), reassembler_(max_message) {
  good_ = lcm_.good();
  std::string address = url;
  if (address.empty()) {
    const char* fallback = std::getenv("LCM_DEFAULT_URL");
    address = fallback ? fallback : "udpm://239.255.76.67:7667";
  }
  if (!good_ || address.rfind("udpm://", 0) != 0) return;  // liblcm receives
  own_receive_ = true;
  const std::string rest = address.substr(7, address.find('?') - 7);
  const std::size_t colon = rest.find(':');
  const std::string group = rest.substr(0, colon);
  const int port = colon == std::string::npos ? 7667 : std::atoi(rest.c_str() + colon + 1);
  in_addr group_address{};
  if (inet_pton(AF_INET, group.c_str(), &group_address) != 1 || port <= 0 || port > 65535) {
    good_ = false;
    error_ = "cannot parse the udpm address '" + address + "'";
    return;
  }
  socket_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  const int yes = 1, buffer = 4 << 20;
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_ANY);
  local.sin_port = htons(static_cast<std::uint16_t>(port));
  ip_mreq membership{};
  membership.imr_multiaddr = group_address;
  membership.imr_interface.s_addr = htonl(INADDR_ANY);
  if (socket_ < 0 || setsockopt(socket_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes) != 0 ||
      bind(socket_, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
      setsockopt(socket_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &membership, sizeof membership) != 0 ||
      fcntl(socket_, F_SETFL, O_NONBLOCK) != 0) {
    good_ = false;
    error_ = std::string("cannot receive on ") + address + ": " + std::strerror(errno);
    return;
  }
  setsockopt(socket_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);  // best effort
  datagram_.resize(65536);
}

SafeBus::~SafeBus() {
  if (socket_ >= 0) ::close(socket_);
}

void SafeBus::subscribe(const std::string& channel, Handler handler) {
  if (own_receive_) {
    handlers_.emplace_back(channel, std::move(handler));
    return;
  }
  forwards_.push_back(std::make_unique<LcmForward>(std::move(handler)));
  lcm_.subscribe(channel, &LcmForward::forward, forwards_.back().get());
}

void SafeBus::dispatch(const std::string& channel, const std::uint8_t* data, std::size_t size) {
  for (auto& [name, handler] : handlers_) {
    if (name == channel) handler(data, static_cast<int>(size));
  }
}

int SafeBus::handle_timeout(int timeout_ms, int max_messages) {
  if (!own_receive_) return lcm_.handleTimeout(timeout_ms);
  if (!good_) return -1;
  pollfd waiting{socket_, POLLIN, 0};
  const int ready = ::poll(&waiting, 1, timeout_ms);
  if (ready <= 0) return ready < 0 && errno != EINTR ? -1 : 0;
  int handled = 0;
  // Bounded: a flood cannot hold the caller here forever.
  for (int i = 0; i < 4096 && handled < max_messages; ++i) {
    sockaddr_in from{};
    socklen_t from_size = sizeof from;
    const ssize_t got = ::recvfrom(socket_, datagram_.data(), datagram_.size(), 0,
                                   reinterpret_cast<sockaddr*>(&from), &from_size);
    if (got < 0) break;  // EAGAIN: nothing more waiting
    const Datagram d =
        parse_datagram(datagram_.data(), static_cast<std::size_t>(got), max_message_);
    if (d.kind == Datagram::Kind::refused) {
      ++refused_;
      last_refusal_ = d.reason;
      continue;
    }
    if (d.kind == Datagram::Kind::short_message) {
      dispatch(d.channel, d.payload, d.payload_size);
      ++handled;
      continue;
    }
    const std::uint64_t sender =
        (std::uint64_t{ntohl(from.sin_addr.s_addr)} << 16) | ntohs(from.sin_port);
    if (reassembler_.add(d, sender)) {
      dispatch(reassembler_.channel(), reassembler_.message().data(),
               reassembler_.message().size());
      ++handled;
    }
  }
  return handled;
}

}  // namespace dmoc::messages
