#include "skein/crtp/sim_link.h"

#include <condition_variable>
#include <deque>

#include "skein/crtp/uri.h"

namespace skein::crtp {

namespace detail {

struct SimChannel {
  SimChannel(std::string name_in, std::size_t capacity_in)
      : name(std::move(name_in)), capacity(capacity_in) {}
  const std::string name;
  const std::size_t capacity;

  std::mutex mutex;  // everything below
  std::condition_variable changed;
  std::deque<Packet> to_device;
  std::deque<Packet> to_ground;
  bool served = true;
  bool ground_connected = false;
  LinkStats ground_stats;  // the ground link's counters
};

}  // namespace detail

namespace {

using Clock = std::chrono::steady_clock;
using detail::SimChannel;

std::string UriOf(const std::string& name) { return "sim://" + name; }

class SimLink final : public Link {
 public:
  SimLink(std::shared_ptr<SimChannel> channel, const LinkOptions& options)
      : channel_(std::move(channel)), uri_text_(UriOf(channel_->name)), options_(options) {}

  ~SimLink() override {
    std::lock_guard lock(channel_->mutex);
    channel_->ground_connected = false;
    channel_->to_ground.clear();
    channel_->changed.notify_all();
  }

  void Send(const Packet& packet) override {
    std::unique_lock lock(channel_->mutex);
    const bool room = channel_->changed.wait_for(lock, options_.send_timeout, [&] {
      return !channel_->served || channel_->to_device.size() < channel_->capacity;
    });
    if (!channel_->served) ThrowGone();
    if (!room) {
      throw LinkError(uri_text_ + ": the simulated Crazyflie has not read its inbox (" +
                      std::to_string(channel_->capacity) + " packets) for " +
                      std::to_string(options_.send_timeout.count()) + " ms");
    }
    channel_->to_device.push_back(packet);
    ++channel_->ground_stats.sent;
    channel_->changed.notify_all();
  }

  std::optional<Packet> Receive(std::chrono::microseconds timeout) override {
    std::unique_lock lock(channel_->mutex);
    channel_->changed.wait_for(lock, timeout,
                               [&] { return !channel_->to_ground.empty() || !channel_->served; });
    if (channel_->to_ground.empty()) {
      if (!channel_->served) ThrowGone();
      return std::nullopt;
    }
    Packet packet = channel_->to_ground.front();
    channel_->to_ground.pop_front();
    ++channel_->ground_stats.received;
    return packet;
  }

  std::string uri() const override { return uri_text_; }
  LinkStats stats() const override {
    std::lock_guard lock(channel_->mutex);
    return channel_->ground_stats;
  }

 private:
  [[noreturn]] void ThrowGone() const {
    throw LinkError(uri_text_ +
                    ": the simulated Crazyflie has gone (its SimEndpoint was destroyed)");
  }

  const std::shared_ptr<SimChannel> channel_;
  const std::string uri_text_;
  const LinkOptions options_;
};

class SimBroadcaster final : public Broadcaster {
 public:
  explicit SimBroadcaster(std::vector<std::shared_ptr<SimChannel>> channels)
      : channels_(std::move(channels)) {}

  void Broadcast(const Packet& packet) override {
    for (const auto& channel : channels_) {
      std::lock_guard lock(channel->mutex);
      if (!channel->served || channel->to_device.size() >= channel->capacity) continue;
      channel->to_device.push_back(packet);
      channel->changed.notify_all();
    }
  }

 private:
  const std::vector<std::shared_ptr<SimChannel>> channels_;
};

}  // namespace

SimBus::SimBus() = default;
SimBus::~SimBus() = default;

SimBus& SimBus::Default() {
  static SimBus bus;
  return bus;
}

std::shared_ptr<SimChannel> SimBus::Find(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto it = channels_.find(name);
  if (it == channels_.end()) {
    throw LinkError("no simulated Crazyflie serves " + UriOf(name) +
                    " (create a skein::crtp::SimEndpoint named \"" + name + "\" first)");
  }
  return it->second;
}

bool SimBus::serves(const std::string& name) const {
  std::lock_guard lock(mutex_);
  return channels_.count(name) > 0;
}

std::unique_ptr<Link> SimBus::Connect(const std::string& name, const LinkOptions& options) {
  auto channel = Find(name);
  {
    std::lock_guard lock(channel->mutex);
    if (channel->ground_connected) {
      throw LinkError(UriOf(name) + ": a link to it is already open (one ground end per name)");
    }
    channel->ground_connected = true;
    channel->ground_stats = {};
  }
  return std::make_unique<SimLink>(std::move(channel), options);
}

std::unique_ptr<Broadcaster> SimBus::ConnectBroadcast(const std::vector<std::string>& names) {
  std::vector<std::shared_ptr<SimChannel>> channels;
  channels.reserve(names.size());
  for (const std::string& name : names) channels.push_back(Find(name));
  return std::make_unique<SimBroadcaster>(std::move(channels));
}

SimEndpoint::SimEndpoint(const std::string& name, SimBus& bus, std::size_t queue_capacity)
    : name_(name), bus_(bus) {
  ParseUri(UriOf(name));  // validates the name
  if (queue_capacity == 0) throw std::invalid_argument("SimEndpoint queue_capacity must be > 0");
  std::lock_guard lock(bus_.mutex_);
  auto& slot = bus_.channels_[name_];
  if (slot) throw LinkError(UriOf(name_) + " is already served by another SimEndpoint");
  slot = std::make_shared<SimChannel>(name_, queue_capacity);
  channel_ = slot;
}

SimEndpoint::~SimEndpoint() {
  {
    std::lock_guard lock(bus_.mutex_);
    bus_.channels_.erase(name_);
  }
  std::lock_guard lock(channel_->mutex);
  channel_->served = false;
  channel_->to_device.clear();
  channel_->changed.notify_all();
}

std::optional<Packet> SimEndpoint::Receive(std::chrono::microseconds timeout) {
  std::unique_lock lock(channel_->mutex);
  if (!channel_->changed.wait_for(lock, timeout, [&] { return !channel_->to_device.empty(); })) {
    return std::nullopt;
  }
  Packet packet = channel_->to_device.front();
  channel_->to_device.pop_front();
  channel_->changed.notify_all();  // a ground Send() may be waiting for room
  return packet;
}

bool SimEndpoint::Send(const Packet& packet) {
  std::lock_guard lock(channel_->mutex);
  if (!channel_->ground_connected) return false;
  if (channel_->to_ground.size() >= channel_->capacity) {
    ++channel_->ground_stats.lost;
    return false;
  }
  channel_->to_ground.push_back(packet);
  channel_->changed.notify_all();
  return true;
}

bool SimEndpoint::connected() const {
  std::lock_guard lock(channel_->mutex);
  return channel_->ground_connected;
}

}  // namespace skein::crtp
