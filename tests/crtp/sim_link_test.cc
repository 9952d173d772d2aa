#include "skein/crtp/sim_link.h"

#include <gtest/gtest.h>

#include <thread>

#include "expect_throw.h"
#include "skein/crtp/uri.h"

namespace skein::crtp {
namespace {

using std::chrono::milliseconds;
using Bytes = std::vector<std::uint8_t>;

Packet Numbered(std::uint8_t n) {
  const Bytes payload = {n};
  return Packet(Port::kCommander, 0, payload);
}

TEST(SimLinkTest, RoundTripThroughOpenLink) {
  // Given a simulated Crazyflie serving "cf1" on the default bus,
  SimEndpoint device("cf1");
  // when the ground station opens sim://cf1 and sends,
  auto link = OpenLink("sim://cf1");
  EXPECT_TRUE(device.connected());
  link->Send(Numbered(1));
  link->Send(Numbered(2));
  // then the device receives in order and its replies come back.
  EXPECT_EQ(device.Receive(milliseconds(100)), Numbered(1));
  EXPECT_EQ(device.Receive(milliseconds(100)), Numbered(2));
  EXPECT_FALSE(device.Receive(milliseconds(1)));
  EXPECT_TRUE(device.Send(Numbered(7)));
  EXPECT_EQ(link->Receive(milliseconds(100)), Numbered(7));
  EXPECT_FALSE(link->Receive(milliseconds(1)));
  EXPECT_EQ(link->uri(), "sim://cf1");
  EXPECT_EQ(link->stats().sent, 2u);
  EXPECT_EQ(link->stats().received, 1u);
}

TEST(SimLinkTest, ServedByAnotherThread) {
  SimBus bus;
  SimEndpoint device("echo", bus);
  std::thread model([&] {
    for (int i = 0; i < 100; ++i) {
      if (const auto packet = device.Receive(milliseconds(1000))) device.Send(*packet);
    }
  });
  auto link = bus.Connect("echo");
  for (std::uint8_t i = 0; i < 100; ++i) {
    link->Send(Numbered(i));
    EXPECT_EQ(link->Receive(milliseconds(1000)), Numbered(i));
  }
  model.join();
}

TEST(SimLinkTest, NothingServingTheNameIsAClearError) {
  EXPECT_THROW_MATCHING(OpenLink("sim://nobody"), LinkError,
                        "^no simulated Crazyflie serves sim://nobody \\(create a "
                        "skein::crtp::SimEndpoint named \"nobody\" first\\)$");
  SimBus bus;
  SimEndpoint device("cf", bus);
  EXPECT_THROW_MATCHING(SimEndpoint("cf", bus), LinkError, "already served");
  EXPECT_THROW(SimEndpoint("bad/name", bus), InvalidUri);
  auto link = bus.Connect("cf");
  EXPECT_THROW_MATCHING(bus.Connect("cf"), LinkError, "already open");
}

TEST(SimLinkTest, BoundedQueues) {
  SimBus bus;
  SimEndpoint device("cf", bus, /*queue_capacity=*/2);
  EXPECT_FALSE(device.Send(Numbered(0)));  // no ground link yet: dropped
  LinkOptions options;
  options.send_timeout = milliseconds(10);
  auto link = bus.Connect("cf", options);
  link->Send(Numbered(1));
  link->Send(Numbered(2));
  EXPECT_THROW_MATCHING(link->Send(Numbered(3)), LinkError, "has not read its inbox");
  EXPECT_TRUE(device.Send(Numbered(4)));
  EXPECT_TRUE(device.Send(Numbered(5)));
  EXPECT_FALSE(device.Send(Numbered(6)));
  EXPECT_EQ(link->stats().lost, 1u);
}

TEST(SimLinkTest, DeviceGoneIsALinkErrorAfterDraining) {
  SimBus bus;
  auto device = std::make_unique<SimEndpoint>("cf", bus);
  auto link = bus.Connect("cf");
  device->Send(Numbered(1));
  device.reset();
  EXPECT_FALSE(bus.serves("cf"));
  EXPECT_EQ(link->Receive(milliseconds(10)), Numbered(1));
  EXPECT_THROW_MATCHING(link->Receive(milliseconds(10)), LinkError, "has gone");
  EXPECT_THROW_MATCHING(link->Send(Numbered(2)), LinkError, "has gone");
}

TEST(SimLinkTest, BroadcastReachesEveryDevice) {
  SimEndpoint a("bcast_a");
  SimEndpoint b("bcast_b");
  auto link = OpenLink("sim://bcast_a");  // a link and a broadcaster may coexist
  auto broadcaster = OpenBroadcast({"sim://bcast_a", "sim://bcast_b"});
  broadcaster->Broadcast(Numbered(9));
  EXPECT_EQ(a.Receive(milliseconds(10)), Numbered(9));
  EXPECT_EQ(b.Receive(milliseconds(10)), Numbered(9));
}

}  // namespace
}  // namespace skein::crtp
