#pragma once
/// @file
/// A link to one Crazyflie (radio, UDP or in-process sim), chosen by URI as cflib does, and a
/// swarm-wide broadcaster. Implementations: radio_link.h, sim_link.h, UDP (private).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// The link cannot carry packets: no device, the Crazyflie never ACKs, a socket error, or the
/// simulated Crazyflie has gone away. The message starts with the link's URI.
class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Counters since the link was opened. Which ones move depends on the link (see each field).
struct LinkStats {
  std::uint64_t sent = 0;      ///< packets Send() delivered (radio: ACKed; udp/sim: queued)
  std::uint64_t received = 0;  ///< packets Receive() returned
  std::uint64_t acked = 0;     ///< radio: transfers ACKed, null polls included
  std::uint64_t lost = 0;      ///< radio: transfers not ACKed; sim: downlink dropped, queue full
  std::uint64_t retries = 0;   ///< radio: transfers repeated after no ACK (software resends)
  std::uint64_t radio_retransmissions = 0;  ///< radio: hardware retries (ACK status bits 7..4)
  std::uint64_t polls = 0;                  ///< radio: null packets (0xFF) sent to pull downlink
  std::uint64_t malformed = 0;   ///< udp: datagrams dropped, empty or over kMaxPacketBytes
  std::uint64_t duplicates = 0;  ///< radio with safelink: repeated downlink payloads dropped
};

/// Options for OpenLink. The defaults are cflib's.
struct LinkOptions {
  /// radio: transfers without an ACK before Send() throws, and consecutive unanswered polls
  /// before Receive() throws (cflib radiodriver `_nr_of_retries`). Each transfer already
  /// includes the radio's ARC = 3 hardware retries.
  int max_attempts = 100;
  /// radio: negotiate safelink (`FF 05 01`; header bits 3/2 as up/down counters), so a resent
  /// packet is not applied twice and a lost ACK does not lose downlink data.
  bool safelink = true;
  /// radio: after 10 empty polls in a row Receive() waits this long between polls (cflib).
  std::chrono::milliseconds idle_poll_period{10};
  /// Downlink packets buffered between Receive() calls (radio: ACK payloads that arrived during
  /// Send(); udp: the kernel buffers instead). When full the oldest is dropped and counted lost.
  std::size_t receive_queue_capacity = 64;
  /// sim: how long Send() waits for room in the simulated Crazyflie's inbox before throwing.
  std::chrono::milliseconds send_timeout{100};
};

/// A bidirectional CRTP link to one Crazyflie.
///
/// Thread safety: every method may be called from any thread; the intended use is one thread
/// calling Send() and one calling Receive() at the same time. The radio link serializes its
/// USB transfers (one radio may serve several links). No implementation runs a background
/// thread: downlink is pulled only while someone calls Receive() (or rides on Send()'s ACKs).
class Link {
 public:
  virtual ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  /// Delivers one packet.
  /// radio: waits for the ACK and resends (up to max_attempts transfers); an ACK payload is
  /// kept for Receive(). udp: one datagram. sim: into the simulated Crazyflie's inbox.
  /// @throws LinkError if the Crazyflie never ACKs, on a socket/USB error, or if the simulated
  ///   Crazyflie is gone or not draining.
  virtual void Send(const Packet& packet) = 0;

  /// The next downlink packet, or nullopt after `timeout` (zero: do not wait).
  /// radio: polls with null packets (0xFF) whose ACKs carry the downlink, at least once per call
  /// unless a packet is already buffered; null packets from the Crazyflie (port 15, channel 3,
  /// "nothing to say") are not returned.
  /// @throws LinkError as Send(), and on the radio after max_attempts unanswered polls in a row.
  virtual std::optional<Packet> Receive(std::chrono::microseconds timeout) = 0;

  /// The canonical URI (ToString(ParseUri(uri))).
  virtual std::string uri() const = 0;
  virtual LinkStats stats() const = 0;

 protected:
  Link() = default;
};

/// Sends one packet to many Crazyflies without ACK (swarm-wide commands).
/// radio: one transfer per (device, channel, rate) to address FFE7E7E7E7 with ACK off and no IN
/// read; the URIs' own addresses are not used. udp/sim: one copy to each URI, dropped if a sim
/// inbox is full. Loss is silent, as on the radio. Thread-safe.
class Broadcaster {
 public:
  virtual ~Broadcaster();
  Broadcaster(const Broadcaster&) = delete;
  Broadcaster& operator=(const Broadcaster&) = delete;

  /// @throws LinkError on a USB/socket error, or if a radio's firmware cannot broadcast.
  virtual void Broadcast(const Packet& packet) = 0;

 protected:
  Broadcaster() = default;
};

/// Opens the link a URI names (see uri.h). radio: opens the Crazyradio on first use and shares it
/// with the other links on that device; sim: connects to the SimEndpoint serving the name.
/// @throws InvalidUri if the URI is malformed; LinkError if the device or simulator is missing.
std::unique_ptr<Link> OpenLink(const std::string& uri, const LinkOptions& options = {});

/// A broadcaster over the given URIs (schemes may be mixed).
/// @throws InvalidUri, LinkError as OpenLink.
std::unique_ptr<Broadcaster> OpenBroadcast(const std::vector<std::string>& uris);

}  // namespace skein::crtp
