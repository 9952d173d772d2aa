#include "skein/crtp/memory.h"

#include <algorithm>
#include <string>

#include "little_endian_impl.h"

namespace skein::crtp {
namespace {

// Layouts: firmware src/modules/src/crtp_mem.c (memSettingsProcess, memReadProcess,
// memWriteProcess); cflib cflib/crazyflie/mem/__init__.py (_ReadRequest '<BIB', _WriteRequest
// '<BI' + data, _handle_chan_read/_write '<IB' after the id, _handle_cmd_info_details).

using internal::PayloadReader;
using internal::PayloadWriter;

Packet Done(const PayloadWriter& w, std::uint8_t channel) {
  return w.ToPacket(Port::kMem, channel);
}

void CheckLength(std::size_t n, std::size_t min, std::size_t max, const char* what) {
  if (n < min || n > max) {
    throw MalformedPacket(std::string(what) + ": " + std::to_string(n) + " bytes, expected " +
                          std::to_string(min) + ".." + std::to_string(max));
  }
}

Packet EncodeRequest(const MemGetCountRequest&) {
  return Done(PayloadWriter().Put(kMemCmdGetCount), kMemInfoChannel);
}
Packet EncodeRequest(const MemGetInfoRequest& r) {
  return Done(PayloadWriter().Put(kMemCmdGetInfo).Put(r.mem_id), kMemInfoChannel);
}
Packet EncodeRequest(const MemReadRequest& r) {
  CheckLength(r.length_bytes, 0, kMemMaxReadBytes, "memory read length");
  return Done(PayloadWriter().Put(r.mem_id).Put(r.address).Put(r.length_bytes), kMemReadChannel);
}
Packet EncodeRequest(const MemWriteRequest& r) {
  CheckLength(r.data.size(), 1, kMemMaxWriteBytes, "memory write data");
  return Done(PayloadWriter().Put(r.mem_id).Put(r.address).PutBytes(r.data), kMemWriteChannel);
}

Packet EncodeReply(const MemGetCountReply& r) {
  return Done(PayloadWriter().Put(kMemCmdGetCount).Put(r.count), kMemInfoChannel);
}
Packet EncodeReply(const MemGetInfoReply& r) {
  CheckLength(r.serial.size(), kMemMinSerialBytes, kMemMaxSerialBytes, "memory serial");
  PayloadWriter w;
  w.Put(kMemCmdGetInfo).Put(r.mem_id).Put(r.type).Put(r.size_bytes).PutBytes(r.serial);
  return Done(w, kMemInfoChannel);
}
Packet EncodeReply(const MemReadReply& r) {
  if (r.status != kMemStatusOk && !r.data.empty()) {
    throw MalformedPacket("memory read reply: a failed read carries no data");
  }
  CheckLength(r.data.size(), 0, kMemMaxReadBytes, "memory read data");
  PayloadWriter w;
  w.Put(r.mem_id).Put(r.address).Put(r.status).PutBytes(r.data);
  return Done(w, kMemReadChannel);
}
Packet EncodeReply(const MemWriteReply& r) {
  return Done(PayloadWriter().Put(r.mem_id).Put(r.address).Put(r.status), kMemWriteChannel);
}

// Channel 0 starts with the command byte in both directions.
std::uint8_t InfoCommand(PayloadReader& r) {
  const auto cmd = r.Get<std::uint8_t>();
  if (cmd != kMemCmdGetCount && cmd != kMemCmdGetInfo) {
    throw MalformedPacket("memory info: unknown command " + std::to_string(cmd));
  }
  return cmd;
}

[[noreturn]] void UnknownChannel(const Packet& p) {
  throw MalformedPacket("memory: unknown channel " + std::to_string(p.channel()));
}

void ExpectMemPort(const Packet& p) {
  if (p.port() != Port::kMem) {
    throw MalformedPacket("memory: expected port 4, got port " +
                          std::to_string(static_cast<int>(p.port())));
  }
}

}  // namespace

Packet EncodeMemRequest(const MemRequest& request) {
  return std::visit([](const auto& r) { return EncodeRequest(r); }, request);
}

Packet EncodeMemReply(const MemReply& reply) {
  return std::visit([](const auto& r) { return EncodeReply(r); }, reply);
}

MemRequest DecodeMemRequest(const Packet& p) {
  ExpectMemPort(p);
  PayloadReader r(p.payload(), "memory request");
  MemRequest out;
  switch (p.channel()) {
    case kMemInfoChannel:
      if (InfoCommand(r) == kMemCmdGetCount) {
        out = MemGetCountRequest{};
      } else {
        out = MemGetInfoRequest{r.Get<std::uint8_t>()};
      }
      break;
    case kMemReadChannel: {
      MemReadRequest q;
      q.mem_id = r.Get<std::uint8_t>();
      q.address = r.Get<std::uint32_t>();
      q.length_bytes = r.Get<std::uint8_t>();
      CheckLength(q.length_bytes, 0, kMemMaxReadBytes, "memory read length");
      out = q;
      break;
    }
    case kMemWriteChannel: {
      MemWriteRequest q;
      q.mem_id = r.Get<std::uint8_t>();
      q.address = r.Get<std::uint32_t>();
      const auto data = r.Rest();
      CheckLength(data.size(), 1, kMemMaxWriteBytes, "memory write data");
      q.data.assign(data.begin(), data.end());
      out = std::move(q);
      break;
    }
    default:
      UnknownChannel(p);
  }
  r.ExpectEnd();
  return out;
}

MemReply DecodeMemReply(const Packet& p) {
  ExpectMemPort(p);
  PayloadReader r(p.payload(), "memory reply");
  MemReply out;
  switch (p.channel()) {
    case kMemInfoChannel:
      if (InfoCommand(r) == kMemCmdGetCount) {
        out = MemGetCountReply{r.Get<std::uint8_t>()};
      } else {
        MemGetInfoReply q;
        q.mem_id = r.Get<std::uint8_t>();
        q.type = r.Get<std::uint8_t>();
        q.size_bytes = r.Get<std::uint32_t>();
        const auto serial = r.Rest();
        CheckLength(serial.size(), kMemMinSerialBytes, kMemMaxSerialBytes, "memory serial");
        q.serial.assign(serial.begin(), serial.end());
        out = std::move(q);
      }
      break;
    case kMemReadChannel: {
      MemReadReply q;
      q.mem_id = r.Get<std::uint8_t>();
      q.address = r.Get<std::uint32_t>();
      q.status = r.Get<std::uint8_t>();
      const auto data = r.Rest();
      if (q.status != kMemStatusOk && !data.empty()) {
        throw MalformedPacket("memory read reply: a failed read carries no data");
      }
      q.data.assign(data.begin(), data.end());
      out = std::move(q);
      break;
    }
    case kMemWriteChannel: {
      MemWriteReply q;
      q.mem_id = r.Get<std::uint8_t>();
      q.address = r.Get<std::uint32_t>();
      q.status = r.Get<std::uint8_t>();
      out = q;
      break;
    }
    default:
      UnknownChannel(p);
  }
  r.ExpectEnd();
  return out;
}

std::vector<MemWriteRequest> SplitMemWrite(std::uint8_t mem_id, std::uint32_t address,
                                           std::span<const std::uint8_t> data) {
  std::vector<MemWriteRequest> out;
  for (std::size_t at = 0; at < data.size(); at += kMemChunkBytes) {
    const auto chunk = data.subspan(at, std::min(kMemChunkBytes, data.size() - at));
    out.push_back({mem_id, static_cast<std::uint32_t>(address + at), {chunk.begin(), chunk.end()}});
  }
  return out;
}

}  // namespace skein::crtp
