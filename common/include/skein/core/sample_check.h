#pragma once
/// @file
/// Acceptance of a state sample that arrived from the network: non-finite, out-of-range, unknown,
/// spoofed, future and stale samples are rejected, with a reason to count. Pure; used by every
/// process that reads states.

#include <array>
#include <cstdint>
#include <string_view>

#include "skein/core/controller.h"
#include "skein/core/swarm_spec.h"

namespace skein::core {

/// Why a sample was accepted or rejected. kStale: older than tau_m steps (or t_m seconds).
enum class SampleVerdict {
  kAccepted = 0,
  kNonFinite,
  kOutOfRange,
  kUnknownId,
  kSpoofed,
  kFuture,
  kStale,
  kNotNeighbour,
};
constexpr int kNumSampleVerdicts = 8;
std::string_view VerdictName(SampleVerdict v);

/// Limits a sample must respect.
struct SampleLimits {
  int num_agents = 0;
  int tau_m = 0;
  double max_abs_position_m = 1.0e6;
  double max_abs_velocity_mps = 1.0e4;
};

/// The limits for the samples of a scenario the loader accepted: N, tau_m, a position bound of
/// kSamplePositionFactor * kMaxCoordinateM (every position input is at most kMaxCoordinateM and
/// the divergence threshold at most kMaxDivergenceThresholdM, so a run that has not diverged stays
/// far inside), and a velocity bound of max(1e4, 2 * position bound / sigma): a faster sample
/// would leave the position box within one step. Callers that keep more history than tau_m
/// (netem, the ground station) set tau_m themselves.
SampleLimits SampleLimitsFor(const SwarmSpec& spec);
inline constexpr double kSamplePositionFactor = 10.0;

/// Checks a state sample claiming to be agent `claimed_id` (1-based) of step `sample_step`,
/// written by the process of agent `writer_id` (1-based; 0 when the writer is not an agent
/// process, e.g. netem relaying, in which case the writer check is the caller's), used at
/// `now_step`. Order of checks: id, finiteness, range, spoofing, future, stale.
SampleVerdict CheckSample(const SampleLimits& limits, int claimed_id, int writer_id,
                          std::int64_t sample_step, std::int64_t now_step, const AgentState& s);

/// Counts per verdict.
struct SampleCounters {
  std::array<std::uint64_t, kNumSampleVerdicts> count{};
  void Add(SampleVerdict v) { ++count[static_cast<int>(v)]; }
  std::uint64_t rejected() const;
  std::uint64_t operator[](SampleVerdict v) const { return count[static_cast<int>(v)]; }
};

}  // namespace skein::core
