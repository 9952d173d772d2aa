#include "skein/dds/participant.h"

#include <charconv>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <stdexcept>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "skein/cli/log.h"
#include "skein/dds/link_dst_filter.h"
#include "skeinTypeObject.h"

namespace skein::dds {
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

std::string AgentParticipantName(int agent_id) { return "skein_agent_" + std::to_string(agent_id); }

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

// Records the name of every discovered participant by GUID prefix (middleware thread). Names are
// interned in a deque that never shrinks, so a reader can hand out views without copying.
class Participant::Listener : public fdds::DomainParticipantListener {
 public:
  explicit Listener(CallbackError* error) : error_(error) {}

  void on_participant_discovery(fdds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    try {
      if (info.status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
          info.status == rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
        Add(info.info.m_guid.guidPrefix, info.info.m_participantName.to_string());
      }
    } catch (...) {
      error_->Capture();
    }
  }
  std::string_view Find(const rtps::GuidPrefix_t& prefix) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = names_.find(prefix);
    return it == names_.end() ? std::string_view() : std::string_view(*it->second);
  }
  void Add(const rtps::GuidPrefix_t& prefix, const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = names_.find(prefix);
    if (it != names_.end() && *it->second == name) return;
    interned_.push_back(name);
    names_[prefix] = &interned_.back();
  }

 private:
  CallbackError* error_;
  mutable std::mutex mutex_;
  std::deque<std::string> interned_;
  std::map<rtps::GuidPrefix_t, const std::string*> names_;
};

namespace {

void RegisterTypesOnce() {
  static std::once_flag once;
  std::call_once(once, [] { registerskeinTypes(); });
}

fdds::DomainParticipantQos MakeQos(const config::DdsSettings& s, const std::string& name) {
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
      qos.transport().user_transports.push_back(
          std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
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
  return qos;
}

}  // namespace

Participant::Participant(const config::DdsSettings& settings, const std::string& name)
    : settings_(settings), name_(name), listener_(std::make_unique<Listener>(&callback_error_)) {
  RegisterTypesOnce();
  const fdds::DomainParticipantQos qos = MakeQos(settings, name);
  fdds::StatusMask mask = fdds::StatusMask::none();
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(settings.domain_id), qos, listener_.get(), mask);
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant '" + name + "' on domain " +
                             std::to_string(settings.domain_id));
  }
  listener_->Add(participant_->guid().guidPrefix, name);
  // Every participant has the link-sample filter: agents create their ContentFilteredTopic with
  // it, and netem's writer can then evaluate it itself and send each reader only its samples.
  if (participant_->register_content_filter_factory(kLinkDstFilterClass, &LinkDstFilterFactory()) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(std::string("cannot register the DDS content filter ") +
                             kLinkDstFilterClass);
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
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
  if (participant_->find_type(type_name).empty() &&
      type.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register DDS type " + type_name);
  }
  fdds::Topic* topic = participant_->create_topic(topic_name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create DDS topic " + topic_name);
  topics_[topic_name] = topic;
  return topic;
}

std::string_view Participant::WriterName(const fdds::SampleInfo& info) const {
  const rtps::GUID_t guid = rtps::iHandle2GUID(info.publication_handle);
  return listener_->Find(guid.guidPrefix);
}

}  // namespace skein::dds
