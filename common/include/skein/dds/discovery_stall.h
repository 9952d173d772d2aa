#pragma once
/// @file
/// Recovery from a stalled secure discovery at start-up. Fast DDS 2.9 with DDS Security sometimes
/// authenticates a peer and then never discovers its endpoints (nor the peer ours): the pair stays
/// unmatched for good. A start-up wait that sees such a peer throws DiscoveryStalled, and
/// RunRecreatingOnStall builds the process's node, and so a participant with a new GUID and fresh
/// handshakes, again.

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string_view>

#include "skein/dds/participant.h"

namespace skein::dds {

/// How long a peer may be authenticated without any endpoint discovered before it counts as
/// stalled: a healthy peer's endpoints follow within about 2 s on a loaded 2-core host.
inline constexpr std::chrono::seconds kDiscoveryStallTimeout{10};
/// How many times a process builds its node again before it just waits, as without recovery.
inline constexpr int kMaxDiscoveryRestarts = 3;

/// Thrown by a start-up wait when discovery with a peer has stalled.
class DiscoveryStalled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws DiscoveryStalled, naming them, if `participant` has peers stalled for `min_age`
/// (Participant::StalledPeers); with `only_peer`, only if that peer is among them.
void ThrowIfDiscoveryStalled(const Participant& participant,
                             std::chrono::seconds min_age = kDiscoveryStallTimeout,
                             std::string_view only_peer = {});

/// Runs `run(recover)`; while it throws DiscoveryStalled, logs why and runs it again, at most
/// kMaxDiscoveryRestarts times. `recover` is false on the last run, which must not throw it.
/// @returns what the last run returned.
int RunRecreatingOnStall(const std::function<int(bool recover)>& run);

}  // namespace skein::dds
