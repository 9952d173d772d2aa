#pragma once
/// @file
/// The per-host override file of a companion computer (/etc/skein/host.yaml): which UAV this host
/// is, the network interface DDS may use, and the discovery server. Plain data plus its loader.

#include <cstddef>
#include <optional>
#include <string>

#include "skein/config/qos.h"

namespace skein::config {

/// Every key is optional; an empty file overrides nothing.
struct HostConfig {
  std::string source;       ///< the file it came from, for messages
  std::optional<int> id;    ///< `id: 3`, the agent id (1-based)
  std::string interface;    ///< `interface: wlan0` (or an IPv4 address); "" = every interface
  std::string server;       ///< `discovery_server: a.b.c.d[:port]`; "" = the QoS file's
  std::optional<int> port;  ///< the port given with discovery_server, if any
};

/// The longest Linux interface name (IFNAMSIZ - 1).
inline constexpr std::size_t kMaxInterfaceName = 15;

/// Reads a host file. Errors are ConfigError naming the file, line, column and key.
HostConfig LoadHostConfig(const std::string& path);
HostConfig ParseHostConfig(const std::string& yaml_text, const std::string& source_name);

/// Applies the interface and discovery server of `host` to `settings`: the interface becomes the
/// UDP whitelist, discovery_server switches discovery to server mode at that address (and port).
/// @throws ConfigError if the QoS settings have no UDP transport for them to apply to.
void ApplyHostConfig(const HostConfig& host, DdsSettings* settings);

}  // namespace skein::config
