#include "skein/crtp/localization.h"

#include <stdexcept>
#include <string>

#include "little_endian_impl.h"

namespace skein::crtp {
namespace {

// Layouts: firmware src/modules/src/crtp_localization_service.c (extPositionPackedItem,
// extPosePackedItem, handlers) and src/modules/interface/crtp_localization_service.h
// (CrtpExtPosition, CrtpExtPose); cflib cflib/crazyflie/localization.py (send_extpos '<fff',
// send_extpose '<Bfffffff'). cflib sends no packed forms.

using internal::PayloadReader;
using internal::PayloadWriter;

constexpr std::size_t kPackedPositionBytes = 7;
constexpr std::size_t kPackedPoseBytes = 11;

void PutPackedPoint(PayloadWriter& w, std::uint8_t id, const std::array<float, 3>& p_m) {
  w.Put(id);
  internal::PutThousandths3(w, p_m, "packed localization coordinate (m)");
}
void CheckItemCount(std::size_t n, std::size_t max, const char* what) {
  if (n == 0 || n > max) {
    throw MalformedPacket(std::string(what) + ": " + std::to_string(n) + " items, expected 1.." +
                          std::to_string(max));
  }
}

// Whole items only: the firmware would silently drop a partial trailing item.
std::size_t ItemCount(std::size_t bytes, std::size_t item_bytes, std::size_t max,
                      const char* what) {
  if (bytes % item_bytes != 0) {
    throw MalformedPacket(std::string(what) + ": " + std::to_string(bytes) +
                          " bytes is not a whole number of " + std::to_string(item_bytes) +
                          "-byte items");
  }
  CheckItemCount(bytes / item_bytes, max, what);
  return bytes / item_bytes;
}

Packet Encode(const ExternalPosition& m) {
  PayloadWriter w;
  w.Put(m.x_m).Put(m.y_m).Put(m.z_m);
  return w.ToPacket(Port::kLocalization, kLocExtPositionChannel);
}
Packet Encode(const ExternalPose& m) {
  PayloadWriter w;
  w.Put(kLocTypeExtPose).Put(m.x_m).Put(m.y_m).Put(m.z_m);
  w.Put(m.attitude.x).Put(m.attitude.y).Put(m.attitude.z).Put(m.attitude.w);
  return w.ToPacket(Port::kLocalization, kLocGenericChannel);
}
Packet Encode(const ExternalPositionPacked& m) {
  CheckItemCount(m.items.size(), ExternalPositionPacked::kMaxItems, "packed positions");
  PayloadWriter w;
  for (const auto& item : m.items) PutPackedPoint(w, item.id, item.p_m);
  return w.ToPacket(Port::kLocalization, kLocExtPositionPackedChannel);
}
Packet Encode(const ExternalPosePacked& m) {
  CheckItemCount(m.items.size(), ExternalPosePacked::kMaxItems, "packed poses");
  PayloadWriter w;
  w.Put(kLocTypeExtPosePacked);
  for (const auto& item : m.items) {
    PutPackedPoint(w, item.id, item.p_m);
    try {
      w.Put(CompressQuaternion(item.attitude));
    } catch (const std::invalid_argument& e) {
      throw MalformedPacket(std::string("packed poses: ") + e.what());
    }
  }
  return w.ToPacket(Port::kLocalization, kLocGenericChannel);
}

LocalizationMessage DecodeGeneric(PayloadReader& r) {
  const auto type = r.Get<std::uint8_t>();
  if (type == kLocTypeExtPose) {
    ExternalPose m;
    m.x_m = r.Get<float>();
    m.y_m = r.Get<float>();
    m.z_m = r.Get<float>();
    m.attitude = {r.Get<float>(), r.Get<float>(), r.Get<float>(), r.Get<float>()};
    return m;
  }
  if (type == kLocTypeExtPosePacked) {
    ExternalPosePacked m;
    const std::size_t n =
        ItemCount(r.remaining(), kPackedPoseBytes, ExternalPosePacked::kMaxItems, "packed poses");
    for (std::size_t i = 0; i < n; ++i) {
      PackedPose item;
      item.id = r.Get<std::uint8_t>();
      item.p_m = internal::GetThousandths3(r);
      item.attitude = DecompressQuaternion(r.Get<std::uint32_t>());
      m.items.push_back(item);
    }
    return m;
  }
  throw MalformedPacket("localization: unsupported generic type " + std::to_string(type));
}

}  // namespace

Packet EncodeLocalization(const LocalizationMessage& message) {
  return std::visit([](const auto& m) { return Encode(m); }, message);
}

LocalizationMessage DecodeLocalization(const Packet& packet) {
  if (packet.port() != Port::kLocalization) {
    throw MalformedPacket("localization: expected port 6, got port " +
                          std::to_string(static_cast<int>(packet.port())));
  }
  PayloadReader r(packet.payload(), "localization");
  LocalizationMessage out;
  switch (packet.channel()) {
    case kLocExtPositionChannel: {
      ExternalPosition m;
      m.x_m = r.Get<float>();
      m.y_m = r.Get<float>();
      m.z_m = r.Get<float>();
      out = m;
      break;
    }
    case kLocGenericChannel:
      out = DecodeGeneric(r);
      break;
    case kLocExtPositionPackedChannel: {
      ExternalPositionPacked m;
      const std::size_t n = ItemCount(r.remaining(), kPackedPositionBytes,
                                      ExternalPositionPacked::kMaxItems, "packed positions");
      for (std::size_t i = 0; i < n; ++i) {
        PackedPosition item;
        item.id = r.Get<std::uint8_t>();
        item.p_m = internal::GetThousandths3(r);
        m.items.push_back(item);
      }
      out = std::move(m);
      break;
    }
    default:
      throw MalformedPacket("localization: unknown channel " + std::to_string(packet.channel()));
  }
  r.ExpectEnd();
  return out;
}

}  // namespace skein::crtp
