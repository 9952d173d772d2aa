#include "skein/crtp/crazyradio.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "expect_throw.h"
#include "fake_usb.h"
#include "skein/crtp/radio_link.h"

namespace skein::crtp {
namespace {

using testing::BulkIn;
using testing::BulkOut;
using testing::Control;
using testing::FakeUsb;
using testing::MakeFakeTransport;
using testing::UsbEvent;

using Bytes = std::vector<std::uint8_t>;
constexpr std::uint8_t kE7 = 0xE7;

// The vendor requests cflib and crazyflie-link-cpp send at open, in their order.
std::vector<UsbEvent> OpenSequence() {
  return {Control(0x03, 2),                             // SET_DATA_RATE 2M
          Control(0x01, 2),                             // SET_RADIO_CHANNEL 2
          Control(0x20, 0),                             // SET_CONT_CARRIER off
          Control(0x02, 0, {kE7, kE7, kE7, kE7, kE7}),  // SET_RADIO_ADDRESS
          Control(0x04, 3),                             // SET_RADIO_POWER 0 dBm
          Control(0x06, 3),                             // SET_RADIO_ARC 3
          Control(0x05, 0xA0),                          // SET_RADIO_ARD 32-byte ACK payload
          Control(0x10, 1)};                            // ACK_ENABLE on
}

int CountKind(const std::vector<UsbEvent>& events, UsbEvent::Kind kind) {
  return static_cast<int>(std::count_if(events.begin(), events.end(),
                                        [&](const UsbEvent& e) { return e.kind == kind; }));
}

const Bytes kPayload = {1, 2, 3};
Packet Commander() { return Packet(Port::kCommander, 0, kPayload); }  // header 0x3C
Bytes CommanderWire() { return {0x3C, 1, 2, 3}; }

// ---- The driver ---------------------------------------------------------------------------

TEST(CrazyradioTest, OpenSendsCflibDefaultsInOrder) {
  FakeUsb fake;
  const Crazyradio radio(MakeFakeTransport(fake), 0);
  EXPECT_EQ(fake.events, OpenSequence());
  EXPECT_EQ(radio.firmware_version(), "99.55");
  EXPECT_TRUE(radio.supports_broadcast());
}

TEST(CrazyradioTest, SettersSendOnlyWhenTheValueChanges) {
  FakeUsb fake;
  Crazyradio radio(MakeFakeTransport(fake), 0);
  fake.TakeEvents();
  radio.SetChannel(2);
  radio.SetAddress(kDefaultRadioAddress);
  radio.SetDataRate(DataRate::k2M);
  radio.SetAckEnabled(true);
  EXPECT_TRUE(fake.events.empty());
  radio.SetChannel(80);
  radio.SetChannel(80);
  radio.SetAddress(0x0102030405);
  radio.SetDataRate(DataRate::k250K);
  radio.SetPower(RadioPower::kMinus12dBm);
  radio.SetArc(5);
  radio.SetAckEnabled(false);
  EXPECT_EQ(fake.events, (std::vector<UsbEvent>{
                             Control(0x01, 80), Control(0x02, 0, {1, 2, 3, 4, 5}), Control(0x03, 0),
                             Control(0x04, 1), Control(0x06, 5), Control(0x10, 0)}));
  EXPECT_THROW(radio.SetChannel(126), std::invalid_argument);
}

TEST(CrazyradioTest, Firmware03GetsOnlyRateAndChannelAsInCflib) {
  FakeUsb fake;
  fake.bcd_device = 0x0003;
  const Crazyradio radio(MakeFakeTransport(fake), 0);
  EXPECT_EQ(fake.events, (std::vector<UsbEvent>{Control(0x03, 2), Control(0x01, 2)}));
  EXPECT_FALSE(radio.supports_broadcast());
}

TEST(CrazyradioTest, OldFirmwareIsRefused) {
  FakeUsb fake;
  fake.bcd_device = 0x0002;
  EXPECT_THROW_MATCHING(Crazyradio(MakeFakeTransport(fake), 0), LinkError,
                        "firmware 0\\.2 \\(bcdDevice 0x0002\\) is too old: 0\\.3 or newer");
}

TEST(CrazyradioTest, BootloaderIsRefusedClearly) {
  FakeUsb fake;
  fake.num_radios = 0;
  fake.num_bootloaders = 1;
  EXPECT_THROW_MATCHING(Crazyradio(MakeFakeTransport(fake), 0), LinkError,
                        "Crazyradio is in its bootloader \\(USB 1915:0101\\)");
}

TEST(CrazyradioTest, NoRadioAndMissingIndexAreClear) {
  FakeUsb fake;
  fake.num_radios = 0;
  EXPECT_THROW_MATCHING(Crazyradio(MakeFakeTransport(fake), 0), LinkError,
                        "^no Crazyradio found \\(USB 1915:7777\\); is it plugged in and do you "
                        "have permission \\(udev rule\\)\\?$");
  fake.num_radios = 1;
  EXPECT_THROW_MATCHING(Crazyradio(MakeFakeTransport(fake), 1), LinkError,
                        "no Crazyradio with index 1: only 1 found");
}

TEST(CrazyradioTest, AckStatusByteAndPayload) {
  // bit 0 ACK, bit 1 power detector, bits 7..4 retry count; the ACK payload follows.
  const Bytes in = {0x53, 0x3C, 0xAB};
  const RadioAck ack = RadioAck::Parse(in);
  EXPECT_TRUE(ack.ack);
  EXPECT_TRUE(ack.power_detector);
  EXPECT_EQ(ack.retry_count, 5);
  EXPECT_EQ(Bytes(ack.data().begin(), ack.data().end()), (Bytes{0x3C, 0xAB}));

  const RadioAck nack = RadioAck::Parse(Bytes{0xF0});
  EXPECT_FALSE(nack.ack);
  EXPECT_FALSE(nack.power_detector);
  EXPECT_EQ(nack.retry_count, 15);
  EXPECT_EQ(nack.payload_size, 0u);
  EXPECT_FALSE(RadioAck::Parse(Bytes{}).ack);
}

TEST(CrazyradioTest, SendPacketWritesEp1AndReadsEp81) {
  FakeUsb fake;
  Crazyradio radio(MakeFakeTransport(fake), 0);
  fake.TakeEvents();
  fake.replies = {Bytes{0x21, 0x5C, 7}, Bytes{0x00}, std::nullopt};
  const RadioAck ack = radio.SendPacket(CommanderWire());
  EXPECT_EQ(fake.TakeEvents(), (std::vector<UsbEvent>{BulkOut(CommanderWire()), BulkIn()}));
  EXPECT_TRUE(ack.ack);
  EXPECT_EQ(ack.retry_count, 2);
  EXPECT_EQ(Bytes(ack.data().begin(), ack.data().end()), (Bytes{0x5C, 7}));
  // A zero status byte (all retries spent) and a timed-out read are "no ACK, ARC retries".
  const RadioAck zero = radio.SendPacket(CommanderWire());
  EXPECT_FALSE(zero.ack);
  EXPECT_EQ(zero.retry_count, 3);
  EXPECT_FALSE(radio.SendPacket(CommanderWire()).ack);

  EXPECT_THROW(radio.SendPacket(Bytes(33, 0)), std::invalid_argument);
  EXPECT_THROW(radio.SendPacket(Bytes{}), std::invalid_argument);
  EXPECT_THROW(radio.SendPacketNoAck(CommanderWire()), std::invalid_argument);  // ACK is on
}

TEST(CrazyradioTest, LibusbWithoutARadioGivesTheClearError) {
  // This machine has no Crazyradio: the real libusb path must say so, not crash.
  EXPECT_THROW_MATCHING(Crazyradio(OpenLibusbTransport(), 0), LinkError,
                        "^no Crazyradio found \\(USB 1915:7777\\)");
  EXPECT_THROW_MATCHING(OpenLink("radio://0/80/2M/E7E7E7E701"), LinkError,
                        "^no Crazyradio found \\(USB 1915:7777\\)");
}

// ---- Links over a shared radio --------------------------------------------------------------

class RadioLinkTest : public ::testing::Test {
 protected:
  LinkOptions NoSafelink() {
    LinkOptions options;
    options.safelink = false;
    return options;
  }

