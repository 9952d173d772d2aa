#include "skein/crtp/uri.h"

#include <cctype>
#include <cstdio>
#include <vector>

namespace skein::crtp {
namespace {

constexpr std::string_view kRadioScheme = "radio://";
constexpr std::string_view kUdpScheme = "udp://";
constexpr std::string_view kSimScheme = "sim://";
constexpr int kMaxAddressDigits = 10;  // 40-bit nRF24 address

[[noreturn]] void Fail(const std::string& uri, const std::string& what) {
  throw InvalidUri(uri + ": " + what);
}

bool AllDigits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

// A decimal number of at most 9 digits (no overflow), or -1 if `s` is not one.
long ParseDecimal(std::string_view s) {
  if (!AllDigits(s) || s.size() > 9) return -1;
  long value = 0;
  for (const char c : s) value = value * 10 + (c - '0');
  return value;
}

std::vector<std::string_view> Split(std::string_view s, char separator) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(separator, start);
    if (end == std::string_view::npos) {
      parts.push_back(s.substr(start));
      return parts;
    }
    parts.push_back(s.substr(start, end - start));
    start = end + 1;
  }
}

RadioUri ParseRadio(const std::string& uri, std::string_view rest) {
  if (rest.find('?') != std::string_view::npos) {
    Fail(uri, "query parameters are not supported (use LinkOptions)");
  }
  const auto parts = Split(rest, '/');
  if (parts.size() < 3 || parts.size() > 4) {
    Fail(uri, "expected radio://<device>/<channel>/<250K|1M|2M>[/<address>]");
  }
  RadioUri radio;
  const long device = ParseDecimal(parts[0]);
  if (device < 0) {
    Fail(uri, "device '" + std::string(parts[0]) + "' is not a decimal index");
  }
  radio.device_index = static_cast<int>(device);

  const long channel = ParseDecimal(parts[1]);
  if (channel < 0) Fail(uri, "channel '" + std::string(parts[1]) + "' is not a number");
  if (channel > kMaxRadioChannel) {
    Fail(uri, "channel " + std::to_string(channel) + " out of range 0.." +
                  std::to_string(kMaxRadioChannel));
  }
  radio.channel = static_cast<std::uint8_t>(channel);

  if (parts[2] == "250K") {
    radio.rate = DataRate::k250K;
  } else if (parts[2] == "1M") {
    radio.rate = DataRate::k1M;
  } else if (parts[2] == "2M") {
    radio.rate = DataRate::k2M;
  } else {
    Fail(uri, "data rate '" + std::string(parts[2]) + "' is not one of 250K, 1M, 2M");
  }

  if (parts.size() == 4) {
    const std::string_view hex = parts[3];
    if (hex.empty() || hex.size() > kMaxAddressDigits) {
      Fail(uri, "address '" + std::string(hex) + "' must be 1 to 10 hex digits");
    }
    std::uint64_t address = 0;
    for (const char c : hex) {
      if (!std::isxdigit(static_cast<unsigned char>(c))) {
        Fail(uri, "address '" + std::string(hex) + "' has a non-hex character '" + c + "'");
      }
      const int digit = std::isdigit(static_cast<unsigned char>(c))
                            ? c - '0'
                            : std::tolower(static_cast<unsigned char>(c)) - 'a' + 10;
      address = (address << 4) | static_cast<std::uint64_t>(digit);
    }
    radio.address = address;
  }
  return radio;
}

UdpUri ParseUdp(const std::string& uri, std::string_view rest) {
  UdpUri udp;
  std::string_view port_text;
  if (!rest.empty() && rest.front() == '[') {
    const std::size_t close = rest.find(']');
    if (close == std::string_view::npos) Fail(uri, "IPv6 host has no closing ']'");
    udp.host = std::string(rest.substr(1, close - 1));
    if (close + 1 >= rest.size() || rest[close + 1] != ':') {
      Fail(uri, "expected udp://<host>:<port>");
    }
    port_text = rest.substr(close + 2);
  } else {
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string_view::npos) Fail(uri, "expected udp://<host>:<port> (no port)");
    udp.host = std::string(rest.substr(0, colon));
    if (udp.host.find(':') != std::string::npos) {
      Fail(uri, "an IPv6 host must be bracketed, udp://[::1]:<port>");
    }
    port_text = rest.substr(colon + 1);
  }
  if (udp.host.empty()) Fail(uri, "empty host");
  if (udp.host.find('/') != std::string::npos) Fail(uri, "host must not contain '/'");
  const long port = ParseDecimal(port_text);
  if (port < 0) Fail(uri, "port '" + std::string(port_text) + "' is not a number");
  if (port < 1 || port > 65535) {
    Fail(uri, "port " + std::to_string(port) + " out of range 1..65535");
  }
  udp.port = static_cast<std::uint16_t>(port);
  return udp;
}

SimUri ParseSim(const std::string& uri, std::string_view rest) {
  if (rest.empty()) Fail(uri, "empty simulator name");
  for (const char c : rest) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') {
      Fail(uri, std::string("simulator name has a character '") + c +
                    "' other than letters, digits, '_', '-', '.'");
    }
  }
  return SimUri{std::string(rest)};
}

}  // namespace

std::string_view ToString(DataRate rate) {
  switch (rate) {
    case DataRate::k250K:
      return "250K";
    case DataRate::k1M:
      return "1M";
    case DataRate::k2M:
      return "2M";
  }
  return "?";
}

Uri ParseUri(const std::string& uri) {
  const std::string_view text = uri;
  if (text.starts_with(kRadioScheme)) return ParseRadio(uri, text.substr(kRadioScheme.size()));
  if (text.starts_with(kUdpScheme)) return ParseUdp(uri, text.substr(kUdpScheme.size()));
  if (text.starts_with(kSimScheme)) return ParseSim(uri, text.substr(kSimScheme.size()));
  Fail(uri, "unknown scheme (expected radio://, udp:// or sim://)");
}

std::string ToString(const Uri& uri) {
  if (const auto* radio = std::get_if<RadioUri>(&uri)) {
    char address[16];
    std::snprintf(address, sizeof address, "%010llX",
                  static_cast<unsigned long long>(radio->address));
    return "radio://" + std::to_string(radio->device_index) + "/" + std::to_string(radio->channel) +
           "/" + std::string(ToString(radio->rate)) + "/" + address;
  }
  if (const auto* udp = std::get_if<UdpUri>(&uri)) {
    const bool ipv6 = udp->host.find(':') != std::string::npos;
    return "udp://" + (ipv6 ? "[" + udp->host + "]" : udp->host) + ":" + std::to_string(udp->port);
  }
  return "sim://" + std::get<SimUri>(uri).name;
}

}  // namespace skein::crtp
