#include "skein/crtp/high_level_commander.h"

#include <string>

#include "little_endian_impl.h"

namespace skein::crtp {
namespace {

using internal::PayloadReader;
using internal::PayloadWriter;

// Layouts: firmware src/modules/src/crtp_commander_high_level.c (packed structs data_*), cflib
// cflib/crazyflie/high_level_commander.py (struct.pack format in each comment).

template <HighLevelCommandId kId>
void Put(PayloadWriter& w, const VerticalCommand<kId>& c) {  // '<BBff?f'
  w.Put(c.group_mask).Put(c.height_m).Put(c.yaw_rad).Put(c.use_current_yaw).Put(c.duration_s);
}
void Put(PayloadWriter& w, const Stop& c) { w.Put(c.group_mask); }  // '<BB'
void Put(PayloadWriter& w, const GoTo2& c) {                        // '<BBBBfffff'
  w.Put(c.group_mask).Put(c.relative).Put(c.linear).Put(c.x_m).Put(c.y_m).Put(c.z_m);
  w.Put(c.yaw_rad).Put(c.duration_s);
}
void Put(PayloadWriter& w, const StartTrajectory2& c) {  // '<BBBBBBf'
  w.Put(c.group_mask).Put(c.relative_position).Put(c.relative_yaw).Put(c.reversed);
  w.Put(c.trajectory_id).Put(c.time_scale);
}
void Put(PayloadWriter& w, const DefineTrajectory& c) {  // '<BBBBIB'
  if (c.location != TrajectoryLocation::kMemory && c.location != TrajectoryLocation::kInvalid) {
    throw MalformedPacket("DEFINE_TRAJECTORY: unknown trajectory location");
  }
  if (c.type != TrajectoryType::kPoly4d && c.type != TrajectoryType::kPoly4dCompressed) {
    throw MalformedPacket("DEFINE_TRAJECTORY: unknown trajectory type");
  }
  w.Put(c.trajectory_id).Put(c.location).Put(c.type).Put(c.offset_bytes).Put(c.num_pieces);
}

template <HighLevelCommandId kId>
VerticalCommand<kId> Get(PayloadReader& r, VerticalCommand<kId> c) {
  c.group_mask = r.Get<std::uint8_t>();
  c.height_m = r.Get<float>();
  c.yaw_rad = r.Get<float>();
  c.use_current_yaw = r.Get<bool>();
  c.duration_s = r.Get<float>();
  return c;
}
Stop Get(PayloadReader& r, Stop c) {
  c.group_mask = r.Get<std::uint8_t>();
  return c;
}
GoTo2 Get(PayloadReader& r, GoTo2 c) {
  c.group_mask = r.Get<std::uint8_t>();
  c.relative = r.Get<bool>();
  c.linear = r.Get<bool>();
  c.x_m = r.Get<float>();
  c.y_m = r.Get<float>();
  c.z_m = r.Get<float>();
  c.yaw_rad = r.Get<float>();
  c.duration_s = r.Get<float>();
  return c;
}
StartTrajectory2 Get(PayloadReader& r, StartTrajectory2 c) {
  c.group_mask = r.Get<std::uint8_t>();
  c.relative_position = r.Get<bool>();
  c.relative_yaw = r.Get<bool>();
  c.reversed = r.Get<bool>();
  c.trajectory_id = r.Get<std::uint8_t>();
  c.time_scale = r.Get<float>();
  return c;
}
DefineTrajectory Get(PayloadReader& r, DefineTrajectory c) {
  c.trajectory_id = r.Get<std::uint8_t>();
  const auto location = r.Get<std::uint8_t>();
  const auto type = r.Get<std::uint8_t>();
  if (location > static_cast<std::uint8_t>(TrajectoryLocation::kMemory)) {
    throw MalformedPacket("DEFINE_TRAJECTORY: unknown location " + std::to_string(location));
  }
  if (type > static_cast<std::uint8_t>(TrajectoryType::kPoly4dCompressed)) {
    throw MalformedPacket("DEFINE_TRAJECTORY: unknown trajectory type " + std::to_string(type));
  }
  c.location = static_cast<TrajectoryLocation>(location);
  c.type = static_cast<TrajectoryType>(type);
  c.offset_bytes = r.Get<std::uint32_t>();
  c.num_pieces = r.Get<std::uint8_t>();
  return c;
}

constexpr HighLevelCommandId IdOf(const Stop&) { return HighLevelCommandId::kStop; }
constexpr HighLevelCommandId IdOf(const GoTo2&) { return HighLevelCommandId::kGoTo2; }
constexpr HighLevelCommandId IdOf(const StartTrajectory2&) {
  return HighLevelCommandId::kStartTrajectory2;
}
constexpr HighLevelCommandId IdOf(const DefineTrajectory&) {
  return HighLevelCommandId::kDefineTrajectory;
}
template <HighLevelCommandId kId>
constexpr HighLevelCommandId IdOf(const VerticalCommand<kId>&) {
  return kId;
}

template <class Command>
HighLevelCommand DecodeBody(std::span<const std::uint8_t> body, const char* what) {
  PayloadReader r(body, what);
  Command c = Get(r, Command{});
  r.ExpectEnd();
  return c;
}

}  // namespace

Packet EncodeHighLevelCommand(const HighLevelCommand& command) {
  return std::visit(
      [](const auto& c) {
        PayloadWriter w;
        w.Put(IdOf(c));
        Put(w, c);
        return w.ToPacket(Port::kSetpointHighLevel, kHighLevelChannel);
      },
      command);
}

HighLevelCommand DecodeHighLevelCommand(const Packet& packet) {
  internal::ExpectPortChannel(packet, Port::kSetpointHighLevel, kHighLevelChannel,
                              "high-level command");
  const auto payload = packet.payload();
  if (payload.empty()) throw MalformedPacket("high-level command: empty payload (no command id)");
  const auto body = payload.subspan(1);
  switch (static_cast<HighLevelCommandId>(payload[0])) {
    case HighLevelCommandId::kStop:
      return DecodeBody<Stop>(body, "STOP");
    case HighLevelCommandId::kDefineTrajectory:
      return DecodeBody<DefineTrajectory>(body, "DEFINE_TRAJECTORY");
    case HighLevelCommandId::kTakeoff2:
      return DecodeBody<Takeoff2>(body, "TAKEOFF_2");
    case HighLevelCommandId::kLand2:
      return DecodeBody<Land2>(body, "LAND_2");
    case HighLevelCommandId::kGoTo2:
      return DecodeBody<GoTo2>(body, "GO_TO_2");
    case HighLevelCommandId::kStartTrajectory2:
      return DecodeBody<StartTrajectory2>(body, "START_TRAJECTORY_2");
  }
  throw MalformedPacket("high-level command: unknown or deprecated command id " +
                        std::to_string(payload[0]));
}

HighLevelReply MakeHighLevelReply(const Packet& request, std::uint8_t result) {
  const auto payload = request.payload();
  HighLevelReply reply;
  reply.command_id = payload.empty() ? 0 : payload[0];
  for (std::size_t i = 0; i < reply.echo.size(); ++i) {
    if (i + 1 < payload.size()) reply.echo[i] = payload[i + 1];
  }
  reply.result = result;
  return reply;
}

Packet EncodeHighLevelReply(const HighLevelReply& reply) {
  PayloadWriter w;
  w.Put(reply.command_id).PutBytes(reply.echo).Put(reply.result);
  return w.ToPacket(Port::kSetpointHighLevel, kHighLevelChannel);
}

HighLevelReply DecodeHighLevelReply(const Packet& packet) {
  internal::ExpectPortChannel(packet, Port::kSetpointHighLevel, kHighLevelChannel,
                              "high-level reply");
  PayloadReader r(packet.payload(), "high-level reply");
  HighLevelReply reply;
  reply.command_id = r.Get<std::uint8_t>();
  reply.echo[0] = r.Get<std::uint8_t>();
  reply.echo[1] = r.Get<std::uint8_t>();
  reply.result = r.Get<std::uint8_t>();
  r.ExpectEnd();
  return reply;
}

}  // namespace skein::crtp
