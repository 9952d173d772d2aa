#pragma once
/// @file
/// Topic names and the QoS of every skein topic, built from DdsSettings and the swarm's sigma and
/// t_m. The only place QoS values are decided.

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "skein/config/qos.h"

namespace skein::dds {

constexpr const char* kStateTopic = "skein/state";
constexpr const char* kLinkSampleTopic = "skein/link_sample";
constexpr const char* kLinkStatusTopic = "skein/link_status";
constexpr const char* kMissionTopic = "skein/mission";
constexpr const char* kClockTopic = "skein/clock";
constexpr const char* kNetemConfigTopic = "skein/netem_config";

/// The topics whose QoS the settings describe.
enum class TopicKind { kState, kLinkSample, kLinkStatus, kMission, kClock, kNetemConfig };

/// Timing inputs of the QoS: DEADLINE = deadline_factor * sigma and LIFESPAN = t_m on the state
/// and link-sample topics when `timed` (realtime mode). In lockstep the step is logical time, so
/// neither is set (a slow step must not drop or expire a sample).
struct QosTiming {
  double sigma_s = 0.2;
  double t_m_s = 0.4;
  bool timed = true;
};

eprosima::fastdds::dds::DataWriterQos MakeWriterQos(const config::DdsSettings& s, TopicKind kind,
                                                    const QosTiming& timing);
eprosima::fastdds::dds::DataReaderQos MakeReaderQos(const config::DdsSettings& s, TopicKind kind,
                                                    const QosTiming& timing);

}  // namespace skein::dds
