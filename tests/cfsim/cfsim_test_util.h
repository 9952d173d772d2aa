#pragma once
// A fixture helper for the simulated Crazyflie: send hex or packets, collect replies, fly.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/tools/cfsim/sim_crazyflie.h"
#include "skein/crtp/packet.h"

namespace skein::cfsim::testing {

class SimFixture : public ::testing::Test {
 protected:
  /// Sends `[header][payload]` as hex; returns what the drone answered.
  std::vector<crtp::Packet> SendHex(const std::string& hex) {
    std::vector<crtp::Packet> out;
    dut_.HandleWire(crtp::FromHex(hex), &out);
    return out;
  }
  std::vector<crtp::Packet> Send(const crtp::Packet& packet) {
    std::vector<crtp::Packet> out;
    dut_.HandlePacket(packet, &out);
    return out;
  }
  /// The single reply, as hex (fails the test if there is not exactly one).
  std::string ReplyHex(const std::string& hex) {
    const auto out = SendHex(hex);
    EXPECT_EQ(out.size(), 1u) << "to " << hex;
    return out.empty() ? std::string() : crtp::ToHex(out.front().ToWire());
  }
  /// Advances `seconds` in 10 ms chunks; returns everything the drone sent.
  std::vector<crtp::Packet> Fly(double seconds) {
    std::vector<crtp::Packet> out;
    const int chunks = static_cast<int>(seconds / 0.01 + 0.5);
    for (int i = 0; i < chunks; ++i) dut_.Advance(0.01, &out);
    return out;
  }
  double X() const { return dut_.state().p_W[0]; }
  double Y() const { return dut_.state().p_W[1]; }
  double Z() const { return dut_.state().p_W[2]; }

  SimulatedCrazyflie dut_;
};

}  // namespace skein::cfsim::testing
