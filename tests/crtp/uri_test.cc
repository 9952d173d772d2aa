#include "skein/crtp/uri.h"

#include <gtest/gtest.h>

#include "expect_throw.h"

namespace skein::crtp {
namespace {

TEST(UriTest, RadioWithAddress) {
  // Given a cflib radio URI with an address, when parsed, then every field is taken from it.
  const auto uri = std::get<RadioUri>(ParseUri("radio://1/80/250K/E7E7E7E701"));
  EXPECT_EQ(uri.device_index, 1);
  EXPECT_EQ(uri.channel, 80);
  EXPECT_EQ(uri.rate, DataRate::k250K);
  EXPECT_EQ(uri.address, 0xE7E7E7E701u);
}

TEST(UriTest, RadioDefaultsAddressAndAcceptsEveryRate) {
  const auto uri = std::get<RadioUri>(ParseUri("radio://0/0/2M"));
  EXPECT_EQ(uri.address, kDefaultRadioAddress);
  EXPECT_EQ(uri.channel, 0);
  EXPECT_EQ(std::get<RadioUri>(ParseUri("radio://0/125/1M")).rate, DataRate::k1M);
  EXPECT_EQ(std::get<RadioUri>(ParseUri("radio://0/125/2M")).rate, DataRate::k2M);
}

TEST(UriTest, RadioShortAddressIsZeroPaddedAsCflib) {
  EXPECT_EQ(std::get<RadioUri>(ParseUri("radio://0/80/2M/e7")).address, 0xE7u);
  EXPECT_EQ(ToString(ParseUri("radio://0/80/2M/e7")), "radio://0/80/2M/00000000E7");
}

TEST(UriTest, CanonicalSpelling) {
  EXPECT_EQ(ToString(ParseUri("radio://0/80/2M")), "radio://0/80/2M/E7E7E7E7E7");
  EXPECT_EQ(ToString(ParseUri("radio://2/7/1M/0123456789")), "radio://2/7/1M/0123456789");
  EXPECT_EQ(ToString(ParseUri("udp://127.0.0.1:19850")), "udp://127.0.0.1:19850");
  EXPECT_EQ(ToString(ParseUri("udp://[::1]:19850")), "udp://[::1]:19850");
  EXPECT_EQ(ToString(ParseUri("sim://cf_1.a-b")), "sim://cf_1.a-b");
}

TEST(UriTest, Udp) {
  const auto uri = std::get<UdpUri>(ParseUri("udp://localhost:19851"));
  EXPECT_EQ(uri.host, "localhost");
  EXPECT_EQ(uri.port, 19851);
  EXPECT_EQ(std::get<UdpUri>(ParseUri("udp://[::1]:5")).host, "::1");
}

TEST(UriTest, Sim) { EXPECT_EQ(std::get<SimUri>(ParseUri("sim://cf1")).name, "cf1"); }

TEST(UriTest, BadRadioUrisNameTheProblem) {
  EXPECT_THROW_MATCHING(ParseUri("radio://0/200/2M"), InvalidUri,
                        "^radio://0/200/2M: channel 200 out of range 0\\.\\.125$");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/80/3M"), InvalidUri,
                        "data rate '3M' is not one of 250K, 1M, 2M");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/80"), InvalidUri, "expected radio://<device>");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/80/2M/E7/x"), InvalidUri, "expected radio://");
  EXPECT_THROW_MATCHING(ParseUri("radio://x/80/2M"), InvalidUri,
                        "device 'x' is not a decimal index");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/-1/2M"), InvalidUri, "channel '-1' is not a number");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/80/2M/E7E7E7E7E7E7"), InvalidUri,
                        "must be 1 to 10 hex digits");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/80/2M/E7G7"), InvalidUri, "non-hex character 'G'");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/80/2M/"), InvalidUri, "must be 1 to 10 hex digits");
  EXPECT_THROW_MATCHING(ParseUri("radio://0/80/2M?safelink=0"), InvalidUri,
                        "query parameters are not supported");
}

TEST(UriTest, BadUdpAndSimUris) {
  EXPECT_THROW_MATCHING(ParseUri("udp://127.0.0.1"), InvalidUri, "no port");
  EXPECT_THROW_MATCHING(ParseUri("udp://:19850"), InvalidUri, "empty host");
  EXPECT_THROW_MATCHING(ParseUri("udp://h:0"), InvalidUri, "port 0 out of range 1\\.\\.65535");
  EXPECT_THROW_MATCHING(ParseUri("udp://h:70000"), InvalidUri, "port 70000 out of range");
  EXPECT_THROW_MATCHING(ParseUri("udp://h:x"), InvalidUri, "port 'x' is not a number");
  EXPECT_THROW_MATCHING(ParseUri("udp://::1:5"), InvalidUri, "must be bracketed");
  EXPECT_THROW_MATCHING(ParseUri("sim://"), InvalidUri, "empty simulator name");
  EXPECT_THROW_MATCHING(ParseUri("sim://a/b"), InvalidUri, "character '/'");
  EXPECT_THROW_MATCHING(ParseUri("usb://0"), InvalidUri, "unknown scheme");
  EXPECT_THROW_MATCHING(ParseUri(""), InvalidUri, "unknown scheme");
}

}  // namespace
}  // namespace skein::crtp
