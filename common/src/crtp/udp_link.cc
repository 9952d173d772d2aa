#include "udp_link.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <system_error>

// No connect/disconnect datagrams: cflib's udpdriver.py (since its rewrite, "improve udp driver",
// #592) just connect()s the socket and sends packets; its older version sent FF 01 01 01 first and
// a checksum byte after each packet, which current simulators do not expect.

namespace skein::crtp {
namespace {

using Clock = std::chrono::steady_clock;

std::string ErrnoText(int error) { return std::system_category().message(error); }

// A datagram socket, closed on destruction.
class Socket {
 public:
  explicit Socket(int fd) : fd_(fd) {}
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

struct Address {
  sockaddr_storage storage{};
  socklen_t size = 0;
  int family = AF_UNSPEC;
};

Address Resolve(const UdpUri& uri, const std::string& uri_text) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* result = nullptr;
  const std::string port = std::to_string(uri.port);
  const int r = ::getaddrinfo(uri.host.c_str(), port.c_str(), &hints, &result);
  if (r != 0) {
    throw LinkError(uri_text + ": cannot resolve host '" + uri.host + "': " + gai_strerror(r));
  }
  Address address;
  std::memcpy(&address.storage, result->ai_addr, result->ai_addrlen);
  address.size = result->ai_addrlen;
  address.family = result->ai_family;
  ::freeaddrinfo(result);
  return address;
}

int OpenSocket(int family, const std::string& uri_text) {
  const int fd = ::socket(family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw LinkError(uri_text + ": socket: " + ErrnoText(errno));
  return fd;
}

class UdpLink final : public Link {
 public:
  UdpLink(const UdpUri& uri, const LinkOptions&)
      : uri_text_(ToString(Uri{uri})),
        address_(Resolve(uri, uri_text_)),
        socket_(OpenSocket(address_.family, uri_text_)) {
    // connect(): send() needs no address, and only the peer's datagrams are received.
    if (::connect(socket_.fd(), reinterpret_cast<const sockaddr*>(&address_.storage),
                  address_.size) != 0) {
      throw LinkError(uri_text_ + ": connect: " + ErrnoText(errno));
    }
  }

  void Send(const Packet& packet) override {
    std::array<std::uint8_t, kMaxPacketBytes> wire{};
    const std::size_t size = packet.WriteTo(wire);
    while (::send(socket_.fd(), wire.data(), size, 0) < 0) {
      if (errno == EINTR) continue;
      throw LinkError(uri_text_ + ": send: " + ErrnoText(errno) +
                      (errno == ECONNREFUSED ? " (nothing listening on that port?)" : ""));
    }
    std::lock_guard lock(mutex_);
    ++stats_.sent;
  }

  std::optional<Packet> Receive(std::chrono::microseconds timeout) override {
    const auto deadline = Clock::now() + timeout;
    while (true) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
      pollfd fd{socket_.fd(), POLLIN, 0};
      const int ready = ::poll(&fd, 1, static_cast<int>(std::max<long long>(0, left.count())));
      if (ready < 0) {
        if (errno == EINTR) continue;
        throw LinkError(uri_text_ + ": poll: " + ErrnoText(errno));
      }
      if (ready == 0) return std::nullopt;
      // One byte more than a packet may hold, so that an oversize datagram shows as such.
      std::array<std::uint8_t, kMaxPacketBytes + 1> buffer{};
      const ssize_t n = ::recv(socket_.fd(), buffer.data(), buffer.size(), MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
        throw LinkError(uri_text_ + ": recv: " + ErrnoText(errno) +
                        (errno == ECONNREFUSED ? " (nothing listening on that port?)" : ""));
      }
      std::lock_guard lock(mutex_);
      if (n == 0 || static_cast<std::size_t>(n) > kMaxPacketBytes) {
        ++stats_.malformed;  // not a CRTP packet; keep waiting
        continue;
      }
      ++stats_.received;
      return Packet::FromWire(
          std::span<const std::uint8_t>(buffer.data(), static_cast<std::size_t>(n)));
    }
  }

  std::string uri() const override { return uri_text_; }
  LinkStats stats() const override {
    std::lock_guard lock(mutex_);
    return stats_;
  }

 private:
  const std::string uri_text_;
  const Address address_;
  Socket socket_;
  mutable std::mutex mutex_;  // stats_
  LinkStats stats_;
};

class UdpBroadcaster final : public Broadcaster {
 public:
  explicit UdpBroadcaster(const std::vector<UdpUri>& uris) {
    for (const UdpUri& uri : uris) {
      Target target;
      target.uri_text = ToString(Uri{uri});
      target.address = Resolve(uri, target.uri_text);
      target.socket = std::make_unique<Socket>(OpenSocket(target.address.family, target.uri_text));
      targets_.push_back(std::move(target));
    }
  }

  void Broadcast(const Packet& packet) override {
    std::array<std::uint8_t, kMaxPacketBytes> wire{};
    const std::size_t size = packet.WriteTo(wire);
    for (const Target& target : targets_) {
      while (::sendto(target.socket->fd(), wire.data(), size, 0,
                      reinterpret_cast<const sockaddr*>(&target.address.storage),
                      target.address.size) < 0) {
        if (errno == EINTR) continue;
        throw LinkError(target.uri_text + ": sendto: " + ErrnoText(errno));
      }
    }
  }

 private:
  struct Target {
    std::string uri_text;
    Address address;
    std::unique_ptr<Socket> socket;
  };
  std::vector<Target> targets_;
};

}  // namespace

std::unique_ptr<Link> OpenUdpLink(const UdpUri& uri, const LinkOptions& options) {
  return std::make_unique<UdpLink>(uri, options);
}

std::unique_ptr<Broadcaster> OpenUdpBroadcast(const std::vector<UdpUri>& uris) {
  return std::make_unique<UdpBroadcaster>(uris);
}

}  // namespace skein::crtp
