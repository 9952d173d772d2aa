#include "skein/dds/participant.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>

#include "skein/cli/log.h"
#include "skein/dds/link_dst_filter.h"
#include "skein/dds/shm_cleanup.h"

namespace skein::dds {
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

std::string AgentParticipantName(int agent_id) { return "skein_agent_" + std::to_string(agent_id); }

std::string InterfaceIpv4Address(const std::string& name_or_address) {
  in_addr parsed{};
  if (inet_pton(AF_INET, name_or_address.c_str(), &parsed) == 1) return name_or_address;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) {
    throw std::runtime_error(std::string("cannot list network interfaces: ") +
                             std::strerror(errno));
  }
  std::string found;
  bool exists = false;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_name == nullptr || name_or_address != a->ifa_name) continue;
    exists = true;
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) != nullptr) {
      found = text;
      break;
    }
  }
  freeifaddrs(list);
  if (found.empty()) {
    throw std::runtime_error("network interface '" + name_or_address + "' " +
                             (exists ? "has no IPv4 address" : "does not exist"));
  }
  return found;
}

std::optional<int> ParseAgentParticipantName(std::string_view name) {
  constexpr std::string_view kPrefix = "skein_agent_";
  if (!name.starts_with(kPrefix)) return std::nullopt;
  const std::string_view digits = name.substr(kPrefix.size());
  int id = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (digits.empty() || digits.front() == '0' || ec != std::errc() ||
      end != digits.data() + digits.size() || id < 1) {
    return std::nullopt;
  }
  return id;
}

// Records the identity of every discovered writer by GUID (middleware thread): the one partition
// of its publisher. Discovery reports a writer before it is matched, so its identity is known
// before its first sample arrives. A writer whose partition changes after discovery is marked
// unknown for good: Access-Permissions checks a changed partition but does not unmatch a writer it
// already accepted, so the first, checked partition is the only one trusted. Identities are
// interned in a deque that never shrinks, so a reader can hand out views without copying.
// It also notes when each remote participant was discovered, whether any of its endpoints
// followed, and when discovery last found anything new, for StalledPeers.
class Participant::Listener : public fdds::DomainParticipantListener {
 public:
  explicit Listener(CallbackError* error) : error_(error) {}

  void on_participant_discovery(fdds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    try {
      using S = rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
      std::lock_guard<std::mutex> lock(mutex_);
      const rtps::GuidPrefix_t& prefix = info.info.m_guid.guidPrefix;
      if (info.status == S::DISCOVERED_PARTICIPANT) {
        // A discovery server has no endpoints of its own, and a peer that failed authentication
        // never will have any for us: neither is a stalled peer.
        if (servers_.count(prefix) != 0 || unauthorized_.count(prefix) != 0) return;
        const auto now = std::chrono::steady_clock::now();
        if (peers_.try_emplace(prefix, Peer{info.info.m_participantName.to_string(), now, false})
                .second) {
          last_progress_ = now;
        }
      } else if (info.status != S::CHANGED_QOS_PARTICIPANT) {
        // Removed, dropped or ignored. A prefix that failed authentication stays noted: Fast DDS
        // may report it again, and prefixes are not reused.
        peers_.erase(prefix);
      }
    } catch (...) {
      error_->Capture();
    }
  }

