#pragma once
/// @file
/// The netem process: relays agents' states to their neighbours through the link and delay models
/// (core::LinkRelay, LinkSequencer), in lockstep (netem is the clock; a silent agent aborts the
/// mission) or in real time (samples held for real durations, RelayQueue; a silent agent is
/// declared dead and its links down until it is back); admits, applies and answers runtime changes
/// (control_plane.h, ApplyNetemChange).

#include <memory>

#include "netem/netem_options.h"
#include "skein/config/netem_change.h"
#include "skein/config/qos.h"
#include "skein/core/swarm_spec.h"

namespace skein::netem {

/// The largest delay netem can impose [steps]: the history it keeps per agent (a change's tau_max
/// is bounded by it).
inline constexpr int kRelayHistorySteps = config::kMaxChangeTauSteps;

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
  /// file. With `recover_stalls`, throws dds::DiscoveryStalled if discovery stalls while it waits
  /// for the mission or, in lockstep, for every agent's first state. @returns the exit code.
  int Run(bool recover_stalls = false);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// skein-netem after parsing. @returns the exit code.
int RunNetem(const NetemOptions& options);

/// `skein-netem set`: publishes the change file on skein/netem_change (as skein_netem_ctl) and
/// waits for netem's answer on skein/netem_config. @returns 0 once applied (printing "applied at
/// step S"), 1 if netem refused it (with netem's reason), was not found or did not answer in time.
int PublishChange(const SetOptions& options, const cli::DdsOptions& dds);

/// skein-netem's main (a run, or `set`). @returns the exit code.
int NetemMain(int argc, const char* const* argv) noexcept;

}  // namespace skein::netem
