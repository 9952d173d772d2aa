// libFuzzer target: every wire type of idl/skein.idl. The first input byte picks the type, the
// rest is a serialised payload (encapsulation header included) given to the generated
// <Type>PubSubType::deserialize through a SerializedPayload_t, as a DataReader does on a received
// sample. When it succeeds, the sample goes through skein::dds::FromMsg (ApplyMission for a
// mission) as the nodes do, and is serialised again: a second deserialise/serialise must give the
// same bytes.
//
// It found that the generated deserialize() let Fast CDR's BadParamException (a bad encapsulation
// kind, a bool byte other than 0/1) escape into the reader's take(); cmake/patch_pubsubtypes.cmake
// fixes the generated code, and any escape is now a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastcdr/exceptions/BadParamException.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "skein.h"
#include "skein/config/load.h"
#include "skein/dds/convert.h"
#include "skeinPubSubTypes.h"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;
namespace msg = skein::msg;

void Require(bool ok) {
  if (!ok) std::abort();
}

// A spec the mission is applied to: 4 agents, as a node would hold after loading its scenario.
const skein::core::SwarmSpec& BaseSpec() {
  static const skein::core::SwarmSpec spec = skein::config::ParseSwarmSpec(
      "num_agents: 4\nsigma: 0.1\ntopology: {kind: ring}\nsteps: 100\n", "fuzz_base.yaml");
  return spec;
}

void Convert(const msg::Vec3& m) { (void)skein::dds::FromMsg(m); }
void Convert(const msg::AgentState& m) { (void)skein::dds::FromMsg(m); }
void Convert(const msg::LinkSample& m) { (void)skein::dds::FromMsg(m); }
void Convert(const msg::LinkState&) {}  // only inside LinkStatus
void Convert(const msg::LinkStatus& m) {
  const skein::dds::LinkStatusReport r = skein::dds::FromMsg(m);
  Require(r.links.size() == m.links().size());
}
void Convert(const msg::Trajectory&) {}  // only inside Mission
void Convert(const msg::Mission& m) {
  skein::core::SwarmSpec spec = BaseSpec();
  try {
    (void)skein::dds::ApplyMission(m, &spec);
  } catch (const std::invalid_argument&) {
    // A mission that does not fit the spec (documented).
  }
}
void Convert(const msg::ClockTick& m) { (void)skein::dds::FromMsg(m); }
void Convert(const msg::NetemChange& m) {
  try {
    (void)skein::dds::FromMsg(m);
  } catch (const std::invalid_argument&) {
    // An odd flattened link list or an id < 1 (documented).
  }
}
void Convert(const msg::NetemConfig& m) {
  try {
    (void)skein::dds::FromMsg(m);
  } catch (const std::invalid_argument&) {
    // As for NetemChange, for the running link list (documented).
  }
}

std::vector<std::uint8_t> Serialize(eprosima::fastdds::dds::TopicDataType& type, void* sample) {
  const std::uint32_t size = type.getSerializedSizeProvider(sample)();
  SerializedPayload_t out(size);
  Require(type.serialize(sample, &out));
  Require(out.length <= size);
  return {out.data, out.data + out.length};
}

// Returns false when the bytes are rejected. Nothing may escape: a throwing deserialize() ends a
// reading process inside Fast DDS's take() (fixed by cmake/patch_pubsubtypes.cmake).
template <class PubSub, class Msg>
bool Deserialize(PubSub& type, const std::uint8_t* data, std::size_t size, Msg* sample) {
  SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  return type.deserialize(&payload, sample);
}

template <class PubSub, class Msg>
void Fuzz(const std::uint8_t* data, std::size_t size) {
  PubSub type;
  Msg sample;
  if (!Deserialize(type, data, size, &sample)) return;
  Convert(sample);
  // Round trip: what we serialise must read back and serialise to the same bytes.
  const std::vector<std::uint8_t> first = Serialize(type, &sample);
  Msg again;
  Require(Deserialize(type, first.data(), first.size(), &again));
  Require(Serialize(type, &again) == first);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t* body = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 10) {
    case 0:
      Fuzz<msg::Vec3PubSubType, msg::Vec3>(body, n);
      break;
    case 1:
      Fuzz<msg::AgentStatePubSubType, msg::AgentState>(body, n);
      break;
    case 2:
      Fuzz<msg::LinkSamplePubSubType, msg::LinkSample>(body, n);
      break;
    case 3:
      Fuzz<msg::LinkStatePubSubType, msg::LinkState>(body, n);
      break;
    case 4:
      Fuzz<msg::LinkStatusPubSubType, msg::LinkStatus>(body, n);
      break;
    case 5:
      Fuzz<msg::TrajectoryPubSubType, msg::Trajectory>(body, n);
      break;
    case 6:
      Fuzz<msg::MissionPubSubType, msg::Mission>(body, n);
      break;
    case 7:
      Fuzz<msg::ClockTickPubSubType, msg::ClockTick>(body, n);
      break;
    case 8:
      Fuzz<msg::NetemConfigPubSubType, msg::NetemConfig>(body, n);
      break;
    case 9:
      Fuzz<msg::NetemChangePubSubType, msg::NetemChange>(body, n);
      break;
  }
  return 0;
}
