#pragma once
/// @file
/// A bounded history of one agent's samples that answers "xi_j(t - tau)" for tau <= tau_m, or says
/// clearly that the sample is too old or missing, in which case the link counts as down.

#include <cstdint>
#include <optional>
#include <vector>

#include "skein/core/controller.h"

namespace skein::core {

/// Why a lookup gave no sample.
enum class SampleStatus { kOk, kTooOld, kMissing, kFuture };

/// Ring buffer of (step, state) with room for tau_m + 2 steps (the sample of step t+1 is written
/// while t - tau_m may still be read).
class StateHistory {
 public:
  explicit StateHistory(int tau_m);

  int tau_m() const { return tau_m_; }
  /// Stores the sample of `step`. Older samples in the same slot are overwritten.
  void Put(std::int64_t step, const AgentState& state);
  /// Fills the steps before `step` with `state` (the constant initial function for t < 0).
  void FillBefore(std::int64_t step, const AgentState& state);

  /// The sample of step now - delay. kTooOld if delay > tau_m (or < 0: kFuture), kMissing if that
  /// step was never stored or has been overwritten.
  SampleStatus Lookup(std::int64_t now, int delay, AgentState* out) const;

  /// The newest step stored, if any.
  std::optional<std::int64_t> newest_step() const;

 private:
  struct Slot {
    std::int64_t step = -1;
    bool valid = false;
    AgentState state;
  };
  int tau_m_;
  std::vector<Slot> slots_;
  std::optional<std::int64_t> newest_;
};

}  // namespace skein::core
