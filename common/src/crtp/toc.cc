#include "skein/crtp/toc.h"

#include <array>

#include "cfsim_codec_impl.h"

namespace skein::crtp {

namespace {
constexpr std::uint8_t kGroupFlag = 0x80;   // LOG_GROUP / PARAM_GROUP
constexpr std::uint8_t kGroupStart = 0x01;  // LOG_START / PARAM_START

void CheckTocPort(const Packet& packet) {
  if (packet.port() != Port::kLog && packet.port() != Port::kParam) {
    throw MalformedPacket("TOC packet on a port other than log or param");
  }
  if (packet.channel() != kTocChannel) throw MalformedPacket("TOC packet not on channel 0");
}
}  // namespace

Packet EncodeTocInfoRequest(Port port) {
  const std::array<std::uint8_t, 1> data{static_cast<std::uint8_t>(TocCommand::kInfoV2)};
  return Packet(port, kTocChannel, data);
}

Packet EncodeTocItemRequest(Port port, std::uint16_t index) {
  std::vector<std::uint8_t> data{static_cast<std::uint8_t>(TocCommand::kItemV2)};
  internal::PutU16(data, index);
  return Packet(port, kTocChannel, data);
}

TocRequest DecodeTocRequest(const Packet& packet) {
  CheckTocPort(packet);
  internal::Need(packet, 1, "TOC request");
  const auto p = packet.payload();
  TocRequest request;
  switch (p[0]) {
    case static_cast<std::uint8_t>(TocCommand::kInfoV2):
      request.command = TocCommand::kInfoV2;
      return request;
    case static_cast<std::uint8_t>(TocCommand::kItemV2):
      internal::Need(packet, 3, "TOC item request");
      request.command = TocCommand::kItemV2;
      request.index = internal::GetU16(p, 1);
      return request;
    default:
      throw MalformedPacket("unknown TOC command " + std::to_string(p[0]) +
                            " (only v2 commands 2 and 3 are spoken)");
  }
}

Packet EncodeTocInfoReply(Port port, const TocInfo& info, std::span<const std::uint8_t> extra) {
  std::vector<std::uint8_t> data{static_cast<std::uint8_t>(TocCommand::kInfoV2)};
  internal::PutU16(data, info.count);
  internal::PutU32(data, info.crc);
  data.insert(data.end(), extra.begin(), extra.end());
  return Packet(port, kTocChannel, data);
}

Packet EncodeTocItemReply(Port port, std::uint16_t index, const TocItem& item) {
  if (item.group.size() + item.name.size() + 2 > kMaxTocNameBytes) {
    throw MalformedPacket("TOC item '" + item.group + "." + item.name + "' is too long");
  }
  std::vector<std::uint8_t> data{static_cast<std::uint8_t>(TocCommand::kItemV2)};
  internal::PutU16(data, index);
  data.push_back(item.type);
  data.insert(data.end(), item.group.begin(), item.group.end());
  data.push_back(0);
  data.insert(data.end(), item.name.begin(), item.name.end());
  data.push_back(0);
  return Packet(port, kTocChannel, data);
}

Packet EncodeTocItemNotFound(Port port) {
  const std::array<std::uint8_t, 1> data{static_cast<std::uint8_t>(TocCommand::kItemV2)};
  return Packet(port, kTocChannel, data);
}

TocInfo DecodeTocInfoReply(const Packet& packet) {
  CheckTocPort(packet);
  internal::Need(packet, 7, "TOC info reply");
  const auto p = packet.payload();
  if (p[0] != static_cast<std::uint8_t>(TocCommand::kInfoV2)) {
    throw MalformedPacket("not a TOC info v2 reply");
  }
  return TocInfo{internal::GetU16(p, 1), internal::GetU32(p, 3)};
}

std::pair<std::uint16_t, TocItem> DecodeTocItemReply(const Packet& packet) {
  CheckTocPort(packet);
  internal::Need(packet, 6, "TOC item reply");
  const auto p = packet.payload();
  if (p[0] != static_cast<std::uint8_t>(TocCommand::kItemV2)) {
    throw MalformedPacket("not a TOC item v2 reply");
  }
  TocItem item;
  item.type = p[3];
  std::size_t at = 4;
  while (at < p.size() && p[at] != 0) item.group.push_back(static_cast<char>(p[at++]));
  if (at >= p.size()) throw MalformedPacket("TOC item reply: group not NUL-terminated");
  ++at;
  while (at < p.size() && p[at] != 0) item.name.push_back(static_cast<char>(p[at++]));
  if (at >= p.size()) throw MalformedPacket("TOC item reply: name not NUL-terminated");
  return {internal::GetU16(p, 1), item};
}

std::uint32_t CalcCrc32(std::span<const std::uint8_t> bytes) {
  std::uint32_t remainder = 0xFFFFFFFFu;
  for (const std::uint8_t b : bytes) {
    remainder ^= b;
    for (int bit = 0; bit < 8; ++bit) {
      remainder = (remainder & 1u) ? (remainder >> 1) ^ 0xEDB88320u : remainder >> 1;
    }
  }
  return remainder ^ 0xFFFFFFFFu;
}

std::uint32_t CalcTocCrc(std::span<const TocItem> items) {
  std::uint32_t crc = 0;
  const auto chain = [&crc](std::uint8_t type, const std::string& name) {
    std::vector<std::uint8_t> buf;
    internal::PutU32(buf, crc);
    buf.push_back(type);
    buf.insert(buf.end(), name.begin(), name.end());
    crc = CalcCrc32(buf);
  };
  for (std::size_t i = 0; i < items.size(); ++i) {
    const bool first_of_group = i == 0 || items[i - 1].group != items[i].group;
    if (first_of_group) chain(kGroupFlag | kGroupStart, items[i].group);
    chain(items[i].type, items[i].name);
    const bool last_of_group = i + 1 == items.size() || items[i + 1].group != items[i].group;
    if (last_of_group) chain(kGroupFlag, "stop_" + items[i].group);
  }
  return crc;
}

}  // namespace skein::crtp
