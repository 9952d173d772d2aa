#pragma once
/// @file
/// A Fast DDS participant built from DdsSettings (transports, discovery, lease, DDS Security),
/// owning its publisher, subscriber and topics, and knowing which process wrote each sample.

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "skein/config/qos.h"
#include "skein/dds/callback_error.h"
#include "skein/dds/shm_cleanup.h"

namespace skein::dds {

/// Participant names identify processes: "skein_agent_<id>", "skein_netem", "skein_ground",
/// "skein_netem_ctl". Each is also the identity (certificate) the process presents with security.
std::string AgentParticipantName(int agent_id);
/// The id of "skein_agent_<id>" (decimal, no sign or leading zero, >= 1); nullopt for any other
/// name.
std::optional<int> ParseAgentParticipantName(std::string_view name);

/// The IPv4 address for DdsSettings::udp_interface: the text itself if it is an address, else the
/// first IPv4 address of the interface of that name (the UDP whitelist takes addresses).
/// @throws std::runtime_error if there is no such interface or it has no IPv4 address.
std::string InterfaceIpv4Address(const std::string& name_or_address);
constexpr const char* kNetemParticipantName = "skein_netem";
constexpr const char* kGroundParticipantName = "skein_ground";

/// RAII: the constructor creates everything or throws std::runtime_error; the destructor deletes
/// all contained entities. Registers the generated type objects before creating the participant
/// (required for ContentFilteredTopic). Not copyable.
///
/// Identity: the process's identity is its name (or settings.security.identity). Its publisher is
/// in the DDS partition named after it, its subscriber in "*". With security on, the identity is
/// the certificate's, and each identity's permissions allow its writers only in its own partition,
/// so a writer's partition says, authenticated, which process it belongs to. With security off the
/// partition is chosen by the process and proves nothing, exactly like a participant name.
class Participant {
 public:
  Participant(const config::DdsSettings& settings, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  const config::DdsSettings& settings() const { return settings_; }
  const std::string& name() const { return name_; }
  /// The identity this participant presents (its certificate with security on).
  const std::string& identity() const { return identity_; }

  /// The topic `topic_name` of `type` (registered on first use), created once and cached.
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& topic_name,
                                          const eprosima::fastdds::dds::TypeSupport& type);

  /// The identity of the process whose writer sent a sample: the partition of that writer's
  /// publisher, learnt at its discovery (the certificate-backed identity when security is on).
  /// Empty if the writer is unknown, has not exactly one concrete partition, or changed its
  /// partition after discovery (a reader treats all these as an unknown writer). The view stays
  /// valid while this participant lives (identities are interned, never freed).
  std::string_view WriterName(const eprosima::fastdds::dds::SampleInfo& info) const;

  /// Names of the remote participants that discovery and authentication have reported for at
  /// least `min_age` but none of whose readers or writers has been discovered; none while any
  /// peer or endpoint was newly discovered within `min_age` (discovery still progressing, as in a
  /// large swarm starting on one host). Fast DDS 2.9 with
  /// DDS Security sometimes never completes endpoint discovery with one peer after the handshake
  /// (about 1 start-up in 15 on a loaded 2-core host); a healthy peer's endpoints follow within
  /// a second or two. See discovery_stall.h.
  std::vector<std::string> StalledPeers(std::chrono::steady_clock::duration min_age) const;

  /// Names of the remote participants discovered so far (discovery servers excepted), for
  /// start-up progress messages.
  std::vector<std::string> PeerNames() const;

  /// Rethrows, on the calling thread, an exception that a middleware callback of this participant
  /// or of one of its endpoints captured.
  void RethrowCallbackError() { callback_error_.RethrowIfAny(); }
  CallbackError& callback_error() { return callback_error_; }

 private:
  class Listener;

  config::DdsSettings settings_;
  std::string name_;
  std::string identity_;
  CallbackError callback_error_;
  std::unique_ptr<Listener> listener_;
  ShmParticipantIdReservation participant_id_;  // held until after participant_ is deleted
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace skein::dds
