// libFuzzer target: the QoS loader (config::ParseDdsSettings) on arbitrary text. Only ConfigError
// may escape; a loaded file must respect the documented ranges (domain id, history depths).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "skein/config/load.h"
#include "skein/config/qos.h"

namespace {

void CheckTopic(const skein::config::TopicQos& q) {
  if (q.history_depth < 1) std::abort();  // qos.h: KEEP_LAST depth >= 1
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const skein::config::DdsSettings s = skein::config::ParseDdsSettings(text, "fuzz_qos.yaml");
    if (s.domain_id < 0 || s.domain_id > skein::config::kMaxDomainId) std::abort();
    for (const auto* q :
         {&s.state, &s.link_sample, &s.link_status, &s.mission, &s.clock, &s.netem_config}) {
      CheckTopic(*q);
    }
    // qos.h: the mission topic must stay reliable and transient-local.
    if (s.mission.reliability != skein::config::TopicQos::Reliability::kReliable ||
        s.mission.durability != skein::config::TopicQos::Durability::kTransientLocal) {
      std::abort();
    }
  } catch (const skein::config::ConfigError&) {
  }
  return 0;
}
