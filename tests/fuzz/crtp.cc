// libFuzzer target: every decoder of bytes that come from a Crazyflie or a client (skein/crtp):
// Packet::FromWire, the high-level commander commands and replies, memory, generic commander,
// localization, TOC, log, param, link service and version, poly4d memory, the compressed
// quaternion, and `skein-crtp decode` (hex text -> DescribePacket). Only MalformedPacket (and the
// documented std::invalid_argument of CompressQuaternion) may escape; decoded integer-only
// messages must re-encode to what decodes to the same value.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/tools/crtp_command.h"
#include "skein/crtp/generic_commander.h"
#include "skein/crtp/high_level_commander.h"
#include "skein/crtp/link_service.h"
#include "skein/crtp/localization.h"
#include "skein/crtp/log_protocol.h"
#include "skein/crtp/memory.h"
#include "skein/crtp/packet.h"
#include "skein/crtp/param_protocol.h"
#include "skein/crtp/poly4d.h"
#include "skein/crtp/toc.h"

namespace {

namespace crtp = skein::crtp;

void Require(bool ok) {
  if (!ok) std::abort();
}

// Runs one decoder; MalformedPacket is its documented rejection.
template <class F>
void Try(F&& f) {
  try {
    f();
  } catch (const crtp::MalformedPacket&) {
  }
}

void DecodeAll(const crtp::Packet& p, std::uint8_t selector) {
  // The wire form round-trips (link bits included).
  const std::vector<std::uint8_t> wire = p.ToWire();
  const crtp::Packet back = crtp::Packet::FromWire(wire);
  Require(back == p && back.header() == p.header());
  std::vector<std::uint8_t> buf(crtp::kMaxPacketBytes);
  Require(p.WriteTo(buf) == wire.size());

  Try([&] { (void)skein::tools::DescribePacket(p, true); });
  Try([&] { (void)skein::tools::DescribePacket(p, false); });
  Try([&] { (void)crtp::DecodeHighLevelCommand(p); });
  Try([&] {
    const crtp::HighLevelReply r = crtp::DecodeHighLevelReply(p);
    Require(crtp::DecodeHighLevelReply(crtp::EncodeHighLevelReply(r)) == r);
  });
  Try([&] {
    const crtp::MemRequest r = crtp::DecodeMemRequest(p);
    Require(crtp::DecodeMemRequest(crtp::EncodeMemRequest(r)) == r);
  });
  Try([&] {
    const crtp::MemReply r = crtp::DecodeMemReply(p);
    Require(crtp::DecodeMemReply(crtp::EncodeMemReply(r)) == r);
  });
  Try([&] { (void)crtp::DecodeGenericCommand(p); });
  Try([&] { (void)crtp::DecodeLocalization(p); });
  Try([&] { (void)crtp::DecodeTocRequest(p); });
  Try([&] { (void)crtp::DecodeTocInfoReply(p); });
  Try([&] {
    const auto [index, item] = crtp::DecodeTocItemReply(p);
    (void)index;
    Require(item.group.find('\0') == std::string::npos);
    Require(item.name.find('\0') == std::string::npos);
  });
  Try([&] { (void)crtp::DecodeLogControlRequest(p); });
  Try([&] { (void)crtp::DecodeLogControlReply(p); });
  Try([&] { (void)crtp::DecodeLogData(p); });
  Try([&] { (void)crtp::DecodeParamReadRequest(p); });
  Try([&] { (void)crtp::DecodeParamWriteRequest(p); });
  Try([&] { (void)crtp::DecodeParamReadReply(p); });
  Try([&] { (void)crtp::DecodeParamWriteReply(p); });
  (void)crtp::DecodeVersionRequest(p);
  (void)crtp::IsCrazyflieSourceReply(p);
  Try([&] { (void)crtp::DecodeProtocolVersionReply(p); });

  // Typed values at an arbitrary offset, with the type id taken from the selector.
  const std::span<const std::uint8_t> payload = p.payload();
  const auto type_id = static_cast<std::uint8_t>(selector & 0x0F);
  if (crtp::IsLogType(type_id)) {
    Try([&] {
      (void)crtp::ReadLogValue(static_cast<crtp::LogType>(type_id), payload,
                               static_cast<std::size_t>(selector >> 4));
    });
  }
  if (crtp::IsParamType(selector)) {
    Try([&] { (void)crtp::DecodeParamValue(static_cast<crtp::ParamType>(selector), payload); });
  }
}

void DecodeBytes(std::span<const std::uint8_t> bytes) {
  // Poly4d pieces read back from trajectory memory.
  Try([&] {
    const std::vector<crtp::Poly4dPiece> pieces = crtp::DeserializePoly4d(bytes);
    if (bytes.size() <= crtp::kTrajectoryMemoryBytes) {
      const std::vector<std::uint8_t> again = crtp::SerializePoly4d(pieces);
      // (memcmp of zero bytes may be handed null pointers, which it must not be.)
      Require(again.size() == bytes.size() &&
              (bytes.empty() || std::memcmp(again.data(), bytes.data(), bytes.size()) == 0));
    }
  });
  if (bytes.size() >= 4) {
    std::uint32_t packed = 0;
    std::memcpy(&packed, bytes.data(), 4);
    const crtp::Quaternion q = crtp::DecompressQuaternion(packed);
    try {
      (void)crtp::CompressQuaternion(q);
    } catch (const std::invalid_argument&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t selector = data[0];
  const std::span<const std::uint8_t> rest(data + 1, size - 1);
  if (selector & 0x80) {
    // `skein-crtp decode HEX [--from-crazyflie]`: hex text through the command's own path.
    skein::tools::CrtpOptions o;
    o.decode = true;
    o.from_crazyflie = (selector & 0x40) != 0;
    o.hex.assign(reinterpret_cast<const char*>(rest.data()), rest.size());
    std::ostringstream out;
    Try([&] { Require(skein::tools::RunCrtp(o, out) == 0); });
    return 0;
  }
  DecodeBytes(rest);
  crtp::Packet packet;
  try {
    packet = crtp::Packet::FromWire(rest);
  } catch (const crtp::MalformedPacket&) {
    Require(rest.empty() || rest.size() > crtp::kMaxPacketBytes);
    return 0;
  }
  DecodeAll(packet, selector);
  return 0;
}
