#pragma once
/// @file
/// Crazyflie link URIs as cflib and crazyflie-link-cpp spell them (radio://, udp://) plus sim://
/// for an in-process simulated Crazyflie: parsing, validation and the canonical spelling.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

namespace skein::crtp {

/// A URI that cannot be parsed; the message names the URI and the part that is wrong.
class InvalidUri : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Radio data rate; the values are what SET_DATA_RATE takes (crazyradio usb_radio_protocol.md).
enum class DataRate : std::uint8_t { k250K = 0, k1M = 1, k2M = 2 };

/// "250K", "1M" or "2M".
std::string_view ToString(DataRate rate);

/// The Crazyflie's factory radio address.
inline constexpr std::uint64_t kDefaultRadioAddress = 0xE7E7E7E7E7;
/// The address every Crazyflie also listens on, without ACK (crazyflie-link-cpp BROADCAST_ADDRESS).
inline constexpr std::uint64_t kBroadcastRadioAddress = 0xFFE7E7E7E7;
/// Highest radio channel (2400 + 125 MHz).
inline constexpr int kMaxRadioChannel = 125;

/// `radio://<device index>/<channel>/<rate>[/<address>]`.
struct RadioUri {
  int device_index = 0;  ///< which Crazyradio (0 = first found)
  std::uint8_t channel = 2;
  DataRate rate = DataRate::k2M;
  std::uint64_t address = kDefaultRadioAddress;  ///< 40 bits, sent most significant byte first
  friend bool operator==(const RadioUri&, const RadioUri&) = default;
};

/// `udp://<host>:<port>`; host is a name, an IPv4 address or a bracketed IPv6 address.
struct UdpUri {
  std::string host;
  std::uint16_t port = 0;
  friend bool operator==(const UdpUri&, const UdpUri&) = default;
};

/// `sim://<name>`: a simulated Crazyflie in this process (see sim_link.h).
struct SimUri {
  std::string name;
  friend bool operator==(const SimUri&, const SimUri&) = default;
};

using Uri = std::variant<RadioUri, UdpUri, SimUri>;

/// Parses and validates a link URI.
/// - radio: device a decimal index; channel 0..125; rate 250K, 1M or 2M; address 1 to 10 hex
///   digits, zero-padded on the left as cflib does (default E7E7E7E7E7). No query string.
/// - udp: host non-empty, port 1..65535.
/// - sim: name of letters, digits, '_', '-', '.'.
/// @throws InvalidUri naming what is wrong, e.g. "radio://0/200/2M: channel 200 out of range
///   0..125".
Uri ParseUri(const std::string& uri);

/// The canonical spelling, e.g. "radio://0/80/2M/E7E7E7E701" (address always 10 upper-case hex
/// digits), "udp://127.0.0.1:19850", "[::1]" bracketed, "sim://cf1".
std::string ToString(const Uri& uri);

}  // namespace skein::crtp
