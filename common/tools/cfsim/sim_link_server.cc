#include "common/tools/cfsim/sim_link_server.h"

namespace skein::cfsim {

SimLinkServer::SimLinkServer(const std::string& name, const CrazyflieConfig& config,
                             crtp::SimBus& bus)
    : sim_(config), endpoint_(name, bus) {}

SimLinkServer::~SimLinkServer() { Stop(); }

void SimLinkServer::Deliver() {
  for (const auto& packet : out_) endpoint_.Send(packet);  // dropped if nobody listens
  out_.clear();
}

void SimLinkServer::Pump(double dt_s) {
  while (auto packet = endpoint_.Receive(std::chrono::microseconds(0))) {
    sim_.HandlePacket(*packet, &out_);
    Deliver();
  }
  sim_.Advance(dt_s, &out_);
  Deliver();
}

void SimLinkServer::Start(std::chrono::microseconds period) {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this, period] {
    auto last = std::chrono::steady_clock::now();
    while (!stop_) {
      if (auto packet = endpoint_.Receive(period)) {
        sim_.HandlePacket(*packet, &out_);
        Deliver();
      }
      const auto now = std::chrono::steady_clock::now();
      sim_.Advance(std::chrono::duration<double>(now - last).count(), &out_);
      last = now;
      Deliver();
    }
  });
}

void SimLinkServer::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace skein::cfsim
