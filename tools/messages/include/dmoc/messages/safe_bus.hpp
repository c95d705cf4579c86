// An LCM bus whose receive path dmoc owns. liblcm 1.3.1 (Debian 12) trusts the fragment
// offset of a UDP datagram when it reassembles (lcm-proj/lcm#628: offset + size overflows
// in uint32 and the memcpy writes past its buffer), so any host on the group can crash an
// LCM process. For udpm:// URLs this bus receives on its own socket and checks every
// datagram's framing (short messages and fragments, each offset and size bounds-checked
// without overflow) before anything is copied; it publishes through liblcm, which never
// opens its receive socket unless it is asked to handle messages. The wire format is LCM's,
// so lcm-logger, lcm-spy and other LCM clients work with dmoc unchanged. Other URLs
// (memq://, file://) go through liblcm as before.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <vector>

namespace dmoc::messages {

/// LCM's UDP framing, checked: what a datagram is, or why it is refused.
struct Datagram {
  enum class Kind { short_message, fragment, refused } kind = Kind::refused;
  const char* reason = "";
  std::uint32_t sequence = 0;
  std::string channel;  ///< short messages and fragment 0
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
  std::uint32_t message_size = 0, fragment_offset = 0;  ///< fragments
  std::uint16_t fragment = 0, fragments = 0;
};
/// Parses one datagram (never reads past size); messages above max_message are refused.
Datagram parse_datagram(const std::uint8_t* data, std::size_t size, std::uint32_t max_message);

/// Reassembles fragmented messages, one at a time per sender, into a buffer it owns.
class Reassembler {
 public:
  explicit Reassembler(std::uint32_t max_message) : max_message_(max_message) {}
  /// Adds a fragment from `sender`; true when it completes a message (then channel() and
  /// message() hold it until the next call).
  bool add(const Datagram& fragment, std::uint64_t sender);
  const std::string& channel() const { return channel_; }
  const std::vector<std::uint8_t>& message() const { return data_; }

 private:
  std::uint32_t max_message_;
  bool active_ = false;
  std::uint64_t sender_ = 0;
  std::uint32_t sequence_ = 0, received_bytes_ = 0;
  std::uint16_t fragments_ = 0, received_ = 0;
  std::vector<std::uint8_t> data_;
  std::vector<bool> seen_;
  std::string channel_;
};

class SafeBus {
 public:
  using Handler = std::function<void(const std::uint8_t* data, int size)>;
  /// max_message: the largest message accepted (fragmented maps are the largest).
  explicit SafeBus(const std::string& url, std::uint32_t max_message = 64u << 20);
  ~SafeBus();
  SafeBus(const SafeBus&) = delete;
  SafeBus& operator=(const SafeBus&) = delete;

  bool good() const { return good_; }
  const std::string& error() const { return error_; }
  template <class Message>
  int publish(const std::string& channel, const Message* message) {
    return lcm_.publish(channel, message);
  }
  void subscribe(const std::string& channel, Handler handler);
  /// Waits up to timeout_ms, then handles the datagrams waiting, up to max_messages
  /// complete messages (1: one at a time, as liblcm's handle does). Returns the messages
  /// handled (0 on timeout), < 0 on a socket error.
  int handle_timeout(int timeout_ms, int max_messages = 1 << 20);
  /// Datagrams refused so far (framing), and the last reason.
  long refused() const { return refused_; }
  const char* last_refusal() const { return last_refusal_; }

 private:
  void dispatch(const std::string& channel, const std::uint8_t* data, std::size_t size);
  ::lcm::LCM lcm_;
  bool own_receive_ = false, good_ = false;
  int socket_ = -1;
  std::uint32_t max_message_;
  std::string error_;
  std::vector<std::pair<std::string, Handler>> handlers_;
  std::vector<std::uint8_t> datagram_;
  Reassembler reassembler_;
  long refused_ = 0;
  const char* last_refusal_ = "";
  class LcmForward;
  std::vector<std::unique_ptr<LcmForward>> forwards_;
};

}  // namespace dmoc::messages
