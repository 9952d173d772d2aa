#pragma once
/// @file
/// Serves a SimulatedCrazyflie on an in-process sim://<name> pipe (skein/crtp/sim_link.h), so a
/// ground-station Link in the same process talks to it as to a real one.

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/tools/cfsim/sim_crazyflie.h"
#include "skein/crtp/sim_link.h"

namespace skein::cfsim {

/// One drone behind one SimEndpoint. Pump() is deterministic (simulated time); Start() runs it in
/// real time on a thread of its own until Stop() or destruction.
class SimLinkServer {
 public:
  /// @throws crtp::LinkError if the name is already served; crtp::InvalidUri if it is not valid.
  SimLinkServer(const std::string& name, const CrazyflieConfig& config = {},
                crtp::SimBus& bus = crtp::SimBus::Default());
  ~SimLinkServer();
  SimLinkServer(const SimLinkServer&) = delete;
  SimLinkServer& operator=(const SimLinkServer&) = delete;

  /// Handles every packet waiting in the inbox, then advances the drone by dt_s; replies and log
  /// data go to the ground link. Not while the thread runs.
  void Pump(double dt_s);
  /// Pumps on a thread with the wall clock, waking at least every `period`.
  void Start(std::chrono::microseconds period = std::chrono::microseconds(2000));
  void Stop();

  /// Only while the thread is stopped.
  const SimulatedCrazyflie& drone() const { return sim_; }

 private:
  void Deliver();
  SimulatedCrazyflie sim_;
  crtp::SimEndpoint endpoint_;
  std::vector<crtp::Packet> out_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace skein::cfsim
