#include "skein/crtp/generic_commander.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "little_endian_impl.h"

namespace skein::crtp {
namespace {

// Layouts: firmware src/modules/src/crtp_commander_generic.c (positionPacket_s,
// fullStatePacket_s, stopDecoder) and crtp_commander.c (notifySetpointsStopPacket); cflib
// cflib/crazyflie/commander.py (format strings next to each encoder).

using internal::PayloadReader;
using internal::PayloadWriter;

constexpr std::uint32_t kMagMask = (1u << 9) - 1;  // 9 magnitude bits per component
constexpr double kSqrt1_2 = 0.70710678118654752440;

Packet Encode(const StopSetpoint&) {  // '<B'
  return PayloadWriter()
      .Put(SetpointType::kStop)
      .ToPacket(Port::kCommanderGeneric, kGenericSetpointChannel);
}
Packet Encode(const PositionSetpoint& s) {  // '<Bffff'
  PayloadWriter w;
  w.Put(SetpointType::kPosition).Put(s.x_m).Put(s.y_m).Put(s.z_m).Put(s.yaw_deg);
  return w.ToPacket(Port::kCommanderGeneric, kGenericSetpointChannel);
}
Packet Encode(const FullStateSetpoint& s) {  // '<BhhhhhhhhhIhhh'
  PayloadWriter w;
  w.Put(SetpointType::kFullState);
  internal::PutThousandths3(w, s.p_m, "full-state position (m)");
  internal::PutThousandths3(w, s.v_m_s, "full-state velocity (m/s)");
  internal::PutThousandths3(w, s.a_m_s2, "full-state acceleration (m/s^2)");
  try {
    w.Put(CompressQuaternion(s.attitude));
  } catch (const std::invalid_argument& e) {
    throw MalformedPacket(std::string("full-state setpoint: ") + e.what());
  }
  internal::PutThousandths3(w, s.rate_rad_s, "full-state body rate (rad/s)");
  return w.ToPacket(Port::kCommanderGeneric, kGenericSetpointChannel);
}
Packet Encode(const NotifySetpointsStop& s) {  // '<BI'
  PayloadWriter w;
  w.Put(kMetaNotifySetpointsStop).Put(s.remain_valid_ms);
  return w.ToPacket(Port::kCommanderGeneric, kGenericMetaChannel);
}

GenericCommand DecodeSetpoint(PayloadReader& r) {
  const auto type = r.Get<std::uint8_t>();
  switch (static_cast<SetpointType>(type)) {
    case SetpointType::kStop:
      return StopSetpoint{};
    case SetpointType::kPosition: {
      PositionSetpoint s;
      s.x_m = r.Get<float>();
      s.y_m = r.Get<float>();
      s.z_m = r.Get<float>();
      s.yaw_deg = r.Get<float>();
      return s;
    }
    case SetpointType::kFullState: {
      FullStateSetpoint s;
      s.p_m = internal::GetThousandths3(r);
      s.v_m_s = internal::GetThousandths3(r);
      s.a_m_s2 = internal::GetThousandths3(r);
      s.attitude = DecompressQuaternion(r.Get<std::uint32_t>());
      s.rate_rad_s = internal::GetThousandths3(r);
      return s;
    }
  }
  throw MalformedPacket("generic setpoint: unsupported type " + std::to_string(type));
}

}  // namespace

std::uint32_t CompressQuaternion(const Quaternion& q) {
  const std::array<double, 4> raw = {q.x, q.y, q.z, q.w};
  double norm2 = 0.0;
  for (const double c : raw) norm2 += c * c;
  const double norm = std::sqrt(norm2);
  if (!std::isfinite(norm) || norm == 0.0) {
    throw std::invalid_argument("quaternion must be finite and non-zero to compress");
  }
  std::array<double, 4> n{};
  for (std::size_t i = 0; i < 4; ++i) n[i] = raw[i] / norm;

  std::uint32_t largest = 0;  // the first index wins a tie, as in quatcompress.h
  for (std::uint32_t i = 1; i < 4; ++i) {
    if (std::fabs(n[i]) > std::fabs(n[largest])) largest = i;
  }
  const bool negate = n[largest] < 0;
  std::uint32_t packed = largest;
  for (std::uint32_t i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const std::uint32_t negbit = (n[i] < 0) != negate ? 1u : 0u;
    // Rounds half up as cflib's int(x + 0.5) does (x >= 0 here).
    const auto mag =
        static_cast<std::uint32_t>(std::lround(kMagMask * (std::fabs(n[i]) / kSqrt1_2)));
    packed = (packed << 10) | (negbit << 9) | std::min(mag, kMagMask);
  }
  return packed;
}

Quaternion DecompressQuaternion(std::uint32_t packed) {
  std::array<float, 4> q{};
  const std::uint32_t largest = packed >> 30;
  float sum_squares = 0.0f;
  for (int i = 3; i >= 0; --i) {
    if (static_cast<std::uint32_t>(i) == largest) continue;
    const std::uint32_t mag = packed & kMagMask;
    const std::uint32_t negbit = (packed >> 9) & 1u;
    packed >>= 10;
    float c = static_cast<float>(kSqrt1_2) * static_cast<float>(mag) / static_cast<float>(kMagMask);
    if (negbit == 1) c = -c;
    q[static_cast<std::size_t>(i)] = c;
    sum_squares += c * c;
  }
  // Clamped: three maximal magnitudes would give sqrt of a negative number (NaN in the firmware).
  q[largest] = std::sqrt(std::max(0.0f, 1.0f - sum_squares));
  return {q[0], q[1], q[2], q[3]};
}

Packet EncodeGenericCommand(const GenericCommand& command) {
  return std::visit([](const auto& c) { return Encode(c); }, command);
}

GenericCommand DecodeGenericCommand(const Packet& packet) {
  if (packet.port() != Port::kCommanderGeneric) {
    throw MalformedPacket("generic commander: expected port 7, got port " +
                          std::to_string(static_cast<int>(packet.port())));
  }
  PayloadReader r(packet.payload(), "generic commander");
  GenericCommand out;
  if (packet.channel() == kGenericSetpointChannel) {
    out = DecodeSetpoint(r);
  } else if (packet.channel() == kGenericMetaChannel) {
    const auto meta = r.Get<std::uint8_t>();
    if (meta != kMetaNotifySetpointsStop) {
      throw MalformedPacket("generic commander: unknown meta command " + std::to_string(meta));
    }
    out = NotifySetpointsStop{r.Get<std::uint32_t>()};
  } else {
    throw MalformedPacket("generic commander: unknown channel " + std::to_string(packet.channel()));
  }
  r.ExpectEnd();
  return out;
}

}  // namespace skein::crtp
