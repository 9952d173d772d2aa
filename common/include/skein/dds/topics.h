#pragma once
/// @file
/// Topic names and the QoS of every skein topic, built from DdsSettings and the swarm's sigma and
/// t_m. The only place QoS values are decided.

#include <string>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "skein/config/qos.h"
#include "skein/core/swarm_spec.h"

namespace skein::dds {

/// Agent i's states are on topic "skein/state/<i>" (StateTopic), one topic per agent, so that
/// Access-Permissions can grant each topic to that agent's certificate alone: a sample with agent
/// i's key from any other writer is refused at matching, before it can take a place in a reader's
/// history (a KEEP_LAST queue per key, which a flood under i's key would otherwise overwrite).
constexpr const char* kStateTopicPrefix = "skein/state/";
std::string StateTopic(int agent_id);
constexpr const char* kLinkSampleTopic = "skein/link_sample";
constexpr const char* kLinkStatusTopic = "skein/link_status";
constexpr const char* kMissionTopic = "skein/mission";
constexpr const char* kClockTopic = "skein/clock";
/// netem's answers and running configuration (only netem publishes).
constexpr const char* kNetemConfigTopic = "skein/netem_config";
/// Change requests to netem (skein_ground, skein_netem_ctl).
constexpr const char* kNetemChangeTopic = "skein/netem_change";

/// The topics whose QoS the settings describe. kNetemChange takes the settings' netem_config QoS
/// (reliable, durable): a request and its answer travel alike.
enum class TopicKind {
  kState,
  kLinkSample,
  kLinkStatus,
  kMission,
  kClock,
  kNetemConfig,
  kNetemChange
};

/// KEEP_LAST depth of the netem control topics at least (skein/netem_change, skein/netem_config):
/// with a depth of 1, netem's answers to requests that arrive together overwrote each other before
/// their requesters read them.
inline constexpr int kNetemControlHistoryDepth = 32;

/// The swarm-dependent inputs of the QoS.
/// Timing: DEADLINE = deadline_factor * sigma and LIFESPAN = t_m on the state and link-sample
/// topics when `timed` (realtime mode). In lockstep the step is logical time, so neither is set (a
/// slow step must not drop or expire a sample).
/// Size: the link-sample topic's RESOURCE_LIMITS are sized from the number of directed channels
/// (keyed by src and dst; 0 means not known, and then the instances are unlimited); each agent's
/// state topic holds one key. `agents` sizes netem's writer-side filtering.
struct QosTiming {
  double sigma_s = 0.2;
  double t_m_s = 0.4;
  bool timed = true;
  int agents = 0;
  int channels = 0;
};

/// RESOURCE_LIMITS of one topic. Fast DDS 2.9's defaults cap a keyed topic at 10 instances, so an
/// 11th agent's samples were refused without a word. A keyed topic gets 2 * count + 8 instances:
/// every real one, with room to spare for samples with unknown keys, which the processes reject
/// only after DDS has stored them. KEEP_LAST(depth) keeps depth samples per instance; KEEP_ALL
/// keeps up to 400 (Fast DDS's default). max_samples = instances * per-instance (0: unlimited).
struct ResourceLimits {
  int max_instances = 0;
  int max_samples_per_instance = 0;
  int max_samples = 0;
};
ResourceLimits CalcResourceLimits(const config::TopicQos& q, int keyed_count);

/// The inputs for a swarm: its sigma and t_m, N agents, and N (N - 1) channels, every directed
/// pair, since netem's link list can grow at run time beyond the base graph.
QosTiming MakeQosTiming(const core::SwarmSpec& spec, bool timed);

/// The keyed-instance count of a topic for the given swarm size (1 for the unkeyed topics).
int KeyedCount(TopicKind kind, const QosTiming& t);

/// The writers of recorded topics (states, link status) keep at least kRecorderHistoryDepth
/// samples (KEEP_LAST), so a recorder that falls behind still gets every sample.
eprosima::fastdds::dds::DataWriterQos MakeWriterQos(const config::DdsSettings& s, TopicKind kind,
                                                    const QosTiming& timing);
eprosima::fastdds::dds::DataReaderQos MakeReaderQos(const config::DdsSettings& s, TopicKind kind,
                                                    const QosTiming& timing);

/// KEEP_LAST depth of a recorder's readers at least: the ground station takes its samples on its
/// own thread, and a KEEP_LAST history overwrites what it has not taken yet. 1024 steps is about
/// one second of a lockstep swarm and 20 s at 50 Hz.
inline constexpr int kRecorderHistoryDepth = 1024;
/// A reader that records rather than controls: untimed (no DEADLINE, and no LIFESPAN, which would
/// drop a late state before it is recorded; it still matches timed writers) and with a history of
/// at least kRecorderHistoryDepth per instance.
eprosima::fastdds::dds::DataReaderQos MakeRecorderQos(const config::DdsSettings& s, TopicKind kind,
                                                      const QosTiming& timing);

}  // namespace skein::dds