  void on_subscriber_discovery(fdds::DomainParticipant*,
                               rtps::ReaderDiscoveryInfo&& info) override {
    try {
      std::lock_guard<std::mutex> lock(mutex_);
      SawEndpointOf(info.info.guid().guidPrefix,
                    info.status == rtps::ReaderDiscoveryInfo::DISCOVERED_READER);
    } catch (...) {
      error_->Capture();
    }
  }

  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    try {
      using S = rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
      const rtps::GUID_t guid = info.info.guid();
      std::lock_guard<std::mutex> lock(mutex_);
      SawEndpointOf(guid.guidPrefix, info.status == S::DISCOVERED_WRITER);
      switch (info.status) {
        case S::DISCOVERED_WRITER:
          identities_[guid] = Intern(IdentityOf(info.info.m_qos.m_partition.getNames()));
          break;
        case S::CHANGED_QOS_WRITER: {
          const std::string* now = Intern(IdentityOf(info.info.m_qos.m_partition.getNames()));
          const auto it = identities_.find(guid);
          if (it == identities_.end()) {
            identities_[guid] = now;
          } else if (it->second != now) {
            it->second = nullptr;
          }
          break;
        }
        case S::REMOVED_WRITER:
          // Kept: samples of a writer that has just gone may still wait in a reader's queue, and
          // they are still its samples. GUIDs are not reused, so the map only grows by writers.
          break;
      }
    } catch (...) {
      error_->Capture();
    }
  }

  // Fast DDS 2.9 gives up on a peer after five unanswered handshake requests (about 4 s) and
  // never retries while both live: said once per peer, or the swarm waits with no reason given.
  void onParticipantAuthentication(fdds::DomainParticipant*,
                                   rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status != rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) return;
    try {
      NoteUnauthorized(info.guid.guidPrefix);
      std::ostringstream guid;
      guid << info.guid.guidPrefix;
      spdlog::warn(
          "DDS Security: authentication of participant {} failed (no valid "
          "certificate from this swarm's CA, or its handshake went unanswered)",
          guid.str());
    } catch (...) {
      error_->Capture();
    }
  }

  // Set before the participant exists, so before any discovery callback.
  void SetDiscoveryServers(const std::vector<rtps::GuidPrefix_t>& servers) {
    std::lock_guard<std::mutex> lock(mutex_);
    servers_.insert(servers.begin(), servers.end());
  }

  std::vector<std::string> StalledPeers(std::chrono::steady_clock::duration min_age) const {
    const auto now = std::chrono::steady_clock::now();
    std::vector<std::string> names;
    std::lock_guard<std::mutex> lock(mutex_);
    // While discovery still finds new peers or endpoints it is slow, not stalled: a large swarm
    // on one host takes longer than min_age to discover everyone, and a new participant would
    // only start again from nothing.
    if (now - last_progress_ < min_age) return names;
    for (const auto& [prefix, peer] : peers_) {
      if (!peer.endpoint_seen && now - peer.discovered >= min_age) names.push_back(peer.name);
    }
    return names;
  }

  std::vector<std::string> PeerNames() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> names;
    for (const auto& [prefix, peer] : peers_) names.push_back(peer.name);
    return names;
  }

  std::string_view Find(const rtps::GUID_t& guid) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = identities_.find(guid);
    return it == identities_.end() || it->second == nullptr ? std::string_view()
                                                            : std::string_view(*it->second);
  }

 private:
  // The identity a publisher's partitions name: exactly one partition, a plain name (a wildcard
  // names no one). "" otherwise.
  static std::string IdentityOf(const std::vector<std::string>& partitions) {
    if (partitions.size() != 1) return {};
    const std::string& p = partitions.front();
    return p.find_first_of("*?[]\\") == std::string::npos ? p : std::string();
  }
  // A discovered remote participant (mutex_ held).
  struct Peer {
    std::string name;
    std::chrono::steady_clock::time_point discovered;
    bool endpoint_seen;
  };
  // Fast DDS reports a participant as discovered whether or not its authentication then fails. A
  // new participant of ours cannot mend a peer's credentials, so such a peer is no longer one that
  // may be stalled. Bounded: a flood of failing GUIDs evicts the oldest (which at worst can count
  // as stalled again).
  void NoteUnauthorized(const rtps::GuidPrefix_t& prefix) {
    std::lock_guard<std::mutex> lock(mutex_);
    peers_.erase(prefix);
    if (!unauthorized_.insert(prefix).second) return;
    unauthorized_order_.push_back(prefix);
    if (unauthorized_order_.size() > kMaxUnauthorized) {
      unauthorized_.erase(unauthorized_order_.front());
      unauthorized_order_.pop_front();
    }
  }
  static constexpr std::size_t kMaxUnauthorized = 4096;

  // `discovered`: a new endpoint, not a change or removal of a known one.
  void SawEndpointOf(const rtps::GuidPrefix_t& prefix, bool discovered) {
    if (discovered) last_progress_ = std::chrono::steady_clock::now();
    if (const auto it = peers_.find(prefix); it != peers_.end()) it->second.endpoint_seen = true;
  }

  // nullptr for "", else the interned copy (mutex_ held).
  const std::string* Intern(const std::string& identity) {
    if (identity.empty()) return nullptr;
    for (const std::string& known : interned_) {
      if (known == identity) return &known;
    }
    interned_.push_back(identity);
    return &interned_.back();
  }

  CallbackError* error_;
  mutable std::mutex mutex_;
  std::deque<std::string> interned_;
  std::map<rtps::GUID_t, const std::string*> identities_;
  std::map<rtps::GuidPrefix_t, Peer> peers_;
  std::set<rtps::GuidPrefix_t> servers_;
  std::set<rtps::GuidPrefix_t> unauthorized_;          // failed authentication (NoteUnauthorized)
  std::deque<rtps::GuidPrefix_t> unauthorized_order_;  // the same, oldest first
  std::chrono::steady_clock::time_point last_progress_{};  // newest peer or endpoint discovered
};

