#include "skein/dds/topics.h"

namespace skein::dds {
namespace fdds = eprosima::fastdds::dds;

namespace {

const config::TopicQos& Pick(const config::DdsSettings& s, TopicKind kind) {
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
Qos Make(Qos qos, const config::DdsSettings& s, TopicKind kind, const QosTiming& timing) {
  Apply(Pick(s, kind), &qos);
  // Data sharing would bypass the configured transports; keep every sample on the wire we chose.
  qos.data_sharing().off();
  if (IsTimed(kind, timing)) {
    qos.deadline().period = eprosima::fastrtps::Duration_t(s.deadline_factor * timing.sigma_s);
    const double life = s.lifespan_s > 0 ? s.lifespan_s : timing.t_m_s;
    if (life > 0) qos.lifespan().duration = eprosima::fastrtps::Duration_t(life);
  }
  return qos;
}

}  // namespace

fdds::DataWriterQos MakeWriterQos(const config::DdsSettings& s, TopicKind kind,
                                  const QosTiming& timing) {
  return Make(fdds::DATAWRITER_QOS_DEFAULT, s, kind, timing);
}

fdds::DataReaderQos MakeReaderQos(const config::DdsSettings& s, TopicKind kind,
                                  const QosTiming& timing) {
  return Make(fdds::DATAREADER_QOS_DEFAULT, s, kind, timing);
}

}  // namespace skein::dds