  FakeUsb fake_;
  RadioRegistry registry_{[this] { return MakeFakeTransport(fake_); }};
};

TEST_F(RadioLinkTest, OneRadioIsSharedAndClosesWithTheLastLink) {
  auto a = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E701")));
  auto b = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E702")));
  EXPECT_EQ(fake_.opened, 1);
  EXPECT_EQ(registry_.num_open_radios(), 1);
  EXPECT_EQ(CountKind(fake_.events, UsbEvent::Kind::kControl), 8);  // one open sequence
  EXPECT_EQ(a->uri(), "radio://0/80/2M/E7E7E7E701");
  a.reset();
  EXPECT_EQ(fake_.closed, 0);
  b.reset();
  EXPECT_EQ(fake_.closed, 1);
  EXPECT_EQ(registry_.num_open_radios(), 0);
}

TEST_F(RadioLinkTest, SwitchesAddressBetweenTwoCrazyfliesOnOneRadio) {
  auto cf1 =
      registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E701")), NoSafelink());
  auto cf2 =
      registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E702")), NoSafelink());
  EXPECT_EQ(fake_.TakeEvents(), OpenSequence());

  cf1->Send(Commander());
  EXPECT_EQ(fake_.TakeEvents(),
            (std::vector<UsbEvent>{Control(0x02, 0, {kE7, kE7, kE7, kE7, 0x01}), Control(0x01, 80),
                                   BulkOut(CommanderWire()), BulkIn()}));
  cf2->Send(Commander());
  EXPECT_EQ(fake_.TakeEvents(), (std::vector<UsbEvent>{Control(0x02, 0, {kE7, kE7, kE7, kE7, 0x02}),
                                                       BulkOut(CommanderWire()), BulkIn()}));
  cf2->Send(Commander());  // same Crazyflie: no request
  EXPECT_EQ(fake_.TakeEvents(), (std::vector<UsbEvent>{BulkOut(CommanderWire()), BulkIn()}));
  cf1->Send(Commander());
  EXPECT_EQ(fake_.TakeEvents(), (std::vector<UsbEvent>{Control(0x02, 0, {kE7, kE7, kE7, kE7, 0x01}),
                                                       BulkOut(CommanderWire()), BulkIn()}));
  EXPECT_EQ(cf1->stats().sent, 2u);
  EXPECT_EQ(cf1->stats().acked, 2u);
}

TEST_F(RadioLinkTest, RetriesUntilAckedAndCountsThem) {
  auto link = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/2/2M")), NoSafelink());
  fake_.TakeEvents();
  fake_.replies = {Bytes{0x30}, std::nullopt, Bytes{0x11}};  // no ACK, timeout, ACK (1 retry)
  link->Send(Commander());
  const auto events = fake_.TakeEvents();
  EXPECT_EQ(CountKind(events, UsbEvent::Kind::kBulkOut), 3);
  const LinkStats stats = link->stats();
  EXPECT_EQ(stats.sent, 1u);
  EXPECT_EQ(stats.acked, 1u);
  EXPECT_EQ(stats.lost, 2u);
  EXPECT_EQ(stats.retries, 2u);
  EXPECT_EQ(stats.radio_retransmissions, 3u + 3u + 1u);
}

TEST_F(RadioLinkTest, ThrowsWhenTheCrazyflieNeverAcks) {
  LinkOptions options = NoSafelink();
  options.max_attempts = 5;
  auto link =
      registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E701")), options);
  fake_.TakeEvents();
  fake_.responder = [](const Bytes&) { return Bytes{0x00}; };
  EXPECT_THROW_MATCHING(link->Send(Commander()), LinkError,
                        "^radio://0/80/2M/E7E7E7E701: no ACK from the Crazyflie after 5 transfers");
  EXPECT_EQ(CountKind(fake_.TakeEvents(), UsbEvent::Kind::kBulkOut), 5);
  EXPECT_EQ(link->stats().sent, 0u);
  EXPECT_EQ(link->stats().lost, 5u);
}

TEST_F(RadioLinkTest, AckPayloadOfASendIsReceivedWithoutPolling) {
  auto link = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/2/2M")), NoSafelink());
  fake_.replies = {Bytes{0x01, 0x5C, 9, 8}};  // ACK carrying a log packet (port 5)
  link->Send(Commander());
  fake_.TakeEvents();
  const auto packet = link->Receive(std::chrono::microseconds(0));
  ASSERT_TRUE(packet);
  EXPECT_EQ(packet->port(), Port::kLog);
  EXPECT_EQ(Bytes(packet->payload().begin(), packet->payload().end()), (Bytes{9, 8}));
  EXPECT_TRUE(fake_.events.empty());
  EXPECT_EQ(link->stats().received, 1u);
}

TEST_F(RadioLinkTest, ReceivePollsWithNullPacketsAndSkipsNullDownlink) {
  auto link = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/2/2M")), NoSafelink());
  fake_.TakeEvents();
  // Empty ACK, a null packet with an RSSI-like byte, then console data.
  fake_.replies = {Bytes{0x01}, Bytes{0x01, 0xF3, 0x2A}, Bytes{0x01, 0x0C, 'h', 'i'}};
  const auto packet = link->Receive(std::chrono::seconds(1));
  ASSERT_TRUE(packet);
  EXPECT_EQ(packet->port(), Port::kConsole);
  const auto events = fake_.TakeEvents();
  EXPECT_EQ(events, (std::vector<UsbEvent>{BulkOut({0xFF}), BulkIn(), BulkOut({0xFF}), BulkIn(),
                                           BulkOut({0xFF}), BulkIn()}));
  EXPECT_EQ(link->stats().polls, 3u);
  EXPECT_EQ(link->stats().received, 1u);
}

TEST_F(RadioLinkTest, ReceiveTimesOutWhenNothingComesDown) {
  LinkOptions options = NoSafelink();
  options.idle_poll_period = std::chrono::milliseconds(5);
  auto link = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/2/2M")), options);
  EXPECT_FALSE(link->Receive(std::chrono::milliseconds(30)));
  const auto polls = link->stats().polls;
  EXPECT_GE(polls, 10u);  // 10 back-to-back polls, then one per idle period
  EXPECT_LE(polls, 10u + 30 / 5 + 2);
}

TEST_F(RadioLinkTest, ReceiveThrowsAfterTooManyUnansweredPolls) {
  LinkOptions options = NoSafelink();
  options.max_attempts = 3;
  auto link = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/2/2M")), options);
  fake_.responder = [](const Bytes&) { return std::nullopt; };
  EXPECT_THROW_MATCHING(link->Receive(std::chrono::seconds(5)), LinkError,
                        "did not ACK 3 polls in a row");
}

TEST_F(RadioLinkTest, BroadcastDisablesAckSkipsTheInReadAndLinksRestoreIt) {
  const auto cf1 = std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E701"));
  const auto cf2 = std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E702"));
  const auto cf3 = std::get<RadioUri>(ParseUri("radio://0/90/2M/E7E7E7E703"));
  auto link = registry_.OpenLink(cf1, NoSafelink());
  auto broadcaster = registry_.OpenBroadcast({cf1, cf2, cf3});
  fake_.TakeEvents();

  broadcaster->Broadcast(Commander());
  // One transfer per channel (cf1 and cf2 share one), to FFE7E7E7E7, no IN read.
  EXPECT_EQ(fake_.TakeEvents(),
            (std::vector<UsbEvent>{Control(0x02, 0, {0xFF, kE7, kE7, kE7, kE7}), Control(0x01, 80),
                                   Control(0x10, 0), BulkOut(CommanderWire()), Control(0x01, 90),
                                   BulkOut(CommanderWire())}));
  link->Send(Commander());
  EXPECT_EQ(fake_.TakeEvents(),
            (std::vector<UsbEvent>{Control(0x02, 0, {kE7, kE7, kE7, kE7, 0x01}), Control(0x01, 80),
                                   Control(0x10, 1), BulkOut(CommanderWire()), BulkIn()}));
}

TEST_F(RadioLinkTest, BroadcastNeedsCapableFirmware) {
  fake_.bcd_device = 0x0053;  // Crazyradio PA 0.53
  EXPECT_THROW_MATCHING(registry_.OpenBroadcast({std::get<RadioUri>(ParseUri("radio://0/80/2M"))}),
                        LinkError, "firmware 0\\.53 cannot broadcast");
}

TEST_F(RadioLinkTest, SafelinkHandshakeCountersAndDuplicateDrop) {
  auto link = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/2/2M")));
  fake_.TakeEvents();
  fake_.replies = {Bytes{0x01},                    // first FF 05 01: plain ACK
                   Bytes{0x01, 0xFF, 0x05, 0x01},  // second: the echo, safelink on
                   Bytes{0x01},                    // the packet, up = 0 down = 0
                   Bytes{0x01, 0x50, 7},           // a poll, up = 1: downlink with down bit 0
                   Bytes{0x01, 0x50, 7},           // repeated (our down bit flip was lost)
                   Bytes{0x01, 0x54, 8}};          // next downlink, down bit 1
  link->Send(Commander());
  EXPECT_EQ(fake_.TakeEvents(), (std::vector<UsbEvent>{BulkOut({0xFF, 0x05, 0x01}), BulkIn(),
                                                       BulkOut({0xFF, 0x05, 0x01}), BulkIn(),
                                                       BulkOut({0x30, 1, 2, 3}), BulkIn()}));
  const auto first = link->Receive(std::chrono::seconds(1));
  ASSERT_TRUE(first);
  EXPECT_EQ(first->payload()[0], 7);
  const auto second = link->Receive(std::chrono::seconds(1));
  ASSERT_TRUE(second);
  EXPECT_EQ(second->payload()[0], 8);
  // Polls carry up/down in header bits 3/2: (up 1, down 0), (0, 1), (1, 1).
  EXPECT_EQ(fake_.TakeEvents(),
            (std::vector<UsbEvent>{BulkOut({0xF3 | 0x08}), BulkIn(), BulkOut({0xF3 | 0x04}),
                                   BulkIn(), BulkOut({0xF3 | 0x0C}), BulkIn()}));
  EXPECT_EQ(link->stats().duplicates, 1u);
}

TEST_F(RadioLinkTest, SafelinkFallsBackWhenTheCrazyflieNeverEchoes) {
  auto link = registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/2/2M")));
  fake_.TakeEvents();
  link->Send(Commander());
  const auto events = fake_.TakeEvents();
  EXPECT_EQ(CountKind(events, UsbEvent::Kind::kBulkOut), 10 + 1);
  EXPECT_EQ(events[events.size() - 2], BulkOut(CommanderWire()));  // header untouched
  link->Send(Commander());
  EXPECT_EQ(fake_.TakeEvents(), (std::vector<UsbEvent>{BulkOut(CommanderWire()), BulkIn()}));
}

TEST_F(RadioLinkTest, OneThreadSendsWhileAnotherReceives) {
  // Two links on one radio, each used by a sender and a receiver thread at once.
  fake_.responder = [](const Bytes& out) {
    return out == Bytes{0xFF} ? Bytes{0x01, 0x5C, 1} : Bytes{0x01};
  };
  auto a =
      registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/80/2M/E7E7E7E701")), NoSafelink());
  auto b =
      registry_.OpenLink(std::get<RadioUri>(ParseUri("radio://0/90/2M/E7E7E7E702")), NoSafelink());
  std::vector<std::thread> threads;
  std::atomic<int> received{0};
  for (Link* link : {a.get(), b.get()}) {
    threads.emplace_back([link] {
      for (int i = 0; i < 200; ++i) link->Send(Commander());
    });
    threads.emplace_back([link, &received] {
      for (int i = 0; i < 200; ++i) {
        if (link->Receive(std::chrono::milliseconds(100))) ++received;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(received.load(), 400);
  EXPECT_EQ(a->stats().sent, 200u);
  EXPECT_EQ(b->stats().sent, 200u);
}

}  // namespace
}  // namespace skein::crtp
