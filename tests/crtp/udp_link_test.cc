// The UDP link against a real socket on 127.0.0.1 standing in for a SITL Crazyflie.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <vector>

#include "expect_throw.h"
#include "skein/crtp/link.h"

namespace skein::crtp {
namespace {

using Bytes = std::vector<std::uint8_t>;

// A UDP socket bound to an ephemeral port on 127.0.0.1: the simulated Crazyflie's side.
class Peer {
 public:
  Peer() : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    socklen_t size = sizeof address;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &size);
    port_ = ntohs(address.sin_port);
  }
  ~Peer() { Close(); }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;

  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  std::string uri() const { return "udp://127.0.0.1:" + std::to_string(port_); }

  // The next datagram (remembering who sent it), or empty after 1 s.
  Bytes Receive() {
    pollfd fd{fd_, POLLIN, 0};
    if (::poll(&fd, 1, 1000) != 1) return {};
    std::array<std::uint8_t, 256> buffer{};
    from_size_ = sizeof from_;
    const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), 0,
                                 reinterpret_cast<sockaddr*>(&from_), &from_size_);
    return Bytes(buffer.begin(), buffer.begin() + std::max<ssize_t>(0, n));
  }
  // Replies to whoever sent the last datagram.
  void Reply(const Bytes& datagram) {
    ASSERT_EQ(::sendto(fd_, datagram.data(), datagram.size(), 0,
                       reinterpret_cast<sockaddr*>(&from_), from_size_),
              static_cast<ssize_t>(datagram.size()));
  }

 private:
  int fd_;
  std::uint16_t port_ = 0;
  sockaddr_storage from_{};
  socklen_t from_size_ = 0;
};

TEST(UdpLinkTest, RoundTripOnePacketPerDatagram) {
  Peer peer;
  auto link = OpenLink(peer.uri());
  EXPECT_EQ(link->uri(), peer.uri());
  const Bytes payload = {1, 2, 3};
  link->Send(Packet(Port::kCommanderGeneric, 0, payload));
  EXPECT_EQ(peer.Receive(), (Bytes{0x7C, 1, 2, 3}));  // [header][payload], nothing else

  peer.Reply({0x5C, 9, 9});
  const auto packet = link->Receive(std::chrono::seconds(1));
  ASSERT_TRUE(packet);
  EXPECT_EQ(packet->port(), Port::kLog);
  EXPECT_EQ(packet->payload_size(), 2u);
  EXPECT_FALSE(link->Receive(std::chrono::milliseconds(20)));
  EXPECT_EQ(link->stats().sent, 1u);
  EXPECT_EQ(link->stats().received, 1u);
}

TEST(UdpLinkTest, OversizeAndEmptyDatagramsAreRejected) {
  Peer peer;
  auto link = OpenLink(peer.uri());
  link->Send(Packet(Port::kLinkCtrl, 3));  // a null packet: lets the peer learn our address
  EXPECT_EQ(peer.Receive(), (Bytes{0xFF}));
  peer.Reply(Bytes(kMaxPacketBytes + 1, 0x3C));
  peer.Reply({});
  peer.Reply(Bytes(kMaxPacketBytes, 0x3C));  // the largest valid packet
  const auto packet = link->Receive(std::chrono::seconds(1));
  ASSERT_TRUE(packet);
  EXPECT_EQ(packet->payload_size(), kMaxPayloadBytes);
  EXPECT_EQ(link->stats().malformed, 2u);
}

TEST(UdpLinkTest, NothingListeningIsALinkError) {
  std::string uri;
  {
    Peer gone;
    uri = gone.uri();
  }
  auto link = OpenLink(uri);
  link->Send(Packet(Port::kLinkCtrl, 3));  // the ICMP "port unreachable" comes back
  EXPECT_THROW_MATCHING(link->Receive(std::chrono::milliseconds(500)), LinkError,
                        "^udp://127\\.0\\.0\\.1:[0-9]+: recv: .*nothing listening");
}

TEST(UdpLinkTest, BroadcastSendsACopyToEachUri) {
  Peer a;
  Peer b;
  auto broadcaster = OpenBroadcast({a.uri(), b.uri()});
  const Bytes payload = {3, 0};
  broadcaster->Broadcast(Packet(Port::kSetpointHighLevel, 0, payload));
  EXPECT_EQ(a.Receive(), (Bytes{0x8C, 3, 0}));
  EXPECT_EQ(b.Receive(), (Bytes{0x8C, 3, 0}));
}

TEST(UdpLinkTest, UnresolvableHost) {
  EXPECT_THROW_MATCHING(OpenLink("udp://no-such-host.invalid:19850"), LinkError,
                        "cannot resolve host 'no-such-host\\.invalid'");
}

}  // namespace
}  // namespace skein::crtp
