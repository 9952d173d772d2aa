#pragma once
/// @file
/// The table of contents (TOC) protocol that the log (port 5) and param (port 2) subsystems share,
/// version 2 (up to 65535 entries): info and item requests, their replies, and the TOC CRC.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// TOC channel on the log and param ports (cflib toc.py TOC_CHANNEL).
inline constexpr std::uint8_t kTocChannel = 0;

/// TOC commands (cflib toc.py; firmware log.c / param_logic.c CMD_GET_ITEM_V2, CMD_GET_INFO_V2).
/// Only v2 is spoken: cflib uses it for protocol version >= 4.
enum class TocCommand : std::uint8_t {
  kItemV2 = 2,  ///< `[2][u16 index]` -> `[2][u16 index][type][group\0][name\0]`
  kInfoV2 = 3,  ///< `[3]` -> `[3][u16 count][u32 crc]` (log: then u8 max blocks, u8 max ops)
};

/// One TOC variable: the type byte exactly as the TOC item carries it (log: LogType; param:
/// ParamType | flags), its group and name. group.size() + name.size() + 2 <= 26 (firmware limit).
struct TocItem {
  std::uint8_t type = 0;
  std::string group;
  std::string name;
  friend bool operator==(const TocItem&, const TocItem&) = default;
};

/// A client's TOC request.
struct TocRequest {
  TocCommand command = TocCommand::kInfoV2;
  std::uint16_t index = 0;  ///< kItemV2 only
};

/// The info reply. `max_blocks`/`max_ops` are only on the log port (firmware log.c sends
/// LOG_MAX_BLOCKS = 16, LOG_MAX_OPS = 128 after the CRC; param_logic.c sends 7 bytes).
struct TocInfo {
  std::uint16_t count = 0;
  std::uint32_t crc = 0;
};

/// Longest group + name accepted: group.size() + name.size() + 2 <= kMaxTocNameBytes (log.c).
inline constexpr std::size_t kMaxTocNameBytes = 26;

// --- client -> Crazyflie --------------------------------------------------------------------
Packet EncodeTocInfoRequest(Port port);
Packet EncodeTocItemRequest(Port port, std::uint16_t index);
/// @throws MalformedPacket if not on the TOC channel, empty, an unknown command, or a truncated
/// item request.
TocRequest DecodeTocRequest(const Packet& packet);

// --- Crazyflie -> client --------------------------------------------------------------------
/// `[3][u16 count][u32 crc]` plus `extra` (the log port's max blocks and max ops).
Packet EncodeTocInfoReply(Port port, const TocInfo& info, std::span<const std::uint8_t> extra = {});
/// `[2][u16 index][type][group\0][name\0]`.
/// @throws MalformedPacket if the names do not fit (kMaxTocNameBytes).
Packet EncodeTocItemReply(Port port, std::uint16_t index, const TocItem& item);
/// `[2]` alone: the index is out of range (log.c, param_logic.c).
Packet EncodeTocItemNotFound(Port port);
/// @throws MalformedPacket on a short or mismatched reply.
TocInfo DecodeTocInfoReply(const Packet& packet);
/// @returns the index and the item. @throws MalformedPacket on a short reply or missing NULs.
std::pair<std::uint16_t, TocItem> DecodeTocItemReply(const Packet& packet);

/// The TOC CRC as the firmware computes it at boot (log.c logInit, param_logic.c paramInit): over
/// the firmware's table, where each group is a start marker (type 0x80 | 1, the group's name), its
/// variables, and a stop marker (type 0x80, name "stop_<group>"), the CRC is chained:
/// crc_0 = 0, crc_k = CRC-32(le32(crc_{k-1}) || type_k || name_k), CRC-32 being the reflected
/// 0xEDB88320 one with init and final xor 0xFFFFFFFF (firmware crc32.c, the same as zlib's).
/// Consecutive items with the same group form one group. Depends only on the items, so an unchanged
/// TOC keeps its CRC (cflib caches TOCs by CRC).
std::uint32_t CalcTocCrc(std::span<const TocItem> items);

/// CRC-32 (zlib/IEEE 802.3) of `bytes` (firmware crc32CalculateBuffer).
std::uint32_t CalcCrc32(std::span<const std::uint8_t> bytes);

}  // namespace skein::crtp
