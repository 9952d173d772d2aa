#include "skein/config/host.h"

#include <cstdint>
#include <string>
#include <system_error>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "skein/config/load.h"
#include "yaml_reader.h"

namespace skein::config {
namespace {

using internal::Describe;
using internal::IsDottedQuad;
using internal::Item;

/// A Linux interface name: 1..15 characters of [A-Za-z0-9_.-], not "." or "..".
bool IsInterfaceName(const std::string& text) {
  if (text.empty() || text.size() > kMaxInterfaceName || text == "." || text == "..") return false;
  for (const char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

class HostParser : private internal::Reader {
 public:
  explicit HostParser(std::string source) : Reader(std::move(source)) {}

  HostConfig Parse(const YAML::Node& root) const {
    HostConfig h;
    h.source = source();
    if (root.IsNull()) return h;
    const Item top = internal::RootItem(root);
    if (!root.IsMap()) {
      Fail(top, "the document must be a map of per-host settings, found " + Describe(root));
    }
    CheckKeys(top, {"id", "interface", "discovery_server"});
    if (auto item = Find(top, "id")) {
      h.id = static_cast<int>(IntegerIn(*item, 1, 1'000'000, "an agent id"));
    }
    if (auto item = Find(top, "interface")) {
      const std::string text = String(*item);
      if (!IsInterfaceName(text) && !IsDottedQuad(text)) {
        Fail(*item,
             "expected a network interface name (1..15 of A-Z a-z 0-9 _ . -, e.g. wlan0) or an "
             "IPv4 address, found " +
                 Describe(item->node));
      }
      h.interface = text;
    }
    if (auto item = Find(top, "discovery_server")) ParseServer(*item, h);
    return h;
  }

 private:
  void ParseServer(const Item& item, HostConfig& h) const {
    const std::string text = String(item);
    const std::size_t colon = text.find(':');
    const std::string address = text.substr(0, colon);
    if (!IsDottedQuad(address)) {
      Fail(item,
           "expected an IPv4 address a.b.c.d[:port] (no host names), found " + Describe(item.node));
    }
    h.server = address;
    if (colon == std::string::npos) return;
    std::int64_t port = 0;
    const std::string digits = text.substr(colon + 1);
    if (internal::ParseWhole(digits, port) != std::errc() || port < 1 || port > 65535) {
      Fail(item, "the port after ':' must be an integer in 1..65535, found '" + digits + "'");
    }
    h.port = static_cast<int>(port);
  }
};

}  // namespace

HostConfig ParseHostConfig(const std::string& yaml_text, const std::string& source_name) {
  return HostParser(source_name).Parse(internal::ParseDocument(yaml_text, source_name));
}

HostConfig LoadHostConfig(const std::string& path) {
  return ParseHostConfig(internal::ReadFile(path, "host file"), path);
}

void ApplyHostConfig(const HostConfig& host, DdsSettings* s) {
  using T = DdsSettings::Transport;
  const bool udp = s->transport == T::kUdp || s->transport == T::kBoth;
  if (!host.interface.empty()) {
    if (!udp) {
      throw ConfigError(host.source, 0, 0, "interface",
                        "needs a QoS file with transport udp or both (it selects the UDP "
                        "interface; shared memory has none)");
    }
    s->udp_interface = host.interface;
  }
  if (!host.server.empty()) {
    if (!udp) {
      throw ConfigError(host.source, 0, 0, "discovery_server",
                        "needs a QoS file with transport udp or both (the server is reached over "
                        "UDP)");
    }
    s->discovery = DdsSettings::Discovery::kServer;
    s->server_address = host.server;
    if (host.port) s->server_port = *host.port;
  }
}

}  // namespace skein::config
