#pragma once
/// @file
/// netem's control plane and fault handling, the pure parts: who may change netem, how a change
/// from the wire is admitted (the same validation as a change file), the rejection reasons it
/// counts, the sample limits it derives from the scenario, the newest step it accepts, and when
/// an agent is dead (realtime) and its links down.

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "skein.h"
#include "skein/core/network_process.h"
#include "skein/core/sample_check.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"
#include "skein/dds/reports.h"

namespace skein::netem {

/// The identities allowed to change netem (participant names; certificate-bound under security).
inline constexpr std::array<std::string_view, 2> kChangeAuthorities = {"skein_ground",
                                                                       "skein_netem_ctl"};
bool IsChangeAuthority(std::string_view writer);

/// Why netem refused a change. kUnauthorised: not from a change authority; kMalformed: not a
/// change at all on the wire (odd link list, id 0); kInvalid: config::ValidateNetemChange refused
/// it; kDuplicate: the same writer's revision again (a re-delivery), ignored.
enum class ChangeRejection { kUnauthorised = 0, kMalformed, kInvalid, kDuplicate };
inline constexpr int kNumChangeRejections = 4;
std::string_view RejectionName(ChangeRejection r);

struct Admission {
  std::optional<dds::NetemChangeReport> change;  ///< set when admitted
  ChangeRejection rejection = ChangeRejection::kInvalid;
  std::string reason;  ///< when refused
};

/// Admits the change requests read from skein/netem_change: checks the writer, converts, validates
/// against a swarm of `num_agents` and drops re-deliveries (the last kRemembered per writer).
class ChangeAdmission {
 public:
  explicit ChangeAdmission(int num_agents) : num_agents_(num_agents) {}
  Admission Admit(std::string_view writer, const msg::NetemChange& m);

 private:
  static constexpr std::size_t kRemembered = 64;
  int num_agents_;
  std::deque<std::pair<std::string, std::uint32_t>> seen_;
};

/// Realtime: the newest step a state may claim at CLOCK_REALTIME `now_ns` of a mission whose step
/// 0 starts at `start_ns` (period `period_ns`): the clock's step + 2 (a state taken just after a
/// step boundary, stalls), and never below 0: the step-0 states are published before the start.
std::int64_t NewestAllowedStep(std::int64_t now_ns, std::int64_t start_ns, std::int64_t period_ns);

/// Realtime: which agents are live. An agent is declared dead when it has sent no fresh state for
/// `dead_after_ns`, and live again on its next fresh state (a restarted agent).
class Liveness {
 public:
  Liveness(int num_agents, std::int64_t dead_after_ns, std::int64_t now_ns);
  /// Agent j (0-based) sent a fresh state. @returns true if it was dead: it is back.
  bool Heard(int j, std::int64_t now_ns);
  /// Declares dead every live agent silent for longer than dead_after_ns; the newly dead (0-based)
  /// into `*died` (cleared first).
  void Update(std::int64_t now_ns, std::vector<int>* died);
  const std::vector<std::uint8_t>& live() const { return live_; }
  bool all_live() const;

 private:
  std::int64_t dead_after_ns_;
  std::vector<std::int64_t> last_heard_ns_;
  std::vector<std::uint8_t> live_;
};

/// Takes down, in `*r`, every link with an end that is not live (live[j] == 0).
void MaskDeadAgents(const core::Topology& topology, const std::vector<std::uint8_t>& live,
                    core::NetworkRealization* r);

/// Lockstep: the abort reason when agents (1-based ids) sent nothing for `timeout_s` at `step`.
std::string LockstepAbortReason(const std::vector<int>& silent_ids, double timeout_s,
                                std::int64_t step);

}  // namespace skein::netem
