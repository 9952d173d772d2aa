#include "skein/crtp/radio_link.h"

#include <algorithm>
#include <array>
#include <deque>
#include <thread>
#include <tuple>

#include "skein/crtp/crazyradio.h"

namespace skein::crtp {

struct RadioRegistry::SharedRadio {
  SharedRadio(std::unique_ptr<UsbTransport> usb, int device_index)
      : radio(std::move(usb), device_index) {}
  std::mutex mutex;  // held for the whole configure + transfer
  Crazyradio radio;
};

namespace {

using Clock = std::chrono::steady_clock;

constexpr std::array<std::uint8_t, 3> kEnableSafelink = {0xFF, 0x05, 0x01};  // radiodriver.py
constexpr int kSafelinkTries = 10;                                           // radiodriver.py
constexpr int kEmptyPollsBeforeIdle = 10;                                    // radiodriver.py
constexpr std::uint8_t kNullHeader = 0xFF;
constexpr std::uint8_t kSafelinkUpBit = 0x08;
constexpr std::uint8_t kSafelinkDownBit = 0x04;

class RadioLink final : public Link {
 public:
  RadioLink(std::shared_ptr<RadioRegistry::SharedRadio> radio, const RadioUri& uri,
            const LinkOptions& options)
      : radio_(std::move(radio)), uri_(uri), uri_text_(ToString(Uri{uri})), options_(options) {
    if (options_.max_attempts < 1) throw std::invalid_argument("max_attempts must be >= 1");
    if (!options_.safelink) safelink_ = Safelink::kOff;
  }

  void Send(const Packet& packet) override {
    std::lock_guard lock(mutex_);
    NegotiateSafelink();
    std::array<std::uint8_t, kMaxPacketBytes> wire{};
    const std::size_t size = packet.WriteTo(wire);
    for (int attempt = 0; attempt < options_.max_attempts; ++attempt) {
      if (attempt > 0) ++stats_.retries;
      const RadioAck ack = Exchange(std::span(wire.data(), size));
      if (ack.ack) {
        ++stats_.sent;
        return;
      }
    }
    throw LinkError(uri_text_ + ": no ACK from the Crazyflie after " +
                    std::to_string(options_.max_attempts) +
                    " transfers (is it on, and on this channel, rate and address?)");
  }

  std::optional<Packet> Receive(std::chrono::microseconds timeout) override {
    const auto deadline = Clock::now() + timeout;
    while (true) {
      std::chrono::milliseconds wait{0};
      {
        std::lock_guard lock(mutex_);
        if (auto packet = PopInbox()) return packet;
        NegotiateSafelink();
        std::array<std::uint8_t, 1> null_packet = {kNullHeader};
        ++stats_.polls;
        const RadioAck ack = Exchange(null_packet);
        if (!ack.ack) {
          if (++unanswered_polls_ >= options_.max_attempts) {
            unanswered_polls_ = 0;
            throw LinkError(uri_text_ + ": the Crazyflie did not ACK " +
                            std::to_string(options_.max_attempts) + " polls in a row");
          }
        }
        if (auto packet = PopInbox()) return packet;
        if (empty_polls_ >= kEmptyPollsBeforeIdle) wait = options_.idle_poll_period;
      }
      const auto now = Clock::now();
      if (now >= deadline) return std::nullopt;
      // Relax after a run of empty polls so that idle links leave the radio to the others.
      std::this_thread::sleep_for(std::min<Clock::duration>(wait, deadline - now));
    }
  }

  std::string uri() const override { return uri_text_; }

  LinkStats stats() const override {
    std::lock_guard lock(mutex_);
    return stats_;
  }

 private:
  enum class Safelink { kUnknown, kOn, kOff };

  // One transfer to this link's Crazyflie, with the safelink counters if on. Keeps any new
  // downlink payload in the inbox. mutex_ held.
  RadioAck Exchange(std::span<std::uint8_t> wire) {
    if (safelink_ == Safelink::kOn) {
      wire[0] = static_cast<std::uint8_t>((wire[0] & 0xF3) | (up_ ? kSafelinkUpBit : 0) |
                                          (down_ ? kSafelinkDownBit : 0));
    }
    const RadioAck ack = Transfer(wire);
    stats_.radio_retransmissions += ack.retry_count;
    if (!ack.ack) {
      ++stats_.lost;
      return ack;
    }
    ++stats_.acked;
    unanswered_polls_ = 0;
    bool fresh = ack.payload_size > 0;
    if (safelink_ == Safelink::kOn) {
      up_ = !up_;
      // The Crazyflie repeats a downlink payload until it sees our down bit flip.
      if (fresh && ((ack.payload[0] & kSafelinkDownBit) != 0) == down_) {
        down_ = !down_;
      } else if (fresh) {
        ++stats_.duplicates;
        fresh = false;
      }
    }
    empty_polls_ = fresh ? 0 : std::min(empty_polls_ + 1, kEmptyPollsBeforeIdle);
    if (fresh) Keep(ack.data());
    return ack;
  }

  RadioAck Transfer(std::span<const std::uint8_t> wire) {
    std::lock_guard device_lock(radio_->mutex);
    Crazyradio& radio = radio_->radio;
    radio.SetAddress(uri_.address);
    radio.SetChannel(uri_.channel);
    radio.SetDataRate(uri_.rate);
    radio.SetAckEnabled(true);
    return radio.SendPacket(wire);
  }

