#pragma once
/// @file
/// A Fast DDS participant built from DdsSettings (transports, discovery, lease), owning its
/// publisher, subscriber and topics, and knowing which process wrote each sample.

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "skein/config/qos.h"

namespace skein::dds {

/// Participant names identify processes: "skein_agent_<id>", "skein_netem", "skein_ground".
std::string AgentParticipantName(int agent_id);
constexpr const char* kNetemParticipantName = "skein_netem";
constexpr const char* kGroundParticipantName = "skein_ground";

/// RAII: the constructor creates everything or throws std::runtime_error; the destructor deletes
/// all contained entities. Registers the generated type objects before creating the participant
/// (required for ContentFilteredTopic). Not copyable.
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

  /// The topic `topic_name` of `type` (registered on first use), created once and cached.
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& topic_name,
                                          eprosima::fastdds::dds::TypeSupport type);

  /// The participant name of the process whose writer sent a sample, from discovery; empty if that
  /// participant has not been discovered (which a reader treats as an unknown writer).
  std::string WriterName(const eprosima::fastdds::dds::SampleInfo& info) const;

 private:
  class Listener;

  config::DdsSettings settings_;
  std::string name_;
  std::unique_ptr<Listener> listener_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace skein::dds
