#include "common/tools/cfsim/udp_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace skein::cfsim {

UdpSwarmServer::UdpSwarmServer(const std::string& host, int base_port,
                               const std::vector<CrazyflieConfig>& drones) {
  in_addr address{};
  if (inet_pton(AF_INET, host.c_str(), &address) != 1) {
    throw std::runtime_error("not an IPv4 address: " + host);
  }
  for (std::size_t i = 0; i < drones.size(); ++i) {
    Drone d;
    d.port = base_port + static_cast<int>(i);
    d.sim = std::make_unique<SimulatedCrazyflie>(drones[i]);
    d.fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (d.fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(static_cast<std::uint16_t>(d.port));
    sa.sin_addr = address;
    if (::bind(d.fd, reinterpret_cast<const sockaddr*>(&sa), sizeof(sa)) != 0) {
      const std::string reason = std::strerror(errno);
      ::close(d.fd);
      for (auto& other : drones_) ::close(other.fd);
      drones_.clear();
      std::string message = "cannot bind udp://";
      message += host;
      message += ':';
      message += std::to_string(d.port);
      message += ": ";
      message += reason;
      throw std::runtime_error(message);
    }
    step_s_ = std::min(step_s_, 1.0 / drones[i].physics_rate_hz);
    drones_.push_back(std::move(d));
  }
  last_ = std::chrono::steady_clock::now();
}

UdpSwarmServer::~UdpSwarmServer() {
  for (auto& d : drones_) ::close(d.fd);
}

void UdpSwarmServer::SendAll(Drone& drone, const std::vector<crtp::Packet>& packets) {
  if (!drone.has_peer) return;  // nobody to talk to yet
  std::uint8_t wire[crtp::kMaxPacketBytes];
  for (const auto& packet : packets) {
    const std::size_t n = packet.WriteTo(wire);
    const auto sent =
        ::sendto(drone.fd, wire, n, 0, reinterpret_cast<const sockaddr*>(drone.peer.data()),
                 static_cast<socklen_t>(drone.peer.size()));
    if (sent < 0) ++send_errors_;  // ECONNREFUSED from an earlier datagram, a full buffer, ...
  }
}

void UdpSwarmServer::RunOnce(std::chrono::microseconds max_wait) {
  std::vector<pollfd> fds(drones_.size());
  for (std::size_t i = 0; i < drones_.size(); ++i) fds[i] = {drones_[i].fd, POLLIN, 0};
  const timespec timeout{static_cast<time_t>(max_wait.count() / 1'000'000),
                         static_cast<long>((max_wait.count() % 1'000'000) * 1000)};
  const int ready = ::ppoll(fds.data(), fds.size(), &timeout, nullptr);
  if (ready > 0) {
    std::uint8_t buffer[2048];
    for (std::size_t i = 0; i < drones_.size(); ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      auto& d = drones_[i];
      for (;;) {  // drain the socket
        sockaddr_in from{};
        socklen_t from_len = sizeof(from);
        const auto n = ::recvfrom(d.fd, buffer, sizeof(buffer), 0,
                                  reinterpret_cast<sockaddr*>(&from), &from_len);
        if (n < 0) break;  // EAGAIN, or an ICMP error reported on the socket
        // cflib connect()s its socket and reads from it: answer where the datagram came from.
        d.peer.assign(reinterpret_cast<const std::uint8_t*>(&from),
                      reinterpret_cast<const std::uint8_t*>(&from) + from_len);
        d.has_peer = true;
        out_.clear();
        d.sim->HandleWire(std::span<const std::uint8_t>(buffer, static_cast<std::size_t>(n)),
                          &out_);
        SendAll(d, out_);
      }
    }
  }
  const auto now = std::chrono::steady_clock::now();
  const double dt_s = std::chrono::duration<double>(now - last_).count();
  last_ = now;
  for (auto& d : drones_) {
    out_.clear();
    d.sim->Advance(dt_s, &out_);
    SendAll(d, out_);
  }
}

void UdpSwarmServer::Run(const std::function<bool()>& stop) {
  last_ = std::chrono::steady_clock::now();
  const auto wait = std::chrono::microseconds(static_cast<std::int64_t>(step_s_ * 1e6));
  while (!stop()) RunOnce(wait);
}

}  // namespace skein::cfsim
