#pragma once
/// @file
/// The netem process: relays agents' states to their neighbours through the link and delay models
/// (core::LinkRelay, LinkSequencer), in lockstep (netem is the clock) or in real time (samples
/// held for real durations, RelayQueue); applies runtime changes (ApplyNetemChange).

#include <memory>

#include "netem/netem_options.h"
#include "skein/config/qos.h"
#include "skein/core/swarm_spec.h"

namespace skein::netem {

/// The largest delay netem can impose [steps]: the history it keeps per agent.
inline constexpr int kRelayHistorySteps = 32;

class NetemNode {
 public:
  /// @throws std::invalid_argument if tau_m exceeds kRelayHistorySteps; std::runtime_error if DDS
  /// fails.
  NetemNode(const core::SwarmSpec& spec, const config::DdsSettings& dds,
            const NetemOptions& options);
  ~NetemNode();
  NetemNode(const NetemNode&) = delete;
  NetemNode& operator=(const NetemNode&) = delete;

  /// Waits for the mission and relays until it ends or a stop is requested; writes the stats
  /// file. @returns the exit code.
  int Run();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// skein-netem after parsing. @returns the exit code.
int RunNetem(const NetemOptions& options);

/// `skein-netem set`: publishes the change file and waits until netem has matched it.
/// @returns 0 once published, 1 if no running netem was found.
int PublishChange(const SetOptions& options, const cli::DdsOptions& dds);

/// skein-netem's main (a run, or `set`). @returns the exit code.
int NetemMain(int argc, const char* const* argv) noexcept;

}  // namespace skein::netem
