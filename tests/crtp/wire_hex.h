#pragma once
// Packets written as the hex of their wire bytes, for the codec tests' vectors (cflib's
// struct.pack output, the firmware's packed structs).

#include <string>

#include "skein/crtp/packet.h"

namespace skein::crtp::testing {

inline Packet Wire(const std::string& hex) { return Packet::FromWire(FromHex(hex)); }
inline std::string Hex(const Packet& p) { return ToHex(p.ToWire()); }

}  // namespace skein::crtp::testing
