#pragma once
// Private: the UDP link (udp://host:port), one CRTP packet per datagram, `[header][payload]`,
// as cflib's udpdriver.py sends them. OpenLink/OpenBroadcast (link.cc) are the public way in.

#include <memory>
#include <vector>

#include "skein/crtp/link.h"
#include "skein/crtp/uri.h"

namespace skein::crtp {

std::unique_ptr<Link> OpenUdpLink(const UdpUri& uri, const LinkOptions& options);
std::unique_ptr<Broadcaster> OpenUdpBroadcast(const std::vector<UdpUri>& uris);

}  // namespace skein::crtp
