// The shared CRTP packet: header layout, sizes, the null packet, hex text. Expected headers follow
// cflib crtpstack.py: (port << 4) | 0x0C | channel.

#include "skein/crtp/packet.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "expect_throw.h"

namespace skein::crtp {
namespace {

using Bytes = std::vector<std::uint8_t>;

TEST(CrtpPacketTest, HeaderHasPortLinkBitsAndChannel) {
  // Given port 8, channel 0 and port 4, channel 2. Then cflib's header bytes 0x8C and 0x4E.
  EXPECT_EQ(Packet(Port::kSetpointHighLevel, 0).header(), 0x8C);
  EXPECT_EQ(Packet(Port::kMem, 2).header(), 0x4E);
  const Packet p(Port::kCommanderGeneric, 1, Bytes{0x00, 0x64});
  EXPECT_EQ(p.port(), Port::kCommanderGeneric);
  EXPECT_EQ(p.channel(), 1);
  EXPECT_EQ(p.ToWire(), (Bytes{0x7D, 0x00, 0x64}));
}

TEST(CrtpPacketTest, RefusesBadChannelAndOversizePayload) {
  EXPECT_THROW_MATCHING(Packet(Port::kMem, 4), MalformedPacket, "channel 4");
  const Bytes max(kMaxPayloadBytes, 0xAB);
  EXPECT_EQ(Packet(Port::kMem, 0, max).payload_size(), 30u);
  const Bytes too_long(kMaxPayloadBytes + 1, 0xAB);
  EXPECT_THROW_MATCHING(Packet(Port::kMem, 0, too_long), MalformedPacket, "31 bytes");
}

TEST(CrtpPacketTest, FromWireKeepsLinkBitsButEqualityIgnoresThem) {
  // Given a header with link bits 00 (the firmware's own packets carry no link bits).
  const Packet p = Packet::FromWire(Bytes{0x40, 0x01, 0x03});
  EXPECT_EQ(p.header(), 0x40);
  EXPECT_EQ(p.port(), Port::kMem);
  EXPECT_EQ(p.channel(), 0);
  EXPECT_EQ(p, Packet(Port::kMem, 0, Bytes{0x01, 0x03}));
  EXPECT_NE(p, Packet(Port::kMem, 0, Bytes{0x01}));
  EXPECT_NE(p, Packet(Port::kMem, 1, Bytes{0x01, 0x03}));
}

TEST(CrtpPacketTest, FromWireRefusesEmptyAndOversize) {
  EXPECT_THROW_MATCHING(Packet::FromWire(Bytes{}), MalformedPacket, "empty");
  EXPECT_THROW_MATCHING(Packet::FromWire(Bytes(kMaxPacketBytes + 1, 0)), MalformedPacket,
                        "32 bytes");
  EXPECT_NO_THROW(Packet::FromWire(Bytes(kMaxPacketBytes, 0)));
}

TEST(CrtpPacketTest, NullPacketIsPort15Channel3WhateverTheLinkBits) {
  EXPECT_TRUE(Packet::FromWire(Bytes{0xFF}).is_null());
  EXPECT_TRUE(Packet::FromWire(Bytes{0xF3}).is_null());
  EXPECT_FALSE(Packet::FromWire(Bytes{0xFE}).is_null());  // link control, channel 2
}

TEST(CrtpPacketTest, WriteToNeedsRoom) {
  const Packet p(Port::kLog, 2, Bytes{1, 2, 3});
  std::array<std::uint8_t, 4> out{};
  EXPECT_EQ(p.WriteTo(out), 4u);
  EXPECT_EQ(out, (std::array<std::uint8_t, 4>{0x5E, 1, 2, 3}));
  std::array<std::uint8_t, 3> small{};
  EXPECT_THROW(p.WriteTo(small), MalformedPacket);
}

TEST(CrtpPacketTest, HexRoundTripAndSeparators) {
  const Bytes bytes = {0x8C, 0x03, 0x00, 0xFF};
  EXPECT_EQ(ToHex(bytes), "8C0300FF");
  EXPECT_EQ(FromHex("8C0300FF"), bytes);
  EXPECT_EQ(FromHex("8c 03:00 ff"), bytes);
  EXPECT_EQ(FromHex("0x8C0300FF"), bytes);
  EXPECT_THROW_MATCHING(FromHex("8C0"), MalformedPacket, "odd");
  EXPECT_THROW_MATCHING(FromHex("8G"), MalformedPacket, "not a hex digit");
}

}  // namespace
}  // namespace skein::crtp