namespace {

// Segments and ports left in /dev/shm by processes killed with SIGKILL are never reclaimed by
// Fast DDS 2.9 (nor by `fastdds shm clean`, here); once per process, before its first
// participant, remove those whose owner is gone (RemoveStaleShmFiles: Fast DDS's own flock test).
void RemoveStaleShmOnce(const config::DdsSettings& settings) {
  if (settings.transport == config::DdsSettings::Transport::kUdp) return;
  static std::once_flag once;
  std::call_once(once, [] {
    const ShmCleanupReport r = RemoveStaleShmFiles();
    if (!r.removed.empty()) {
      spdlog::info("removed {} stale Fast DDS shared-memory files of dead processes from {}",
                   r.removed.size(), kDefaultShmDir);
    }
    if (!r.failed.empty()) {
      spdlog::warn("could not remove {} stale Fast DDS shared-memory files (e.g. {}/{})",
                   r.failed.size(), kDefaultShmDir, r.failed.front());
    }
  });
}

void ConfigureFastDdsLogOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Fast DDS logs to stdout by default, and DDS Security logs every refused peer or endpoint
    // as an error: to stderr with the rest of the log, or it would corrupt a process's stdout
    // (skein-ground --json prints its summary there).
    eprosima::fastdds::dds::Log::ClearConsumers();
    auto consumer = std::make_unique<eprosima::fastdds::dds::StdoutErrConsumer>();
    consumer->stderr_threshold(eprosima::fastdds::dds::Log::Kind::Info);
    eprosima::fastdds::dds::Log::RegisterConsumer(std::move(consumer));
    // Fast DDS logs only its errors by default; SKEIN_FASTDDS_LOG=warning shows why a transport
    // or discovery misbehaves (its info level is compiled out of Debian's build).
    if (const char* level = std::getenv("SKEIN_FASTDDS_LOG")) {
      const std::string_view v(level);
      if (v == "warning") {
        eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Kind::Warning);
      } else if (v == "info") {
        eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Kind::Info);
      } else if (v != "error") {
        spdlog::warn("SKEIN_FASTDDS_LOG={} ignored: use error, warning or info", v);
      }
    }
  });
}

std::string IdentityFor(const config::DdsSettings& s, const std::string& name) {
  return s.security.identity.empty() ? name : s.security.identity;
}

