#include "skein/crtp/link.h"

#include <variant>

#include "skein/crtp/radio_link.h"
#include "skein/crtp/sim_link.h"
#include "skein/crtp/uri.h"
#include "udp_link.h"

namespace skein::crtp {
namespace {

// Several broadcasters (one per scheme) behind one.
class MultiBroadcaster final : public Broadcaster {
 public:
  explicit MultiBroadcaster(std::vector<std::unique_ptr<Broadcaster>> parts)
      : parts_(std::move(parts)) {}
  void Broadcast(const Packet& packet) override {
    for (const auto& part : parts_) part->Broadcast(packet);
  }

 private:
  const std::vector<std::unique_ptr<Broadcaster>> parts_;
};

}  // namespace

Link::~Link() = default;
Broadcaster::~Broadcaster() = default;

std::unique_ptr<Link> OpenLink(const std::string& uri, const LinkOptions& options) {
  const Uri parsed = ParseUri(uri);
  if (const auto* radio = std::get_if<RadioUri>(&parsed)) {
    return RadioRegistry::Default().OpenLink(*radio, options);
  }
  if (const auto* udp = std::get_if<UdpUri>(&parsed)) return OpenUdpLink(*udp, options);
  return SimBus::Default().Connect(std::get<SimUri>(parsed).name, options);
}

std::unique_ptr<Broadcaster> OpenBroadcast(const std::vector<std::string>& uris) {
  std::vector<RadioUri> radios;
  std::vector<UdpUri> udps;
  std::vector<std::string> sims;
  for (const std::string& uri : uris) {
    Uri parsed = ParseUri(uri);
    if (auto* radio = std::get_if<RadioUri>(&parsed)) {
      radios.push_back(*radio);
    } else if (auto* udp = std::get_if<UdpUri>(&parsed)) {
      udps.push_back(std::move(*udp));
    } else {
      sims.push_back(std::get<SimUri>(parsed).name);
    }
  }
  std::vector<std::unique_ptr<Broadcaster>> parts;
  if (!radios.empty()) parts.push_back(RadioRegistry::Default().OpenBroadcast(radios));
  if (!udps.empty()) parts.push_back(OpenUdpBroadcast(udps));
  if (!sims.empty()) parts.push_back(SimBus::Default().ConnectBroadcast(sims));
  if (parts.size() == 1) return std::move(parts.front());
  return std::make_unique<MultiBroadcaster>(std::move(parts));
}

}  // namespace skein::crtp