  void Keep(std::span<const std::uint8_t> data) {
    if (data.size() > kMaxPacketBytes) {
      ++stats_.malformed;
      return;
    }
    const Packet packet = Packet::FromWire(data);
    if (packet.is_null()) return;  // "nothing to say" (and the RSSI of some firmwares)
    if (inbox_.size() >= options_.receive_queue_capacity) {
      inbox_.pop_front();
      ++stats_.lost;
    }
    inbox_.push_back(packet);
  }

  std::optional<Packet> PopInbox() {
    if (inbox_.empty()) return std::nullopt;
    Packet packet = inbox_.front();
    inbox_.pop_front();
    ++stats_.received;
    return packet;
  }

  // cflib's handshake: send FF 05 01 until the Crazyflie echoes it (then both counters 0).
  void NegotiateSafelink() {
    if (safelink_ != Safelink::kUnknown) return;
    bool answered = false;
    for (int i = 0; i < kSafelinkTries; ++i) {
      std::array<std::uint8_t, kEnableSafelink.size()> wire = kEnableSafelink;
      const RadioAck ack = Exchange(wire);
      if (!ack.ack) continue;
      answered = true;
      const auto data = ack.data();
      if (std::equal(data.begin(), data.end(), kEnableSafelink.begin(), kEnableSafelink.end())) {
        // The echo's header 0xFF is a null packet, so Exchange did not keep it as downlink.
        safelink_ = Safelink::kOn;
        up_ = false;
        down_ = false;
        return;
      }
    }
    if (answered) safelink_ = Safelink::kOff;  // an old firmware: answers but never echoes
  }

  std::shared_ptr<RadioRegistry::SharedRadio> radio_;
  const RadioUri uri_;
  const std::string uri_text_;
  const LinkOptions options_;

  mutable std::mutex mutex_;  // everything below; held for a whole Send or one poll
  std::deque<Packet> inbox_;
  LinkStats stats_;
  Safelink safelink_ = Safelink::kUnknown;
  bool up_ = false;
  bool down_ = false;
  int unanswered_polls_ = 0;
  int empty_polls_ = 0;
};

class RadioBroadcaster final : public Broadcaster {
 public:
  struct Target {
    std::shared_ptr<RadioRegistry::SharedRadio> radio;
    std::uint8_t channel;
    DataRate rate;
  };
  explicit RadioBroadcaster(std::vector<Target> targets) : targets_(std::move(targets)) {}

  void Broadcast(const Packet& packet) override {
    std::array<std::uint8_t, kMaxPacketBytes> wire{};
    const std::size_t size = packet.WriteTo(wire);
    for (const Target& target : targets_) {
      std::lock_guard device_lock(target.radio->mutex);
      Crazyradio& radio = target.radio->radio;
      radio.SetAddress(kBroadcastRadioAddress);
      radio.SetChannel(target.channel);
      radio.SetDataRate(target.rate);
      radio.SetAckEnabled(false);
      radio.SendPacketNoAck(std::span(wire.data(), size));
    }
  }

 private:
  const std::vector<Target> targets_;
};

}  // namespace

RadioRegistry::RadioRegistry(TransportFactory factory) : factory_(std::move(factory)) {}
RadioRegistry::~RadioRegistry() = default;

RadioRegistry& RadioRegistry::Default() {
  static RadioRegistry registry(OpenLibusbTransport);
  return registry;
}

std::shared_ptr<RadioRegistry::SharedRadio> RadioRegistry::Acquire(int device_index) {
  std::lock_guard lock(mutex_);
  if (auto radio = radios_[device_index].lock()) return radio;
  auto radio = std::make_shared<SharedRadio>(factory_(), device_index);
  radios_[device_index] = radio;
  return radio;
}

int RadioRegistry::num_open_radios() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count_if(radios_.begin(), radios_.end(),
                                        [](const auto& entry) { return !entry.second.expired(); }));
}

std::unique_ptr<Link> RadioRegistry::OpenLink(const RadioUri& uri, const LinkOptions& options) {
  return std::make_unique<RadioLink>(Acquire(uri.device_index), uri, options);
}

std::unique_ptr<Broadcaster> RadioRegistry::OpenBroadcast(const std::vector<RadioUri>& uris) {
  std::vector<RadioBroadcaster::Target> targets;
  std::vector<std::tuple<int, std::uint8_t, DataRate>> seen;
  for (const RadioUri& uri : uris) {
    const auto key = std::make_tuple(uri.device_index, uri.channel, uri.rate);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(key);
    auto radio = Acquire(uri.device_index);
    if (!radio->radio.supports_broadcast()) {
      throw LinkError(ToString(Uri{uri}) + ": Crazyradio firmware " +
                      radio->radio.firmware_version() +
                      " cannot broadcast (needs Crazyradio PA 99.55+ or Crazyradio 2.0 3.2+)");
    }
    targets.push_back({std::move(radio), uri.channel, uri.rate});
  }
  return std::make_unique<RadioBroadcaster>(std::move(targets));
}

}  // namespace skein::crtp
