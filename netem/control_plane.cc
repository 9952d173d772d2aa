#include "netem/control_plane.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "skein/config/netem_change.h"
#include "skein/dds/convert.h"

namespace skein::netem {

bool IsChangeAuthority(std::string_view writer) {
  return std::find(kChangeAuthorities.begin(), kChangeAuthorities.end(), writer) !=
         kChangeAuthorities.end();
}

std::string_view RejectionName(ChangeRejection r) {
  switch (r) {
    case ChangeRejection::kUnauthorised:
      return "unauthorised";
    case ChangeRejection::kMalformed:
      return "malformed";
    case ChangeRejection::kInvalid:
      return "invalid";
    case ChangeRejection::kDuplicate:
      return "duplicate";
  }
  return "?";
}

Admission ChangeAdmission::Admit(std::string_view writer, const msg::NetemChange& m) {
  Admission a;
  const auto refuse = [&](ChangeRejection why, std::string reason) {
    a.rejection = why;
    a.reason = std::move(reason);
    return a;
  };
  if (!IsChangeAuthority(writer)) {
    return refuse(ChangeRejection::kUnauthorised,
                  fmt::format("'{}' may not change netem (only {} may)",
                              writer.empty() ? "an unknown writer" : writer,
                              fmt::join(kChangeAuthorities, " and ")));
  }
  dds::NetemChangeReport change;
  try {
    change = dds::FromMsg(m);
  } catch (const std::invalid_argument& e) {
    return refuse(ChangeRejection::kMalformed, e.what());
  }
  const std::pair<std::string, std::uint32_t> key(writer, change.revision);
  if (std::find(seen_.begin(), seen_.end(), key) != seen_.end()) {
    return refuse(ChangeRejection::kDuplicate,
                  fmt::format("revision {} from '{}' again", change.revision, writer));
  }
  seen_.push_back(key);
  if (seen_.size() > kRemembered) seen_.pop_front();
  if (const auto problem = config::ValidateNetemChange(change.change, num_agents_)) {
    return refuse(ChangeRejection::kInvalid, problem->Describe());
  }
  a.change = std::move(change);
  return a;
}

std::int64_t NewestAllowedStep(std::int64_t now_ns, std::int64_t start_ns, std::int64_t period_ns) {
  if (period_ns <= 0 || now_ns < start_ns) return 2;  // before the start: step 0 (and a margin)
  return (now_ns - start_ns) / period_ns + 2;
}

Liveness::Liveness(int num_agents, std::int64_t dead_after_ns, std::int64_t now_ns)
    : dead_after_ns_(dead_after_ns),
      last_heard_ns_(static_cast<std::size_t>(num_agents), now_ns),
      live_(static_cast<std::size_t>(num_agents), 1) {}

bool Liveness::Heard(int j, std::int64_t now_ns) {
  const auto k = static_cast<std::size_t>(j);
  last_heard_ns_[k] = std::max(last_heard_ns_[k], now_ns);
  if (live_[k]) return false;
  live_[k] = 1;
  return true;
}

void Liveness::Update(std::int64_t now_ns, std::vector<int>* died) {
  died->clear();
  for (std::size_t k = 0; k < live_.size(); ++k) {
    if (live_[k] && now_ns - last_heard_ns_[k] > dead_after_ns_) {
      live_[k] = 0;
      died->push_back(static_cast<int>(k));
    }
  }
}

bool Liveness::all_live() const {
  return std::all_of(live_.begin(), live_.end(), [](std::uint8_t l) { return l != 0; });
}

void MaskDeadAgents(const core::Topology& topology, const std::vector<std::uint8_t>& live,
                    core::NetworkRealization* r) {
  for (int e = 0; e < topology.num_edges(); ++e) {
    const core::Edge& ed = topology.edges()[static_cast<std::size_t>(e)];
    if (!live[static_cast<std::size_t>(ed.i)] || !live[static_cast<std::size_t>(ed.j)]) {
      r->link_alive[static_cast<std::size_t>(e)] = 0;
    }
  }
}

std::string LockstepAbortReason(const std::vector<int>& silent_ids, double timeout_s,
                                std::int64_t step) {
  return fmt::format(
      "lockstep mission aborted at step {}: agent{} {} sent no state for {} s (--agent-timeout); "
      "lockstep cannot go on without every agent",
      step, silent_ids.size() == 1 ? "" : "s", fmt::join(silent_ids, ", "), timeout_s);
}

}  // namespace skein::netem
