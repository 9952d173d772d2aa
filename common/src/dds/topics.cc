#include "skein/dds/topics.h"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace skein::dds {
namespace fdds = eprosima::fastdds::dds;

namespace {

// The TopicQos of `kind` (const or not, as `s` is).
template <class Settings>
auto& Pick(Settings& s, TopicKind kind) {
  switch (kind) {
    case TopicKind::kState:
      return s.state;
    case TopicKind::kLinkSample:
      return s.link_sample;
    case TopicKind::kLinkStatus:
      return s.link_status;
    case TopicKind::kMission:
      return s.mission;
    case TopicKind::kClock:
      return s.clock;
    case TopicKind::kNetemConfig:
    case TopicKind::kNetemChange:
      return s.netem_config;
  }
  return s.state;
}

bool IsTimed(TopicKind kind, const QosTiming& t) {
  return t.timed && (kind == TopicKind::kState || kind == TopicKind::kLinkSample);
}

template <class Qos>
void Apply(const config::TopicQos& q, Qos* qos) {
  qos->reliability().kind = q.reliability == config::TopicQos::Reliability::kReliable
                                ? fdds::RELIABLE_RELIABILITY_QOS
                                : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos->durability().kind = q.durability == config::TopicQos::Durability::kTransientLocal
                               ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                               : fdds::VOLATILE_DURABILITY_QOS;
  qos->history().kind = q.keep_all ? fdds::KEEP_ALL_HISTORY_QOS : fdds::KEEP_LAST_HISTORY_QOS;
  qos->history().depth = q.history_depth;
}

// Writer and reader take the same reliability, durability, history, DEADLINE and LIFESPAN.
// LIFESPAN is enforced by the reader's own QoS in Fast DDS 2.9, so both sides carry it.
template <class Qos>
Qos Make(Qos qos, const config::DdsSettings& settings, TopicKind kind, const QosTiming& timing) {
  config::TopicQos topic = Pick(settings, kind);
  if ((kind == TopicKind::kNetemConfig || kind == TopicKind::kNetemChange) && !topic.keep_all) {
    topic.history_depth = std::max(topic.history_depth, kNetemControlHistoryDepth);
  }
  const config::DdsSettings& s = settings;
  Apply(topic, &qos);
  const ResourceLimits limits = CalcResourceLimits(topic, KeyedCount(kind, timing));
  qos.resource_limits().max_instances = limits.max_instances;
  qos.resource_limits().max_samples_per_instance = limits.max_samples_per_instance;
  qos.resource_limits().max_samples = limits.max_samples;
  // Data sharing would bypass the configured transports; keep every sample on the wire we chose.
  qos.data_sharing().off();
  if (IsTimed(kind, timing)) {
    qos.deadline().period = eprosima::fastrtps::Duration_t(s.deadline_factor * timing.sigma_s);
    const double life = s.lifespan_s > 0 ? s.lifespan_s : timing.t_m_s;
    if (life > 0) qos.lifespan().duration = eprosima::fastrtps::Duration_t(life);
  }
  return qos;
}

// The settings with `kind`'s KEEP_LAST depth raised to kRecorderHistoryDepth.
config::DdsSettings Deepened(const config::DdsSettings& s, TopicKind kind) {
  config::DdsSettings deep = s;
  config::TopicQos& q = Pick(deep, kind);
  q.history_depth = std::max(q.history_depth, kRecorderHistoryDepth);
  return deep;
}

}  // namespace

std::string StateTopic(int agent_id) { return kStateTopicPrefix + std::to_string(agent_id); }

int KeyedCount(TopicKind kind, const QosTiming& t) {
  switch (kind) {
    case TopicKind::kLinkSample:
      return t.channels;
    default:
      return 1;
  }
}

ResourceLimits CalcResourceLimits(const config::TopicQos& q, int keyed_count) {
  constexpr int kKeepAllPerInstance = 400;
  ResourceLimits r;
  r.max_samples_per_instance = q.keep_all ? kKeepAllPerInstance : q.history_depth;
  if (keyed_count <= 0) return r;  // instances and samples unlimited
  const std::int64_t instances = 2 * static_cast<std::int64_t>(keyed_count) + 8;
  const std::int64_t samples = instances * r.max_samples_per_instance;
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  r.max_instances = static_cast<int>(std::min(instances, kMax));
  r.max_samples = static_cast<int>(std::min(samples, kMax));
  return r;
}

QosTiming MakeQosTiming(const core::SwarmSpec& spec, bool timed) {
  QosTiming t;
  t.sigma_s = spec.sigma_s;
  t.t_m_s = spec.delays.t_m_s;
  t.timed = timed;
  t.agents = spec.num_agents;
  t.channels = spec.num_agents * (spec.num_agents - 1);
  return t;
}

fdds::DataWriterQos MakeWriterQos(const config::DdsSettings& s, TopicKind kind,
                                  const QosTiming& timing) {
  // The recorder takes states and link status on its own thread and may fall behind; a KEEP_LAST
  // writer discards what it has not yet delivered once its depth is exceeded, and a fast lockstep
  // run's recording had gaps (84 of 12000 states). The writer keeps as much as the recorder does.
  const bool recorded = kind == TopicKind::kState || kind == TopicKind::kLinkStatus;
  fdds::DataWriterQos qos =
      Make(fdds::DATAWRITER_QOS_DEFAULT, recorded ? Deepened(s, kind) : s, kind, timing);
  if (kind == TopicKind::kLinkSample) {
    // Writer-side filtering of the agents' ContentFilteredTopics happens for at most this many
    // readers (Fast DDS's default is 32); beyond it every sample goes to every reader.
    qos.writer_resource_limits().reader_filters_allocation.maximum =
        timing.agents > 0 ? static_cast<std::size_t>(timing.agents) + 8
                          : std::numeric_limits<std::size_t>::max();
  }
  return qos;
}

fdds::DataReaderQos MakeReaderQos(const config::DdsSettings& s, TopicKind kind,
                                  const QosTiming& timing) {
  return Make(fdds::DATAREADER_QOS_DEFAULT, s, kind, timing);
}

fdds::DataReaderQos MakeRecorderQos(const config::DdsSettings& s, TopicKind kind,
                                    const QosTiming& timing) {
  const config::DdsSettings deep = Deepened(s, kind);
  QosTiming untimed = timing;
  untimed.timed = false;
  return Make(fdds::DATAREADER_QOS_DEFAULT, deep, kind, untimed);
}

}  // namespace skein::dds
