#pragma once
/// @file
/// Memory port packets (CRTP port 4): finding the memories, reading and writing them. Both sides:
/// a client encodes requests and decodes replies; a simulated Crazyflie does the reverse.

#include <cstddef>
#include <cstdint>
#include <span>
#include <variant>
#include <vector>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// Channels (firmware src/modules/src/crtp_mem.c: MEM_SETTINGS_CH, MEM_READ_CH, MEM_WRITE_CH;
/// cflib cflib/crazyflie/mem/__init__.py: CHAN_INFO, CHAN_READ, CHAN_WRITE).
inline constexpr std::uint8_t kMemInfoChannel = 0;
inline constexpr std::uint8_t kMemReadChannel = 1;
inline constexpr std::uint8_t kMemWriteChannel = 2;

/// Info commands, first payload byte on channel 0 (crtp_mem.c MEM_CMD_GET_NBR, MEM_CMD_GET_INFO).
inline constexpr std::uint8_t kMemCmdGetCount = 1;
inline constexpr std::uint8_t kMemCmdGetInfo = 2;

/// Memory type of the high-level commander's trajectory memory (firmware mem.h MEM_TYPE_TRAJ;
/// cflib memory_element.py TYPE_TRAJ).
inline constexpr std::uint8_t kMemTypeTrajectory = 0x12;
/// Size of the trajectory memory (firmware crtp_commander_high_level.c TRAJECTORY_MEMORY_SIZE).
inline constexpr std::uint32_t kTrajectoryMemoryBytes = 4096;
/// Data bytes per read or write packet as cflib sends them (_ReadRequest/_WriteRequest
/// MAX_DATA_LENGTH = 24).
inline constexpr std::size_t kMemChunkBytes = 24;
/// Most data bytes one packet can carry: a write has 5 header bytes, a read reply 6.
inline constexpr std::size_t kMemMaxWriteBytes = kMaxPayloadBytes - 5;
inline constexpr std::size_t kMemMaxReadBytes = kMaxPayloadBytes - 6;

/// Status byte of read and write replies (crtp_mem.c: STATUS_OK, else EIO).
inline constexpr std::uint8_t kMemStatusOk = 0;
inline constexpr std::uint8_t kMemStatusIoError = 5;

/// Serial bytes in an info reply: the firmware pads to at least 8 (cflib reads 8) and sends at
/// most MEMORY_SERIAL_LENGTH = 12 (firmware mem.h).
inline constexpr std::size_t kMemMinSerialBytes = 8;
inline constexpr std::size_t kMemMaxSerialBytes = 12;

// --- Requests (client -> Crazyflie) -----------------------------------------------------------

/// `[1]` on channel 0.
struct MemGetCountRequest {
  friend bool operator==(const MemGetCountRequest&, const MemGetCountRequest&) = default;
};
/// `[2][mem_id]` on channel 0.
struct MemGetInfoRequest {
  std::uint8_t mem_id = 0;
  friend bool operator==(const MemGetInfoRequest&, const MemGetInfoRequest&) = default;
};
/// `[mem_id][u32 address][u8 length]` on channel 1 (cflib '<BIB').
struct MemReadRequest {
  std::uint8_t mem_id = 0;
  std::uint32_t address = 0;
  std::uint8_t length_bytes = 0;  ///< at most kMemMaxReadBytes
  friend bool operator==(const MemReadRequest&, const MemReadRequest&) = default;
};
/// `[mem_id][u32 address][data]` on channel 2 (cflib '<BI' then the bytes).
struct MemWriteRequest {
  std::uint8_t mem_id = 0;
  std::uint32_t address = 0;
  std::vector<std::uint8_t> data;  ///< 1..kMemMaxWriteBytes
  friend bool operator==(const MemWriteRequest&, const MemWriteRequest&) = default;
};
using MemRequest =
    std::variant<MemGetCountRequest, MemGetInfoRequest, MemReadRequest, MemWriteRequest>;

// --- Replies (Crazyflie -> client) ------------------------------------------------------------

/// `[1][count]` on channel 0 (crtp_mem.c createNbrResponse).
struct MemGetCountReply {
  std::uint8_t count = 0;
  friend bool operator==(const MemGetCountReply&, const MemGetCountReply&) = default;
};
/// `[2][mem_id][type][u32 size][serial]` on channel 0 (crtp_mem.c createInfoResponse).
struct MemGetInfoReply {
  std::uint8_t mem_id = 0;
  std::uint8_t type = 0;  ///< e.g. kMemTypeTrajectory
  std::uint32_t size_bytes = 0;
  std::vector<std::uint8_t> serial = std::vector<std::uint8_t>(kMemMinSerialBytes);  ///< 8..12
  friend bool operator==(const MemGetInfoReply&, const MemGetInfoReply&) = default;
};
/// `[mem_id][u32 address][status][data]` on channel 1: the status replaces the request's length
/// byte, and data follows only on success (crtp_mem.c memReadProcess).
struct MemReadReply {
  std::uint8_t mem_id = 0;
  std::uint32_t address = 0;
  std::uint8_t status = kMemStatusOk;
  std::vector<std::uint8_t> data;  ///< empty unless status == kMemStatusOk
  friend bool operator==(const MemReadReply&, const MemReadReply&) = default;
};
/// `[mem_id][u32 address][status]` on channel 2 (crtp_mem.c memWriteProcess).
struct MemWriteReply {
  std::uint8_t mem_id = 0;
  std::uint32_t address = 0;
  std::uint8_t status = kMemStatusOk;
  friend bool operator==(const MemWriteReply&, const MemWriteReply&) = default;
};
using MemReply = std::variant<MemGetCountReply, MemGetInfoReply, MemReadReply, MemWriteReply>;

/// @throws MalformedPacket if a field does not fit (read length, write data or serial size).
Packet EncodeMemRequest(const MemRequest& request);
/// @throws MalformedPacket on another port, an unknown channel or info command, or a wrong length.
MemRequest DecodeMemRequest(const Packet& packet);
/// @throws MalformedPacket if a field does not fit, or a failed read carries data.
Packet EncodeMemReply(const MemReply& reply);
/// @throws MalformedPacket on another port, an unknown channel or info command, or a wrong length.
MemReply DecodeMemReply(const Packet& packet);

/// `data` as the write requests cflib sends: kMemChunkBytes at a time from `address` up.
std::vector<MemWriteRequest> SplitMemWrite(std::uint8_t mem_id, std::uint32_t address,
                                           std::span<const std::uint8_t> data);

}  // namespace skein::crtp
