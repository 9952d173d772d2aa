#pragma once
/// @file
/// Serves simulated Crazyflies over UDP the way cflib's udpdriver expects: one socket per drone
/// (base port + index), one CRTP packet per datagram, replies and log data to the address the last
/// datagram came from.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/tools/cfsim/sim_crazyflie.h"

namespace skein::cfsim {

/// Many drones in one thread, in real time: each loop reads what arrived, advances every drone
/// by the wall-clock time since the last loop (physics at each drone's rate), and sends replies
/// and due log data. The sockets are non-blocking; the loop waits in poll() at most one physics
/// step.
class UdpSwarmServer {
 public:
  /// Binds host:base_port + i for each drone.
  /// @throws std::runtime_error naming host:port if a socket cannot be bound.
  UdpSwarmServer(const std::string& host, int base_port,
                 const std::vector<CrazyflieConfig>& drones);
  ~UdpSwarmServer();
  UdpSwarmServer(const UdpSwarmServer&) = delete;
  UdpSwarmServer& operator=(const UdpSwarmServer&) = delete;

  /// Runs until `stop()` returns true (checked every loop).
  void Run(const std::function<bool()>& stop);
  /// One loop: waits up to `max_wait` for datagrams, handles them, advances time.
  void RunOnce(std::chrono::microseconds max_wait);

  std::size_t size() const { return drones_.size(); }
  const SimulatedCrazyflie& drone(std::size_t i) const { return *drones_[i].sim; }
  int port(std::size_t i) const { return drones_[i].port; }
  /// Datagrams that could not be sent (e.g. the peer's port closed).
  std::uint64_t send_errors() const { return send_errors_; }

 private:
  struct Drone;
  void SendAll(Drone& drone, const std::vector<crtp::Packet>& packets);

  struct Drone {
    int fd = -1;
    int port = 0;
    std::unique_ptr<SimulatedCrazyflie> sim;
    bool has_peer = false;
    std::vector<std::uint8_t> peer;  // sockaddr_in bytes
  };
  std::vector<Drone> drones_;
  double step_s_ = 0.002;
  std::chrono::steady_clock::time_point last_;
  std::uint64_t send_errors_ = 0;
  std::vector<crtp::Packet> out_;
};

}  // namespace skein::cfsim