// The builtin plugins with the identity's credentials from the PKI; each file must exist, so that
// a missing one is named here rather than by a terse plugin error.
void AddSecurity(const config::SecuritySettings& sec, const std::string& identity,
                 fdds::DomainParticipantQos& qos) {
  const std::string dir = sec.pki_dir.empty() ? config::DefaultPkiDir() : sec.pki_dir;
  const auto file = [&](const std::string& relative) {
    const std::string path = std::filesystem::absolute(dir + "/" + relative).string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw std::runtime_error(
          "DDS Security is on, but " + path +
          " does not exist: create the PKI with `skein-pki --dir " + dir +
          " --agents N` (the launcher does it for you), or set `security: off` in the QoS "
          "file to run unsecured");
    }
    return "file://" + path;
  };
  auto& props = qos.properties().properties();
  const auto set = [&](const std::string& key, const std::string& value) {
    props.emplace_back(key, value);
  };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", file("ca.pem"));
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(identity + "/cert.pem"));
  set("dds.sec.auth.builtin.PKI-DH.private_key", file(identity + "/key.pem"));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("ca.pem"));
  set("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  set("dds.sec.access.builtin.Access-Permissions.permissions", file(identity + "/permissions.p7s"));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// Said once per process, at the first participant, as a warning: with security off anyone on the
// network can read everything, write anything, and claim any identity.
void WarnIfUnsecured(const config::DdsSettings& s) {
  static std::once_flag once;
  if (s.security.enabled) return;
  std::call_once(once, [] {
    spdlog::warn(
        "DDS SECURITY IS OFF (QoS file: security: off): every process on the network can read "
        "and write every skein topic and claim any identity. For debugging only.");
  });
}

// `*id_reservation` receives the participant id held for it (ReserveShmParticipantId).
fdds::DomainParticipantQos MakeQos(const config::DdsSettings& s, const std::string& name,
                                   const std::string& identity,
                                   ShmParticipantIdReservation* id_reservation) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (!s.profiles_file.empty() && factory->load_XML_profiles_file(s.profiles_file) !=
                                      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot load Fast DDS XML profiles '" + s.profiles_file + "'");
  }
  // The default QoS includes any default profile from FASTRTPS_DEFAULT_PROFILES_FILE or the file
  // above; the YAML settings then override what they cover.
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(name);
  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(s.lease_duration_s);
  builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(s.lease_duration_s / 3.0);
  if (s.transport != config::DdsSettings::Transport::kXml) {
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.clear();
    if (s.transport != config::DdsSettings::Transport::kUdp) {
      qos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    }
    if (s.transport != config::DdsSettings::Transport::kShm) {
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      // A companion computer's radio link only (host file `interface:`), not its other networks;
      // and loopback, which never leaves the host: Fast DDS reaches peers on the same host there
      // (without it they discover each other but never their endpoints).
      if (!s.udp_interface.empty()) {
        const std::string address = InterfaceIpv4Address(s.udp_interface);
        udp->interfaceWhiteList.push_back(address);
        if (address != "127.0.0.1") udp->interfaceWhiteList.emplace_back("127.0.0.1");
      }
      qos.transport().user_transports.push_back(udp);
    }
  }
  if ((s.transport == config::DdsSettings::Transport::kShm ||
       s.transport == config::DdsSettings::Transport::kBoth) &&
      qos.wire_protocol().participant_id < 0) {
    // Not a dead listener's port id, which Fast DDS would pick, nor one that a process starting
    // at the same moment takes (shm_cleanup.h).
    const auto& port = qos.wire_protocol().port;
    *id_reservation = ReserveShmParticipantId(
        kDefaultShmDir, s.domain_id,
        {port.portBase, port.domainIDGain, port.participantIDGain, port.offsetd1, port.offsetd3});
    if (id_reservation->id() >= 0) qos.wire_protocol().participant_id = id_reservation->id();
  }
  if (s.discovery == config::DdsSettings::Discovery::kServer) {
    builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    rtps::RemoteServerAttributes server;
    // fast-discovery-server -i N uses the GUID prefix 44.53.<N>.5f.45.50.52.4f.53.49.4d.41.
    rtps::GuidPrefix_t prefix;
    const unsigned char base[12] = {0x44, 0x53, 0x00, 0x5f, 0x45, 0x50,
                                    0x52, 0x4f, 0x53, 0x49, 0x4d, 0x41};
    for (int k = 0; k < 12; ++k) prefix.value[k] = static_cast<rtps::octet>(base[k]);
    prefix.value[2] = static_cast<rtps::octet>(s.server_id);
    server.guidPrefix = prefix;
    rtps::Locator_t locator;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, s.server_address);
    locator.port = static_cast<std::uint32_t>(s.server_port);
    server.metatrafficUnicastLocatorList.push_back(locator);
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
  if (s.security.enabled) AddSecurity(s.security, identity, qos);
  return qos;
}

}  // namespace

