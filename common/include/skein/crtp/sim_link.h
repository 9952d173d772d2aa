#pragma once
/// @file
/// sim://<name>: an in-process packet pipe between the ground station's Link and a simulated
/// Crazyflie in the same process, which serves the name with a SimEndpoint (the device end).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "skein/crtp/link.h"
#include "skein/crtp/packet.h"

namespace skein::crtp {

namespace detail {
struct SimChannel;
}  // namespace detail

/// The names served in one process. OpenLink("sim://cf1") and a default-constructed SimEndpoint
/// use Default(); tests may make their own bus, which must outlive its endpoints. Thread-safe.
class SimBus {
 public:
  SimBus();
  ~SimBus();
  SimBus(const SimBus&) = delete;
  SimBus& operator=(const SimBus&) = delete;

  static SimBus& Default();

  /// The ground end of sim://<name>. At most one per name at a time (it is the only reader of
  /// the downlink). Send() waits up to options.send_timeout for room in the device's inbox.
  /// @throws LinkError if nothing serves the name ("no simulated Crazyflie serves sim://cf1"),
  ///   or a link to it is already open.
  std::unique_ptr<Link> Connect(const std::string& name, const LinkOptions& options = {});

  /// Copies each packet into every named device's inbox, dropping it where that inbox is full
  /// or the device has gone (like a radio broadcast, no ACK). May coexist with a Connect() link.
  /// @throws LinkError if a name is not served when opening.
  std::unique_ptr<Broadcaster> ConnectBroadcast(const std::vector<std::string>& names);

  bool serves(const std::string& name) const;

 private:
  friend class SimEndpoint;
  // The channel is shared by the two ends, each of which may be destroyed first (the survivor
  // then sees the other as gone); the bus only lists the served ones.
  std::shared_ptr<detail::SimChannel> Find(const std::string& name) const;

  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<detail::SimChannel>> channels_;
};

/// The device end of sim://<name>: what a simulated Crazyflie reads its uplink from and writes
/// its downlink to. Serving starts at construction and ends at destruction; the ground link then
/// throws LinkError from Send()/Receive() (after draining what is queued). Thread-safe.
class SimEndpoint {
 public:
  static constexpr std::size_t kDefaultQueueCapacity = 64;

  /// @throws InvalidUri if `name` is not a valid sim name; LinkError if it is already served.
  explicit SimEndpoint(const std::string& name, SimBus& bus = SimBus::Default(),
                       std::size_t queue_capacity = kDefaultQueueCapacity);
  ~SimEndpoint();
  SimEndpoint(const SimEndpoint&) = delete;
  SimEndpoint& operator=(const SimEndpoint&) = delete;

  /// The next packet from the ground (in order), or nullopt after `timeout`.
  std::optional<Packet> Receive(std::chrono::microseconds timeout);
  /// Queues a packet for the ground link. Returns false, dropping it, if no ground link is open
  /// or its queue is full (counted in the link's stats().lost), as a radio loses downlink.
  bool Send(const Packet& packet);

  /// A ground link is open.
  bool connected() const;
  const std::string& name() const { return name_; }

 private:
  const std::string name_;
  SimBus& bus_;
  std::shared_ptr<detail::SimChannel> channel_;
};

}  // namespace skein::crtp