Participant::Participant(const config::DdsSettings& settings, const std::string& name)
    : settings_(settings),
      name_(name),
      identity_(IdentityFor(settings, name)),
      listener_(std::make_unique<Listener>(&callback_error_)) {
  ConfigureFastDdsLogOnce();
  RemoveStaleShmOnce(settings);
  WarnIfUnsecured(settings);
  const fdds::DomainParticipantQos qos = MakeQos(settings, name, identity_, &participant_id_);
  std::vector<rtps::GuidPrefix_t> servers;
  for (const auto& server : qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers) {
    servers.push_back(server.guidPrefix);
  }
  listener_->SetDiscoveryServers(servers);
  fdds::StatusMask mask = fdds::StatusMask::none();
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(settings.domain_id), qos, listener_.get(), mask);
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant '" + name + "' on domain " +
                             std::to_string(settings.domain_id));
  }
  // Every participant has the link-sample filter: agents create their ContentFilteredTopic with
  // it, and netem's writer can then evaluate it itself and send each reader only its samples.
  if (participant_->register_content_filter_factory(kLinkDstFilterClass, &LinkDstFilterFactory()) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(std::string("cannot register the DDS content filter ") +
                             kLinkDstFilterClass);
  }
  // Writers in the partition of this process's identity (which Access-Permissions lets only that
  // identity's certificate use); readers in every partition.
  fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
  publisher_qos.partition().push_back(identity_.c_str());
  fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  subscriber_qos.partition().push_back("*");
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    throw std::runtime_error("cannot create DDS publisher/subscriber for '" + name + "'");
  }
}

Participant::~Participant() {
  // No discovery callback may reach the listener once it starts going away, even if the deletion
  // below failed and the middleware kept the participant.
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  if (fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    spdlog::error("DDS participant '{}' could not be deleted", name_);
  }
}

fdds::Topic* Participant::GetTopic(const std::string& topic_name, const fdds::TypeSupport& type) {
  if (const auto it = topics_.find(topic_name); it != topics_.end()) return it->second;
  const std::string& type_name = type.get_type_name();
  // No type information or type object in discovery: Fast DDS 2.9's are refused by XTypes
  // implementations ("invalid TYPE_INFORMATION" in Cyclone DDS), so no endpoint would match. Types
  // match by name, and every skein type is @final (idl/skein.idl). (TypeSupport shares its
  // TopicDataType, so this changes the type being registered.)
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(false);
  if (participant_->find_type(type_name).empty() &&
      type.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register DDS type " + type_name);
  }
  fdds::Topic* topic = participant_->create_topic(topic_name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create DDS topic " + topic_name);
  topics_[topic_name] = topic;
  return topic;
}

std::vector<std::string> Participant::StalledPeers(
    std::chrono::steady_clock::duration min_age) const {
  return listener_->StalledPeers(min_age);
}

std::vector<std::string> Participant::PeerNames() const { return listener_->PeerNames(); }

std::string_view Participant::WriterName(const fdds::SampleInfo& info) const {
  const rtps::GUID_t guid = rtps::iHandle2GUID(info.publication_handle);
  // This participant's own writers are in its own partition.
  if (guid.guidPrefix == participant_->guid().guidPrefix) return identity_;
  return listener_->Find(guid);
}

}  // namespace skein::dds
